/// Core benchmark: prints the tables of issues #2 and #3 (times on this machine; compare
/// ratios within one run — the machine may be loaded).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <string>

#include "bench/bench_sheets.h"
#include "bench/bench_timing.h"
#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_generators.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/mesh_validation.h"
#include "core/model/sheet.h"
#include "core/model/sheet_assembler.h"
#include "core/modes/linear_modes.h"
#include "core/solve/sparse_cholesky.h"
#include "core/solve/static_solver.h"

using namespace modalfold;

namespace {

/// Repeats f until at least this long has passed, to average out timer resolution.
constexpr double kMinSeconds = 0.3;
/// Solves timed per iteration; the fastest mean is kept (least disturbed by other load).
constexpr int kIterationRepetitions = 15;

double seconds_per_call(const std::function<void()>& f) {
  return bench::seconds_per_call(f, kMinSeconds);
}

double peak_memory_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

Sheet sheet_from(TriangleMesh mesh, BendingModel bending = BendingModel::kHinge) {
  SheetSpec spec;
  spec.mesh = std::move(mesh);
  spec.bending = bending;
  return std::move(Sheet::create(spec)).value();
}

TriangleMesh example(const char* name) {
  auto mesh = read_mesh(std::string(MODALFOLD_EXAMPLES_DIR) + "/meshes/" + name);
  validate_mesh(*mesh).value();
  return *mesh;
}

/// Steps of the schedule that gives the folded state; the next step is one of them.
constexpr int kFoldedStateSteps = 10;

/// A folded state: the last step of mode 10 extrapolated to coefficient 1 in
/// kFoldedStateSteps steps (the extrapolation task; its steps after the first take
/// 5-6 iterations, where 60° runs into snap-throughs). rest: its rest strains; rest_next:
/// those of one more step; direction: the rest-strain direction (per unit coefficient).
Eigen::VectorXd folded_state(const Sheet& sheet, const LinearModes& modes, Eigen::VectorXd& rest,
                             Eigen::VectorXd& rest_next, Eigen::VectorXd& direction) {
  ExtrapolationRequest request;
  request.modes = {{10, 1.0}};
  request.max_coefficient = 1.0;
  request.steps = kFoldedStateSteps;
  auto result = extrapolate(sheet, modes, request);
  const double c = result->steps.back().coefficient;
  direction = result->rest_strain_direction;
  rest = sheet.reference_rest_strains() + c * direction;
  rest_next = rest + (c / request.steps) * direction;
  return result->steps.back().positions;
}

void assembly_rows(const char* label, const Sheet& sheet, const Eigen::VectorXd& x,
                   const Eigen::VectorXd& rest) {
  for (int threads : {1, 2}) {
    SheetAssembler assembler(sheet, sheet.solver_dofs(), {threads, HessianProjection::kNone});
    Evaluation e;
    const double full = seconds_per_call([&] { assembler.evaluate(x, rest, true, true, e); });
    const double energy_gradient =
        seconds_per_call([&] { assembler.evaluate(x, rest, true, false, e); });
    std::printf("| %-44s | %d | %9.2f ms | %9.2f ms |\n", label, threads, 1e3 * full,
                1e3 * energy_gradient);
  }
}

}  // namespace

/// The 160x160 fold's end: the 90°, or another angle on the command line. A fold
/// angle is per hinge, so for one smooth shape it scales with the edge length: 90° on
/// 160x160 asks for four times the curvature of 90° on 40x40, and 22.5° for the same.
constexpr double kLargeFoldDegrees = 90.0;
/// The 160x160 fold's mode by default (the first bending mode) and the modes computed for it.
constexpr int kLargeFoldMode = bench::kFirstFlexibleMode;
constexpr int kLargeModeCount = 20;

