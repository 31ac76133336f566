/// Scale benchmark (issue #23): what a large sheet's fold costs per Newton iteration.
///  1. Numeric factorization at 1 and 2 threads (the supernodal factor's BLAS threads), with
///     whether the factor's solution is bit-identical run to run and across thread counts.
///  2. One Newton iteration ÷ its bare factorization, and the iteration's parts (assembly,
///     energy-only evaluation, triangular solve), at 40×40 and 160×160 (a bent sheet asked
///     to bend further) and on the 40×40 fold of mode 10 (modalfold_bench's state), at 1 and
///     2 threads.
/// Times on this machine: compare ratios within one run (the machine may be loaded). The
/// fastest of several repetitions is kept, the least disturbed by other load.
/// `--small` runs the 40×40 rows only; `--modes CELLS` only the modes row (issue #23's
/// 320×320 sheet, 20 modes: time and peak memory).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <utility>

#include "bench/bench_timing.h"
#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"
#include "core/model/sheet_assembler.h"
#include "core/modes/linear_modes.h"
#include "core/solve/shifted_factorization.h"
#include "core/solve/sparse_cholesky.h"
#include "core/solve/static_solver.h"

using namespace modalfold;

namespace {

/// Repetitions per measurement; the minimum is reported.
constexpr int kRepetitions = 5;
/// The bend of the starting state, z = kBend x² [1/m], and how much further the rest
/// strains ask (the next continuation step's target): a smooth fold whose Newton solve takes
/// a few full steps on a definite Hessian, as most steps of an extrapolation do.
constexpr double kBend = 0.3;
constexpr double kTargetBendFactor = 1.2;
/// Newton iterations timed per solve (the state does not converge in fewer).
constexpr int kTimedIterations = 3;

/// Modes asked of the large sheet (the row).
constexpr int kLargeModeCount = 20;

double timed_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double timed(const std::function<void()>& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double fastest(const std::function<void()>& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < kRepetitions; ++r) best = std::min(best, timed(f));
  return best;
}

/// Process CPU seconds of f: on a loaded machine it grows far less than wall time does.
double cpu_timed(const std::function<void()>& f) {
  const double start = bench::process_cpu_seconds();
  f();
  return bench::process_cpu_seconds() - start;
}

double fastest_cpu(const std::function<void()>& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < kRepetitions; ++r) best = std::min(best, cpu_timed(f));
  return best;
}

Sheet square_sheet(int cells) {
  SheetSpec spec;
  spec.mesh = std::move(rectangle_sheet(0.2, 0.2, cells, cells, TriangulationPattern::kUniform)).value();
  return std::move(Sheet::create(std::move(spec))).value();
}

Eigen::VectorXd bent(const Sheet& sheet, double bend) {
  Eigen::VectorXd x = sheet.reference_positions();
  for (int v = 0; v < sheet.vertex_count(); ++v) x[3 * v + 2] = bend * x[3 * v] * x[3 * v];
  return x;
}

struct Case {
  const char* label;
  const Sheet* sheet;
  Eigen::VectorXd x0, rest;
};

/// Steps of the schedule to the folded state of mode_fold_case.
constexpr int kFoldSteps = 10;

/// The iterations an extrapolation meets (modalfold_bench's row): mode 10 folded to c = 1 in
/// kFoldSteps steps, then the next step's solve from the tangent predictor.
Case mode_fold_case(const char* label, const Sheet& sheet) {
  ModeOptions mode_options;
  mode_options.count = 12;
  const LinearModes modes = *compute_linear_modes(sheet, mode_options);
  ExtrapolationRequest request;
  request.modes = {{10, 1.0}};
  request.max_coefficient = 1.0;
  request.steps = kFoldSteps;
  const auto result = extrapolate(sheet, modes, request);
  const double c = result->steps.back().coefficient;
  const Eigen::VectorXd& direction = result->rest_strain_direction;
  const Eigen::VectorXd rest = sheet.reference_rest_strains() + c * direction;
  const double step = c / kFoldSteps;
  const Eigen::VectorXd& x = result->steps.back().positions;
  StaticSolver solver(sheet, NewtonOptions{});
  (void)solver.solve(x, rest);  // factors the Hessian the predictor needs
  return {label, &sheet, x + step * solver.rest_strain_sensitivity(x, direction), rest + step * direction};
}

/// Rows of table 1: factorization time per thread count, and bit-identity of the solution.
void factorization_rows(const Case& c) {
  SheetAssembler assembler(*c.sheet, c.sheet->solver_dofs());
  Evaluation e;
  assembler.evaluate(c.x0, c.rest, true, true, e);
  const Eigen::VectorXd rhs = e.gradient;
  Eigen::VectorXd reference;
  double one_thread = 0.0;
  for (int threads : {1, 2}) {
    Eigen::VectorXd first;
    bool repeatable = true;
    double t = std::numeric_limits<double>::infinity();
    for (int run = 0; run < 2; ++run) {
      SparseCholesky cholesky(CholeskyMethod::kAuto, threads);
      cholesky.analyze(e.hessian);
      NewtonOptions options;
      ShiftLadder ladder;
      const double shift = factor_with_diagonal_shift(cholesky, e.hessian, options, ladder);
      t = std::min(t, fastest([&] { cholesky.factorize(e.hessian, shift); }));
      const Eigen::VectorXd solution = cholesky.solve(rhs);
      if (run == 0) first = solution;
      else repeatable = std::memcmp(first.data(), solution.data(), sizeof(double) * solution.size()) == 0;
    }
    if (threads == 1) {
      reference = first;
      one_thread = t;
    }
    const bool same_as_one = std::memcmp(reference.data(), first.data(), sizeof(double) * first.size()) == 0;
    std::printf("| %s | %d | %.1f ms | %.2f | %s | %s |\n", c.label, threads, 1e3 * t, one_thread / t,
                repeatable ? "yes" : "NO", same_as_one ? "yes" : "no");
  }
}

