#include "client/cli/extrapolation_run.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "client/core_convert.h"
#include "scene/solver_settings.h"

namespace modalfold::cli {

StatusOr<v1::ModeWeight> parse_mode_weight(const std::string& text, const std::string& flag) {
  const auto colon = text.find(':');
  const std::string index_text = text.substr(0, colon);
  v1::ModeWeight mode;
  int index = 0;
  const char* index_end = index_text.data() + index_text.size();
  const auto [index_ptr, index_error] = std::from_chars(index_text.data(), index_end, index);
  if (index_text.empty() || index_error != std::errc() || index_ptr != index_end) {
    return invalid_argument(
        fmt::format("{} '{}': expected K or K:weight with an integer K", flag, text));
  }
  mode.set_mode(index);
  mode.set_weight(1.0);
  if (colon != std::string::npos) {
    const std::string weight_text = text.substr(colon + 1);
    double weight = 0;
    const char* weight_end = weight_text.data() + weight_text.size();
    const auto [weight_ptr, weight_error] = std::from_chars(weight_text.data(), weight_end, weight);
    if (weight_text.empty() || weight_error != std::errc() || weight_ptr != weight_end ||
        !std::isfinite(weight) || weight == 0) {
      return invalid_argument(
          fmt::format("{} '{}': the weight must be a finite non-zero number", flag, text));
    }
    mode.set_weight(weight);
  }
  return mode;
}

v1::ExtrapolationMethod parse_method(const std::string& name) {
  if (name == "linear") return v1::EXTRAPOLATION_METHOD_LINEAR;
  if (name == "compliant") return v1::EXTRAPOLATION_METHOD_COMPLIANT;
  return v1::EXTRAPOLATION_METHOD_STRAIN_SPACE;
}

const char* method_name(v1::ExtrapolationMethod method) {
  switch (method) {
    case v1::EXTRAPOLATION_METHOD_LINEAR:
      return "linear";
    case v1::EXTRAPOLATION_METHOD_COMPLIANT:
      return "compliant";
    default:
      return "strain-space";
  }
}

int expected_steps(const v1::Scene& scene, int requested) {
  if (requested > 0) return requested;
  return scene::resolve_quality(scene.solver()).extrapolation_steps;
}

StatusOr<ExtrapolationSummary> run_extrapolation(SceneSession& session,
                                                 const v1::ExtrapolateRequest& request,
                                                 const std::string& task, int expected,
                                                 Progress& progress, const StepHandler& on_step) {
  progress.begin(task, expected);
  Status handler_status;
  StatusOr<ExtrapolationSummary> summary = session.client().extrapolate(
      request,
      [&](const v1::Step& wire) {
        StatusOr<StepRecord> record = to_step_record(wire);
        if (!record.ok()) {
          handler_status = record.status();
          return false;
        }
        const StepRecord& step = *record;
        if (on_step) handler_status = on_step(step);
        progress.advance(std::min(step.step, expected),
                         fmt::format("c = {:.4g}, fold {:.1f} deg, E = {:.4g} J, strain {:.3g}, "
                                     "{} Newton{}",
                                     step.coefficient, step.max_fold_angle_deg, step.energy.total(),
                                     step.max_in_plane_strain, step.newton_iterations,
                                     step.converged ? "" : ", NOT converged"));
        return handler_status.ok() && !interrupted();
      },
      [&](const ExtrapolationProgress& update) {
        const std::string grid =
            update.coarse_level > 0 ? fmt::format(" on coarse grid {}", update.coarse_level) : "";
        progress.live(fmt::format("step {}: Newton {}{}, E = {:.4g} J, residual {:.2g}",
                                  update.step, update.iteration, grid, update.energy,
                                  update.residual));
        return !interrupted();
      });
  if (!handler_status.ok()) {
    progress.end("");
    return handler_status;
  }
  if (!summary.ok()) {
    progress.end("");
    if (interrupted()) return cancelled("interrupted");
    return summary.status();
  }
  progress.end(summary->completed
                   ? fmt::format("{} steps, {} Newton iterations{}, {:.2f} s", summary->steps,
                                 summary->total_newton_iterations,
                                 summary->total_coarse_newton_iterations > 0
                                     ? fmt::format(" (and {} on coarse grids)",
                                                   summary->total_coarse_newton_iterations)
                                     : "",
                                 summary->seconds)
                   : fmt::format("stopped after {} steps: {}", summary->steps, summary->failure));
  return summary;
}

}  // namespace modalfold::cli
