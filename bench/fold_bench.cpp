/// Fold benchmark: the rows of issue #23, Newton iterations and time of the folds where the
/// equilibrium path is nonconvex (the first step off the flat sheet, snap-throughs under
/// contact). Prints a table; compare rows within one run (the machine may be loaded).
///
///   fold_bench            first steps (40x40, modes 6-12) and the main job's four folds (20x20)
///   fold_bench --long     also the 40x40 fold of mode 6 to 90° in 10 steps (minutes)
///   fold_bench --trust-region  the same rows with the trust-region Newton method
///                              (NewtonMethod::kTrustRegion) instead of the line search
///
/// Every fold runs at the default settings: balanced Newton options, contact auto with the
/// derived d̂, 20 modes, the mode's linearised fold angle as the schedule's end.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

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
  int steps = 0;
  int snapped = 0;
  double seconds = 0.0;
  double last_fold_deg = 0.0;
  double last_energy = 0.0;  ///< [J], elastic + contact: tells the branches apart
  bool all_stable = true;
};

NewtonMethod newton_method = NewtonMethod::kLineSearch;

/// Folds `mode` on the schedule, stopping after `steps_to_run` steps.
FoldFigures fold(const Sheet& sheet, const LinearModes& modes, int mode, int steps_to_run) {
  ExtrapolationRequest request;
  request.newton_method = newton_method;
  request.modes = {{mode, 1.0}};
  request.max_linearised_fold_angle_deg = kFoldDegrees;
  request.steps = kScheduleSteps;
  request.keep_positions = false;
  FoldFigures figures;
  ExtrapolationCallbacks callbacks;
  callbacks.on_step = [&](const StepRecord& step) {
    figures.iterations += step.newton_iterations;
    figures.snapped += step.snapped ? 1 : 0;
    figures.all_stable = figures.all_stable && step.stable;
    figures.last_fold_deg = step.max_fold_angle_deg;
    figures.last_energy = step.energy.total();
    return ++figures.steps < steps_to_run;
  };
  const double start = bench::process_cpu_seconds();
  (void)extrapolate(sheet, modes, request, callbacks);  // a stop after steps_to_run reads as cancelled
  figures.seconds = bench::process_cpu_seconds() - start;
  return figures;
}

/// `fold`: the last step's fold angle and energy (a sum over several folds has none).
void row(const std::string& label, const FoldFigures& f, bool fold = true) {
  char last_fold[32] = "–";
  char last_energy[32] = "–";
  if (fold) {
    std::snprintf(last_fold, sizeof(last_fold), "%.1f°", f.last_fold_deg);
    std::snprintf(last_energy, sizeof(last_energy), "%.6g", f.last_energy);
  }
  std::printf("| %-34s | %2d | %5d | %7.2f s | %7s | %12s | %d | %s |\n", label.c_str(), f.steps, f.iterations,
              f.seconds, last_fold, last_energy, f.snapped, f.all_stable ? "yes" : "no");
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  bool long_rows = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--long") == 0) {
      long_rows = true;
    } else if (std::strcmp(argv[i], "--trust-region") == 0) {
      newton_method = NewtonMethod::kTrustRegion;
    } else {
      std::fprintf(stderr, "fold_bench: unknown argument %s (expected --long, --trust-region)\n", argv[i]);
      return 2;
    }
  }
  ModeOptions mode_options;
  mode_options.count = kModeCount;

  std::printf("modalfold fold benchmark (hinge model, default settings, contact auto; CPU seconds; %s)\n\n",
              newton_method == NewtonMethod::kTrustRegion ? "trust-region Newton" : "line-search Newton");
  std::printf("| fold | steps | Newton iterations | time | last fold | last energy [J] | snapped | all stable |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");

  const Sheet s40 = example_sheet("square40x40.obj");
  const LinearModes m40 = *compute_linear_modes(s40, mode_options);
  for (int mode = 6; mode <= 12; ++mode) {
    row("40x40 mode " + std::to_string(mode) + ", first step", fold(s40, m40, mode, 1));
  }

  const Sheet s20 = example_sheet("square20x20.obj");
  const LinearModes m20 = *compute_linear_modes(s20, mode_options);
  FoldFigures main_job;
  for (int mode : {6, 7, 8, 10}) {
    const FoldFigures f = fold(s20, m20, mode, kScheduleSteps);
    row("20x20 mode " + std::to_string(mode) + " (main job)", f);
    main_job.iterations += f.iterations;
    main_job.seconds += f.seconds;
    main_job.steps += f.steps;
    main_job.snapped += f.snapped;
    main_job.all_stable = main_job.all_stable && f.all_stable;
  }
  row("20x20 main job, all four modes", main_job, false);

  if (long_rows) row("40x40 mode 6 to 90°", fold(s40, m40, 6, kScheduleSteps));
  return 0;
}