/// Rows of table 2: the mean of a solve's iterations, callback to callback (assemble,
/// factor, solve, line search), against the bare factorization at the same thread count;
/// process CPU time throughout (at 2 threads it counts the threads' waiting as well).
void iteration_rows(const Case& c) {
  for (int threads : {1, 2}) {
    NewtonOptions options;
    options.threads = threads;
    StaticSolver solver(*c.sheet, options);
    double best = std::numeric_limits<double>::infinity();
    int factorizations = 0;
    for (int r = 0; r < kRepetitions; ++r) {
      double mark = bench::process_cpu_seconds();
      double sum = 0.0;
      int steps = 0;
      const int before = solver.factorizations();
      const NewtonCallback time_iterations = [&](const NewtonIterationInfo& info) {
        const double now = bench::process_cpu_seconds();
        if (info.step_length > 0.0) {
          sum += now - mark;
          ++steps;
        }
        mark = now;
        return true;
      };
      (void)solver.solve(c.x0, c.rest, time_iterations, kTimedIterations);
      factorizations = solver.factorizations() - before;
      if (steps > 0) best = std::min(best, sum / steps);
    }
    SheetAssembler assembler(*c.sheet, c.sheet->solver_dofs(), {threads, HessianProjection::kNone});
    Evaluation e;
    const double assembly = fastest_cpu([&] { assembler.evaluate(c.x0, c.rest, true, true, e); });
    const double energy = fastest_cpu([&] { assembler.evaluate(c.x0, c.rest, false, false, e); });
    SparseCholesky cholesky(CholeskyMethod::kAuto, threads);
    cholesky.analyze(e.hessian);
    ShiftLadder ladder;
    const double shift = factor_with_diagonal_shift(cholesky, e.hessian, options, ladder);
    const double factorization = fastest_cpu([&] { cholesky.factorize(e.hessian, shift); });
    const double solve = fastest_cpu([&] { (void)cholesky.solve(e.gradient); });
    std::printf("| %s | %d | %.1f ms | %.1f ms | %.2f | %.1f ms | %.1f ms | %.1f ms | %d |\n", c.label, threads,
                1e3 * best, 1e3 * factorization, best / factorization, 1e3 * assembly, 1e3 * energy, 1e3 * solve,
                factorizations);
  }
}

}  // namespace

/// `--modes CELLS`: 20 modes of a CELLS×CELLS sheet, time and the process's peak memory (its
/// own process: the peak is the computation's alone).
int modes_row(int cells) {
  const auto start = std::chrono::steady_clock::now();
  const Sheet sheet = square_sheet(cells);
  const double build = timed_since(start);
  ModeOptions options;
  options.count = kLargeModeCount;
  const auto modes = compute_linear_modes(sheet, options);
  if (!modes.ok()) {
    std::fprintf(stderr, "scale_bench: %s\n", modes.status().message().c_str());
    return 1;
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("| %dx%d (%d vertices), %d modes | %.2f s (sheet %.2f s) | %.0f MiB | %d restarts |\n", cells, cells,
              sheet.vertex_count(), kLargeModeCount, timed_since(start), build, usage.ru_maxrss / 1024.0,
              modes->restarts);
  return 0;
}

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc > 2 && std::strcmp(argv[1], "--modes") == 0) return modes_row(std::atoi(argv[2]));
  const bool small = argc > 1 && std::strcmp(argv[1], "--small") == 0;
  std::printf("modalfold scale benchmark (hinge model, paper's material)\n\n");
  std::vector<std::pair<const char*, int>> sizes = {{"40x40", 40}};
  if (!small) sizes.push_back({"160x160", 160});
  std::vector<Sheet> sheets;
  sheets.reserve(sizes.size());  // cases point into it
  std::vector<Case> cases;
  for (const auto& [label, cells] : sizes) {
    sheets.push_back(square_sheet(cells));
    const Sheet& sheet = sheets.back();
    cases.push_back({label, &sheet, bent(sheet, kBend), sheet.hinge_angles(bent(sheet, kTargetBendFactor * kBend))});
  }
  cases.push_back(mode_fold_case("40x40, mode 10 at c = 1, next step", sheets.front()));

  std::printf("## Numeric factorization by BLAS threads (bent sheet's Hessian)\n\n");
  std::printf("| sheet | threads | factorization | speed-up | bit-identical run to run | same bits as 1 thread |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const Case& c : cases) factorization_rows(c);

  std::printf("\n## One Newton iteration ÷ its bare factorization (target <= 1.3)\n\n");
  std::printf("| sheet | threads | iteration | factorization | ratio | assembly E+G+H | energy only | solve | "
              "factorizations in %d iterations |\n",
              kTimedIterations);
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) iteration_rows(c);
  return 0;
}
