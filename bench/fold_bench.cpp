/// Fold benchmark: the rows of issue #23, Newton iterations and time of the folds where the
/// equilibrium path is nonconvex (the first step off the flat sheet, snap-throughs under
/// contact). Prints one table per solver variant, so that the variants are compared within
/// one run (the machine may be loaded).
///
///   fold_bench                 first steps (40x40, modes 6-12) and the main job's four folds
///   (20x20) fold_bench --long          also the 40x40 fold of mode 6 to 90° in 10 steps (minutes)
///   fold_bench --variant NAME  only that variant (see kVariants)
///   fold_bench --only TEXT     only the rows whose label contains TEXT
///   fold_bench --trace         every Newton iteration on stderr: iteration, energy, residual,
///                              step length, shift (iteration 0 starts a solve)
///   fold_bench --step-log      every step on stderr: step, Newton iterations, the coarse
///                              grids', measured fold [deg], energy [J], snapped, CPU seconds
///
/// Every fold runs at the default settings: balanced Newton options, contact auto with the
/// derived d̂, 20 modes, the mode's linearised fold angle as the schedule's end; a variant
/// changes only its own settings.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "bench/bench_sheets.h"
#include "bench/bench_timing.h"
#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/mesh_validation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"

using namespace modalfold;

namespace {

/// The main job's modes and schedule (examples/scenes/square20x20.json).
constexpr int kModeCount = 20;
constexpr double kFoldDegrees = 90.0;
constexpr int kScheduleSteps = 10;

Sheet example_sheet(const char* name) {
  auto mesh = read_mesh(std::string(MODALFOLD_EXAMPLES_DIR) + "/meshes/" + name);
  validate_mesh(*mesh).value();
  SheetSpec spec;
  spec.mesh = *mesh;
  return std::move(Sheet::create(spec)).value();
}

struct FoldFigures {
  int iterations = 0;
  int coarse_iterations = 0;  ///< on the nested grids of coarse starts
  int steps = 0;
  int snapped = 0;
  double seconds = 0.0;
  double last_fold_deg = 0.0;
  double last_energy = 0.0;  ///< [J], elastic + contact: tells the branches apart
  bool all_stable = true;
};

/// A solver setting compared by the benchmark.
struct Variant {
  const char* name;
  const char* description;
  NewtonMethod method;
  bool tangent_predictor_off_flat;
  double snap_step_fraction = ExtrapolationRequest{}.snap_step_fraction;
  bool follow_rotations = NewtonOptions{}.follow_rotations;
  bool coarse_start = ExtrapolationRequest{}.coarse_start;
};

/// Not constexpr: the defaults it reads are members of non-literal types (NewtonOptions holds a
/// std::function).
const Variant kVariants[] = {
    {"tangent-off-flat", "line search, first step along the tangent (before #23's descent work)",
     NewtonMethod::kLineSearch, true},
    {"default", "line search along finite rotations, first step from the flat sheet (the default)",
     NewtonMethod::kLineSearch, false},
    {"straight", "line search along the straight step, first step from the flat sheet (before)",
     NewtonMethod::kLineSearch, false, ExtrapolationRequest{}.snap_step_fraction, false},
    {"trust-region", "trust region, first step from the flat sheet", NewtonMethod::kTrustRegion,
     false},
    {"trust-region-tangent", "trust region, first step along the tangent",
     NewtonMethod::kTrustRegion, true},
    {"geodesic", "line search along the geodesic-accelerated curve, first step from the flat sheet",
     NewtonMethod::kGeodesicAcceleration, false},
    {"snap-half", "line search from the flat sheet, a snap taken at a failed half step",
     NewtonMethod::kLineSearch, false, 0.5},
    {"snap-quarter", "line search from the flat sheet, a snap taken at a failed quarter step",
     NewtonMethod::kLineSearch, false, 0.25},
    {"no-coarse-start", "the default without coarse starts (before)", NewtonMethod::kLineSearch,
     false, ExtrapolationRequest{}.snap_step_fraction, NewtonOptions{}.follow_rotations, false},
};

std::string only;
bool trace = false;
bool step_log = false;

bool wanted(const std::string& label) { return label.find(only) != std::string::npos; }

/// Folds `mode` on the schedule, stopping after `steps_to_run` steps.
FoldFigures fold(const Sheet& sheet, const LinearModes& modes, const Variant& variant, int mode,
                 int steps_to_run) {
  ExtrapolationRequest request;
  request.newton_method = variant.method;
  request.tangent_predictor_off_flat = variant.tangent_predictor_off_flat;
  request.snap_step_fraction = variant.snap_step_fraction;
  request.newton.follow_rotations = variant.follow_rotations;
  request.coarse_start = variant.coarse_start;
  request.modes = {{mode, 1.0}};
  request.max_linearised_fold_angle_deg = kFoldDegrees;
  request.steps = kScheduleSteps;
  request.keep_positions = false;
  FoldFigures figures;
  ExtrapolationCallbacks callbacks;
  const double start = bench::process_cpu_seconds();
  callbacks.on_step = [&](const StepRecord& step) {
    figures.iterations += step.newton_iterations;
    figures.coarse_iterations += step.coarse_newton_iterations;
    figures.snapped += step.snapped ? 1 : 0;
    figures.all_stable = figures.all_stable && step.stable;
    figures.last_fold_deg = step.max_fold_angle_deg;
    figures.last_energy = step.energy.total();
    if (step_log) {
      std::fprintf(stderr, "step %d: %d (%d) iterations, %.2f deg, %.10g J%s, %.2f s\n", step.step,
                   step.newton_iterations, step.coarse_newton_iterations, step.max_fold_angle_deg,
                   step.energy.total(), step.snapped ? ", snapped" : "",
                   bench::process_cpu_seconds() - start);
    }
    return ++figures.steps < steps_to_run;
  };
  if (trace) {
    callbacks.on_iteration = [](const NewtonIterationInfo& info) {
      std::fprintf(stderr, "%d %.10g %.4g %.4g %.4g\n", info.iteration, info.energy, info.residual,
                   info.step_length, info.shift);
      return true;
    };
  }
  (void)extrapolate(sheet, modes, request,
                    callbacks);  // a stop after steps_to_run reads as cancelled
  figures.seconds = bench::process_cpu_seconds() - start;
  return figures;
}

/// `fold`: the last step's fold angle and energy (a sum over several folds has no angle, and
/// an energy only where its folds' last energies are summed, `last_energy_is_sum`).
void row(const std::string& label, const FoldFigures& f, bool fold = true,
         bool last_energy_is_sum = false) {
  char last_fold[32] = "–";
  char last_energy[32] = "–";
  if (fold) std::snprintf(last_fold, sizeof(last_fold), "%.1f°", f.last_fold_deg);
  if (fold || last_energy_is_sum) {
    std::snprintf(last_energy, sizeof(last_energy), "%.10g", f.last_energy);
  }
  std::printf("| %-34s | %3d | %5d | %5d | %7.2f s | %7s | %16s | %d | %s |\n", label.c_str(),
              f.steps, f.iterations, f.coarse_iterations, f.seconds, last_fold, last_energy,
              f.snapped, f.all_stable ? "yes" : "no");
}

/// Adds one fold's figures to a sum over folds (its last energy too: the sum's own).
void add(FoldFigures& sum, const FoldFigures& f) {
  sum.iterations += f.iterations;
  sum.coarse_iterations += f.coarse_iterations;
  sum.seconds += f.seconds;
  sum.steps += f.steps;
  sum.snapped += f.snapped;
  sum.last_energy += f.last_energy;
  sum.all_stable = sum.all_stable && f.all_stable;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  bool long_rows = false;
  bool wide_rows = false;
  std::string variant_name;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--long") == 0) {
      long_rows = true;
    } else if (std::strcmp(argv[i], "--wide") == 0) {
      wide_rows = true;
    } else if (std::strcmp(argv[i], "--variant") == 0 && i + 1 < argc) {
      variant_name = argv[++i];
    } else if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc) {
      only = argv[++i];
    } else if (std::strcmp(argv[i], "--trace") == 0) {
      trace = true;
    } else if (std::strcmp(argv[i], "--step-log") == 0) {
      step_log = true;
    } else {
      std::fprintf(
          stderr,
          "fold_bench: unknown argument %s (expected --long, --wide, --variant NAME, --only "
          "TEXT, --trace, --step-log)\n",
          argv[i]);
      return 2;
    }
  }
  bool known = variant_name.empty();
  for (const Variant& v : kVariants) known = known || variant_name == v.name;
  if (!known) {
    std::fprintf(stderr, "fold_bench: unknown variant %s\n", variant_name.c_str());
    return 2;
  }
  ModeOptions mode_options;
  mode_options.count = kModeCount;
  const Sheet s40 = example_sheet("square40x40.obj");
  const LinearModes m40 = *compute_linear_modes(s40, mode_options);
  const Sheet s20 = example_sheet("square20x20.obj");
  const LinearModes m20 = *compute_linear_modes(s20, mode_options);

  std::printf(
      "modalfold fold benchmark (hinge model, default settings, contact auto; CPU seconds)\n");
  for (const Variant& variant : kVariants) {
    if (!variant_name.empty() && variant_name != variant.name) continue;
    std::printf("\n%s: %s\n\n", variant.name, variant.description);
    std::printf(
        "| fold | steps | Newton iterations | on coarse grids | time | last fold | last energy [J] "
        "| snapped | all stable |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    for (int mode = 6; mode <= 12; ++mode) {
      const std::string label = "40x40 mode " + std::to_string(mode) + ", first step";
      if (wanted(label)) row(label, fold(s40, m40, variant, mode, 1));
    }
    FoldFigures main_job;
    bool whole_job = true;
    std::map<int, FoldFigures> main_job_folds;  // the same folds again in the --wide rows
    for (int mode : {6, 7, 8, 10}) {
      const std::string label = "20x20 mode " + std::to_string(mode) + " (main job)";
      if (!wanted(label)) {
        whole_job = false;
        continue;
      }
      const FoldFigures f = fold(s20, m20, variant, mode, kScheduleSteps);
      row(label, f);
      add(main_job, f);
      main_job_folds[mode] = f;
    }
    if (whole_job) row("20x20 main job, all four modes", main_job, false);
    if (wide_rows) {
      FoldFigures every_mode;
      bool whole_sheet = true;
      for (int mode = bench::kFirstFlexibleMode; mode < kModeCount; ++mode) {
        const std::string label = "20x20 mode " + std::to_string(mode) + " (every mode)";
        if (!wanted(label)) {
          whole_sheet = false;
          continue;
        }
        const auto done = main_job_folds.find(mode);
        const FoldFigures f = done != main_job_folds.end()
                                  ? done->second
                                  : fold(s20, m20, variant, mode, kScheduleSteps);
        row(label, f);
        add(every_mode, f);
      }
      if (whole_sheet) row("20x20 every mode 6-19, energy sum", every_mode, false, true);
    }
    const std::string long_label = "40x40 mode 6 to 90°";
    if (long_rows && wanted(long_label))
      row(long_label, fold(s40, m40, variant, 6, kScheduleSteps));
  }
  return 0;
}