int main(int argc, char** argv) {
  // Line-buffered even into a file: the --large fold runs for hours, and a stopped run keeps
  // every row printed so far (the 160x160 modes row among them).
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const bool large = argc > 1 && std::strcmp(argv[1], "--large") == 0;
  const double large_fold_degrees = large && argc > 2 ? std::atof(argv[2]) : kLargeFoldDegrees;
  if (!(large_fold_degrees > 0.0 && large_fold_degrees <= 180.0)) {
    std::fprintf(stderr, "modalfold_bench: --large DEG: the fold angle must be in (0, 180]\n");
    return 2;
  }
  // Issue #3's row predates self-contact; `off` measures the equilibrium solver alone.
  ContactMode large_contact = ContactMode::kAuto;
  const std::string large_contact_name = large && argc > 3 ? argv[3] : "auto";
  if (large_contact_name == "off")
    large_contact = ContactMode::kOff;
  else if (large_contact_name == "on")
    large_contact = ContactMode::kOn;
  else if (large_contact_name != "auto") {
    std::fprintf(stderr, "modalfold_bench: --large DEG CONTACT: contact must be off, on or auto\n");
    return 2;
  }
  // Issue #23's rows fold modes 6 and 10; any flexible one of the 20 modes computed may be asked.
  const int large_mode = large && argc > 4 ? std::atoi(argv[4]) : kLargeFoldMode;
  if (large_mode < bench::kFirstFlexibleMode || large_mode >= kLargeModeCount) {
    std::fprintf(stderr,
                 "modalfold_bench: --large DEG CONTACT MODE: the mode must be in [%d, %d]\n",
                 bench::kFirstFlexibleMode, kLargeModeCount - 1);
    return 2;
  }
  std::printf("modalfold core benchmark (hinge model, paper's material unless noted)\n\n");

  const Sheet s20 = sheet_from(example("square20x20.obj"));
  const Sheet s40 = sheet_from(example("square40x40.obj"));
  ModeOptions mode_options;
  mode_options.count = 12;
  const LinearModes m40_small = *compute_linear_modes(s40, mode_options);
  Eigen::VectorXd rest40, rest40_next, direction40;
  const Eigen::VectorXd x40 = folded_state(s40, m40_small, rest40, rest40_next, direction40);
  const double step40 = (rest40_next - rest40).norm() / direction40.norm();

  std::printf("## Assembly: energy + gradient + Hessian into the cached pattern\n\n");
  std::printf("| sheet | threads | E+G+H | E+G only |\n|---|---|---|---|\n");
  assembly_rows("40x40 hinge (1681 vertices), folded", s40, x40, rest40);
  const Sheet s40_shape = sheet_from(example("square40x40.obj"), BendingModel::kShapeOperator);
  assembly_rows("40x40 shape operator, folded x of hinge run", s40_shape, x40,
                s40_shape.reference_rest_strains());
  const Sheet s160 =
      sheet_from(rectangle_sheet(0.2, 0.2, 160, 160, TriangulationPattern::kUniform).value());
  Eigen::VectorXd x160 = s160.reference_positions();
  for (int v = 0; v < s160.vertex_count(); ++v) x160[3 * v + 2] = 0.3 * x160[3 * v] * x160[3 * v];
  assembly_rows("160x160 hinge (25921 vertices), bent", s160, x160, s160.reference_rest_strains());

  std::printf("\n## Factorization and Newton iteration, 40x40 folded state (5037 free DOFs)\n\n");
  {
    SheetAssembler assembler(s40, s40.solver_dofs());
    Evaluation e;
    assembler.evaluate(x40, rest40, true, true, e);
    std::printf("| task | time | ÷ auto factorization |\n|---|---|---|\n");
    double factorization = 0.0;
    for (auto [name, method] :
         {std::pair{"CHOLMOD simplicial numeric factorization", CholeskyMethod::kSimplicial},
          std::pair{"CHOLMOD supernodal numeric factorization", CholeskyMethod::kSupernodal},
          std::pair{"CHOLMOD auto numeric factorization", CholeskyMethod::kAuto}}) {
      SparseCholesky cholesky(method);
      cholesky.analyze(e.hessian);
      const double t = seconds_per_call([&] { cholesky.factorize(e.hessian, 1e-3); });
      std::printf("| %s%s | %.2f ms | |\n", name, cholesky.supernodal() ? " (supernodal)" : "",
                  1e3 * t);
      factorization = t;  // the last row, auto: what the solver uses
    }
    // The Newton iterations an extrapolation meets: the next step's solve, from the folded
    // state moved by the tangent predictor, as extrapolate() does. At the converged state
    // itself an iteration is no measure: its step drowns in round-off and the line search
    // backtracks through its whole budget of energy evaluations.
    StaticSolver solver(s40, NewtonOptions{});
    (void)solver.solve(x40, rest40);  // factors the Hessian the predictor needs
    const Eigen::VectorXd x40_predicted =
        x40 + step40 * solver.rest_strain_sensitivity(x40, direction40);
    SolveResult next;
    const double t_solve =
        seconds_per_call([&] { next = solver.solve(x40_predicted, rest40_next); });
    const double per_iteration = t_solve / std::max(1, next.iterations);
    std::printf(
        "| Newton iteration, mean over the next step's solve (%d iterations%s; each: assemble, "
        "factor, solve, line search; the solve's last assembly and stability check shared) | "
        "%.2f ms | %.2f |\n",
        next.iterations, next.converged() ? "" : ", not converged", 1e3 * per_iteration,
        per_iteration / factorization);
    // One iteration on the solver's own path: the time from the solve's start, or from the
    // previous iteration's callback, to an iteration's callback (assemble, factor, solve,
    // line search), over the iterations that take a step; the convergence check after the
    // last step (its assembly and stability factorization) is the solve's, not an iteration's.
    double step_iterations_seconds = 0.0;
    int step_iterations = 0;
    double fastest_mean = std::numeric_limits<double>::infinity();
    for (int repetition = 0; repetition < kIterationRepetitions; ++repetition) {
      auto mark = std::chrono::steady_clock::now();
      step_iterations_seconds = 0.0;
      step_iterations = 0;
      const NewtonCallback time_iterations = [&](const NewtonIterationInfo& info) {
        const auto now = std::chrono::steady_clock::now();
        if (info.step_length > 0.0) {
          step_iterations_seconds += std::chrono::duration<double>(now - mark).count();
          ++step_iterations;
        }
        mark = now;
        return true;
      };
      (void)solver.solve(x40_predicted, rest40_next, time_iterations);
      if (step_iterations > 0)
        fastest_mean = std::min(fastest_mean, step_iterations_seconds / step_iterations);
    }
    std::printf(
        "| Newton iteration inside that solve, callback to callback (mean of its %d steps; each: "
        "assemble, factor, solve, line search) | %.2f ms | %.2f |\n",
        step_iterations, 1e3 * fastest_mean, fastest_mean / factorization);
    NewtonOptions one;
    one.max_iterations = 1;
    one.tolerance = 0.0;
    StaticSolver first(s40, one);
    const double t_first = seconds_per_call([&] { first.solve(x40_predicted, rest40_next); });
    std::printf(
        "| that solve's first iteration alone (assemble, factor, solve, line search, re-assemble) "
        "| "
        "%.2f ms | %.2f |\n",
        1e3 * t_first, t_first / factorization);
  }

  std::printf("\n## Modes (assembly to eigenpairs)\n\n| task | time | restarts |\n|---|---|---|\n");
  for (auto [label, sheet, count] :
       {std::tuple{"20x20, 100 modes", &s20, 100}, std::tuple{"40x40, 100 modes", &s40, 100}}) {
    ModeOptions options;
    options.count = count;
    LinearModes modes;
    const Sheet& modes_sheet = *sheet;  // a lambda cannot capture a structured binding (clang 14)
    const double t = seconds_per_call([&] { modes = *compute_linear_modes(modes_sheet, options); });
    std::printf("| %s | %.1f ms | %d |\n", label, 1e3 * t, modes.restarts);
  }

  std::printf("\n## Extrapolation of mode 10, 10 steps, residual <= 1e-8 x force scale\n\n");
  std::printf(
      "| sheet | end | time | Newton iterations | max strain | stable steps "
      "|\n|---|---|---|---|---|---|\n");
  for (auto [label, sheet] : {std::pair{"20x20", &s20}, std::pair{"40x40", &s40}}) {
    ModeOptions options;
    options.count = 12;
    const LinearModes modes = *compute_linear_modes(*sheet, options);
    for (int by_angle = 0; by_angle < 2; ++by_angle) {
      ExtrapolationRequest request;
      request.modes = {{10, 1.0}};
      request.steps = 10;
      if (by_angle)
        request.max_linearised_fold_angle_deg = 90.0;
      else
        request.max_coefficient = 1.0;
      const auto start = std::chrono::steady_clock::now();
      const auto result = extrapolate(*sheet, modes, request);
      const double t =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      int stable = 0;
      for (const auto& s : result->steps) stable += s.stable;
      std::printf("| %s | %s | %.2f s | %d | %.3e | %d/%zu%s |\n", label,
                  by_angle ? "90 deg" : "c = 1.0", t, result->total_newton_iterations,
                  result->steps.back().max_in_plane_strain, stable, result->steps.size(),
                  result->completed ? "" : " (incomplete)");
    }
  }

  if (large) {
    std::printf(
        "\n## 160x160 sheet (25921 vertices)\n\n| task | time | peak memory |\n|---|---|---|\n");
    ModeOptions options;
    options.count = kLargeModeCount;
    const auto start = std::chrono::steady_clock::now();
    const LinearModes modes = *compute_linear_modes(s160, options);
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("| 20 modes | %.2f s | %.0f MiB |\n", t, peak_memory_mib());
    ExtrapolationRequest request;
    request.modes = {{large_mode, 1.0}};
    request.steps = 10;
    request.max_linearised_fold_angle_deg = large_fold_degrees;
    request.keep_positions = false;
    request.contact.mode = large_contact;
    // The fold takes hours: each step is logged as it ends, so a stopped run still tells.
    ExtrapolationCallbacks log_steps;
    log_steps.on_step = [](const StepRecord& s) {
      std::fprintf(stderr,
                   "step %d: c %.4g, %d iterations (%d on coarse grids), %.1f s, max angle %.1f "
                   "deg, energy %.10g J%s%s%s\n",
                   s.step, s.coefficient, s.newton_iterations, s.coarse_newton_iterations,
                   s.seconds, s.max_fold_angle_deg, s.energy.total(),
                   s.converged ? "" : ", not converged", s.snapped ? ", snapped" : "",
                   s.contact_active ? ", contact" : "");
      return true;
    };
    const auto start2 = std::chrono::steady_clock::now();
    const auto result = extrapolate(s160, modes, request, log_steps);
    const double t2 =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start2).count();
    std::printf(
        "| extrapolate mode %d to %g deg, 10 steps, contact %s | %.2f s (%d Newton iterations%s) | "
        "%.0f MiB |\n",
        large_mode, large_fold_degrees, large_contact_name.c_str(), t2,
        result->total_newton_iterations, result->completed ? "" : ", incomplete",
        peak_memory_mib());
  }
  std::printf("\npeak memory: %.0f MiB\n", peak_memory_mib());
  return 0;
}
