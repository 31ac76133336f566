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
/// 320×320 sheet, 20 modes: time and peak memory); `--contact STATEFILE` only the contact
/// row (one Newton iteration with contact active ÷ the same without, 40×40 mode 6 in its
/// snap-through into contact; the state is saved in STATEFILE for the next run).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "bench/bench_sheets.h"
#include "bench/bench_timing.h"
#include "core/contact/contact_potential.h"
#include "core/contact/potentials/self_contact_potential.h"
#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"
#include "core/model/sheet_assembler.h"
#include "core/modes/linear_modes.h"
#include "core/modes/strain_space_mode.h"
#include "core/solve/merged_hessian.h"
#include "core/solve/shifted_factorization.h"
#include "core/solve/sparse_cholesky.h"
#include "core/solve/static_solver.h"
#include "core/solve/timed_extra_potential.h"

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

/// Activation distances, in d̂, of the padded patterns the contact parts compare.
constexpr double kPaddingFactors[] = {1.0, 1.25, 1.5, 2.0};

/// Modes asked of the large sheet (the row).
constexpr int kLargeModeCount = 20;

double timed_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double fastest(const std::function<void()>& f) { return bench::fastest_of(f, kRepetitions); }

double fastest_cpu(const std::function<void()>& f) {
  return bench::fastest_of(f, kRepetitions, bench::process_cpu_seconds);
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
  return {label, &sheet, x + step * solver.rest_strain_sensitivity(x, direction),
          rest + step * direction};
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
      if (run == 0)
        first = solution;
      else
        repeatable =
            std::memcmp(first.data(), solution.data(), sizeof(double) * solution.size()) == 0;
    }
    if (threads == 1) {
      reference = first;
      one_thread = t;
    }
    const bool same_as_one =
        std::memcmp(reference.data(), first.data(), sizeof(double) * first.size()) == 0;
    std::printf("| %s | %d | %.1f ms | %.2f | %s | %s |\n", c.label, threads, 1e3 * t,
                one_thread / t, repeatable ? "yes" : "NO", same_as_one ? "yes" : "no");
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
    std::printf("| %s | %d | %.1f ms | %.1f ms | %.2f | %.1f ms | %.1f ms | %.1f ms | %d |\n",
                c.label, threads, 1e3 * best, 1e3 * factorization, best / factorization,
                1e3 * assembly, 1e3 * energy, 1e3 * solve, factorizations);
  }
}

}  // namespace

/// `--modes CELLS`: 20 modes of a CELLS×CELLS sheet, time and the process's peak memory (its
/// own process: the peak is the computation's alone).
int modes_row(int cells) {
  const auto start = std::chrono::steady_clock::now();
  const Sheet sheet = bench::square_sheet(cells);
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
  const double cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                     1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  std::printf(
      "| %dx%d (%d vertices), %d modes | %.2f s (sheet %.2f s) | %.2f s | %.0f MiB | %d restarts "
      "|\n",
      cells, cells, sheet.vertex_count(), kLargeModeCount, timed_since(start), build, cpu,
      usage.ru_maxrss / 1024.0, modes->restarts);
  return 0;
}

/// The contact case: 40×40, mode 6 folded to a measured 90° in kFoldSteps steps; its
/// step kContactStep (a snap-through into contact) is the state.
constexpr int kContactMode = 6;
constexpr double kContactFoldDegrees = 90.0;
constexpr int kContactStep = 4;
/// The timed solve goes from the state a quarter of a schedule step further, as the
/// contact bench's rows do.
constexpr double kNextStepFraction = 0.25;

/// The state, read from `path` when a previous run saved it there (computing it takes a
/// few thousand Newton iterations), else computed and saved: positions, rest strains, the next
/// rest strains.
bool contact_state(const Sheet& sheet, const std::string& path, Eigen::VectorXd& x,
                   Eigen::VectorXd& rest, Eigen::VectorXd& rest_next) {
  const Eigen::Index n = 3 * sheet.vertex_count(), m = sheet.strain_count();
  x.resize(n);
  rest.resize(m);
  rest_next.resize(m);
  if (std::FILE* in = std::fopen(path.c_str(), "rb")) {
    const bool read = std::fread(x.data(), sizeof(double), n, in) == static_cast<size_t>(n) &&
                      std::fread(rest.data(), sizeof(double), m, in) == static_cast<size_t>(m) &&
                      std::fread(rest_next.data(), sizeof(double), m, in) == static_cast<size_t>(m);
    std::fclose(in);
    if (read) return true;
  }
  ModeOptions mode_options;
  mode_options.count = 12;
  const LinearModes modes = *compute_linear_modes(sheet, mode_options);
  ExtrapolationRequest request;
  request.modes = {{kContactMode, 1.0}};
  request.max_fold_angle_deg = kContactFoldDegrees;
  request.steps = kFoldSteps;
  ExtrapolationCallbacks callbacks;
  std::vector<StepRecord> steps;
  callbacks.on_step = [&](const StepRecord& step) {
    steps.push_back(step);
    std::fprintf(stderr, "step %d: %d iterations, contact %s\n", step.step, step.newton_iterations,
                 step.contact_active ? "active" : "not active");
    return step.step < kContactStep;
  };
  (void)extrapolate(sheet, modes, request, callbacks);  // cancelled after kContactStep
  if (static_cast<int>(steps.size()) < kContactStep) return false;
  const double c = steps.back().coefficient;
  const double previous = steps.size() > 1 ? steps[steps.size() - 2].coefficient : 0.0;
  const Eigen::VectorXd direction = strain_space_mode(sheet, modes.vectors.col(kContactMode));
  x = steps.back().positions;
  rest = sheet.reference_rest_strains() + c * direction;
  rest_next = sheet.reference_rest_strains() + (c + kNextStepFraction * (c - previous)) * direction;
  if (std::FILE* out = std::fopen(path.c_str(), "wb")) {
    std::fwrite(x.data(), sizeof(double), n, out);
    std::fwrite(rest.data(), sizeof(double), m, out);
    std::fwrite(rest_next.data(), sizeof(double), m, out);
    std::fclose(out);
  }
  return true;
}

/// An ExtraPotential that forwards to another and records the CPU seconds of each call, by
/// method, in call order: where the contact iteration's time goes inside the solve.
class CallTimedPotential final : public ExtraPotential {
 public:
  explicit CallTimedPotential(ExtraPotential& inner) : inner_(inner) {}
  bool update(const Eigen::VectorXd& x) override {
    return timed("update", [&] { return inner_.update(x); });
  }
  bool active() const override { return inner_.active(); }
  double energy(const Eigen::VectorXd& x) const override {
    return timed("energy", [&] { return inner_.energy(x); });
  }
  void add_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& gradient,
                       std::vector<Eigen::Triplet<double>>& hessian) const override {
    timed("derivatives", [&] {
      inner_.add_derivatives(x, gradient, hessian);
      return 0;
    });
  }
  void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const override {
    timed("gradient", [&] {
      inner_.add_gradient(x, gradient);
      return 0;
    });
  }
  double max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const override {
    return timed("step bound", [&] { return inner_.max_step(x, dx); });
  }
  double min_distance() const override { return inner_.min_distance(); }
  /// "name ms, name ms, ..." in call order.
  std::string calls() const {
    std::string out;
    for (const auto& [name, seconds] : calls_) {
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, "%s%s %.1f", out.empty() ? "" : ", ", name,
                    1e3 * seconds);
      out += buffer;
    }
    return out;
  }

 private:
  template <typename F>
  auto timed(const char* name, F&& f) const -> decltype(f()) {
    const double start = bench::process_cpu_seconds();
    auto result = f();
    calls_.emplace_back(name, bench::process_cpu_seconds() - start);
    return result;
  }
  ExtraPotential& inner_;
  mutable std::vector<std::pair<const char*, double>> calls_;
};

/// CPU seconds of one Newton iteration from the state toward the next rest strains (a solve
/// capped at one iteration with a one-trial line search, as in contact_bench) with a
/// contact term in `mode` primed at the state, and the share of its wall time spent inside
/// the term (the term times itself in wall time).
std::pair<double, double> contact_iteration(StaticSolver& solver, const Sheet& sheet,
                                            const Eigen::VectorXd& x,
                                            const Eigen::VectorXd& rest_next, ContactMode mode,
                                            std::string* calls = nullptr) {
  std::unique_ptr<ExtraPotential> contact =
      make_contact_potential(sheet, ContactOptions{mode, 0.0});
  if (contact == nullptr)
    return {
        bench::seconds_of([&] { (void)solver.solve(x, rest_next); }, bench::process_cpu_seconds),
        0.0};
  contact->update(x);
  CallTimedPotential call_timed(*contact);
  TimedExtraPotential timed_contact(call_timed);
  solver.set_extra_potential(&timed_contact);
  double wall = 0.0;
  const double seconds = bench::seconds_of(
      [&] { wall = bench::seconds_of([&] { (void)solver.solve(x, rest_next); }); },
      bench::process_cpu_seconds);
  solver.set_extra_potential(nullptr);
  if (calls != nullptr) *calls = call_timed.calls();
  return {seconds, timed_contact.seconds() / wall};
}

/// CPU seconds of f, the fastest of kRepetitions, each after `prepare` (untimed).
double fastest_cpu_after(const std::function<void()>& prepare, const std::function<void()>& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < kRepetitions; ++r) {
    prepare();
    best = std::min(best, bench::seconds_of(f, bench::process_cpu_seconds));
  }
  return best;
}

/// A kAuto contact term with activation distance `dhat` (0: derived) updated at x.
std::unique_ptr<SelfContactPotential> primed_contact(
    const Sheet& sheet, const Eigen::VectorXd& x, double dhat = 0.0,
    ContactHessian hessian = ContactHessian::kAdaptive) {
  auto contact = std::make_unique<SelfContactPotential>(
      sheet, ContactOptions{ContactMode::kAuto, dhat}, hessian);
  contact->update(x);
  return contact;
}

/// The contact term's own parts at x: a fresh term's first update, its projected and exact
/// derivatives (into buffers that kept their memory, as the solver's does).
void contact_term_parts(const Sheet& sheet, const Eigen::VectorXd& x,
                        std::vector<Eigen::Triplet<double>>& entries, Eigen::VectorXd& gradient) {
  std::unique_ptr<SelfContactPotential> contact;
  const double update = fastest_cpu_after(
      [&] { contact = std::make_unique<SelfContactPotential>(sheet, ContactOptions{}); },
      [&] { contact->update(x); });
  auto derivatives_of = [&](const SelfContactPotential& term) {
    return fastest_cpu_after(
        [&] {
          gradient = Eigen::VectorXd::Zero(x.size());
          entries.clear();
        },
        [&] { term.add_derivatives(x, gradient, entries); });
  };
  const double exact = derivatives_of(*primed_contact(sheet, x, 0.0, ContactHessian::kExact));
  const double projected = derivatives_of(*contact);  // entries: the projected ones
  std::printf(
      "| a fresh term's update | %.1f |\n| derivatives, projected / exact | %.1f / %.1f |\n",
      1e3 * update, 1e3 * projected, 1e3 * exact);
}

/// CHOLMOD's analysis and factorization of `merged` under AMD and nested dissection, against
/// the elastic matrix's.
void factor_parts(const SparseUpper& merged, const SparseUpper& elastic) {
  for (const auto& [name, ordering] :
       {std::pair{"AMD", CholeskyOrdering::kAuto},
        std::pair{"nested dissection", CholeskyOrdering::kNestedDissection}}) {
    double analysis[2], factor[2], values[2];
    for (int k = 0; k < 2; ++k) {
      const SparseUpper& m = k == 0 ? merged : elastic;
      SparseCholesky cholesky(CholeskyMethod::kAuto, 1, ordering);
      analysis[k] = fastest_cpu([&] { cholesky.analyze(m); });
      factor[k] = fastest_cpu([&] { (void)cholesky.factorize(m); });
      values[k] = 1e-6 * static_cast<double>(cholesky.factor_values());
    }
    std::printf(
        "| %s: analysis, factorization, factor values (elastic alone) | %.1f, %.1f, "
        "%.2fM (%.1f, %.1f, %.2fM) |\n",
        name, 1e3 * analysis[0], 1e3 * factor[0], values[0], 1e3 * analysis[1], 1e3 * factor[1],
        values[1]);
  }
}

/// What a merged pattern padded with the pairs within f d̂ (explicit zeros for those beyond
/// d̂) costs the factorization: the pattern of a term with activation distance f d̂.
void padded_pattern_rows(const Sheet& sheet, const Eigen::VectorXd& x, const Evaluation& elastic,
                         const DofMap& dofs) {
  const double dhat = primed_contact(sheet, x)->activation_distance();
  for (double f : kPaddingFactors) {
    std::unique_ptr<SelfContactPotential> wide =
        primed_contact(sheet, x, f * dhat, ContactHessian::kProjected);
    Eigen::VectorXd gradient = Eigen::VectorXd::Zero(x.size());
    std::vector<Eigen::Triplet<double>> entries;
    wide->add_derivatives(x, gradient, entries);
    MergedHessian padded;
    const SparseUpper& m = padded.merge(elastic.hessian, entries, dofs);
    SparseCholesky cholesky;
    cholesky.analyze(m);
    const double factor = fastest_cpu([&] { (void)cholesky.factorize(m); });
    std::printf(
        "| pattern of the pairs within %.2f d̂ (%zu): entries, factor values, "
        "factorization | %ldk, %.2fM, %.1f |\n",
        f, wide->constraints().size(), static_cast<long>(m.nonZeros() / 1000),
        1e-6 * static_cast<double>(cholesky.factor_values()), 1e3 * factor);
  }
}

/// The contact iteration's parts at the state (CPU ms, the fastest of kRepetitions): the
/// term's update and derivatives, the merge into the elastic Hessian (a new pattern, then
/// the same), the analysis and factorization, padded patterns, and the step bound along the
/// Newton step with a line-search trial's energy (each on a term primed afresh).
void contact_parts(const Sheet& sheet, const Eigen::VectorXd& x, const Eigen::VectorXd& rest) {
  SheetAssembler assembler(sheet, sheet.solver_dofs());
  const DofMap& dofs = assembler.dofs();
  Evaluation elastic;
  assembler.evaluate(x, rest, true, true, elastic);
  std::printf("\n| part (CPU ms) | value |\n|---|---|\n");
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd gradient;
  contact_term_parts(sheet, x, entries, gradient);
  // A new pattern on a merge that kept its memory: alternated with the entries less their
  // last 36 triplets (part of the last constraint's upper triangle: another sequence).
  const std::vector<Eigen::Triplet<double>> fewer(entries.begin(), entries.end() - 36);
  MergedHessian merged;
  const double new_pattern =
      fastest_cpu_after([&] { (void)merged.merge(elastic.hessian, fewer, dofs); },
                        [&] { (void)merged.merge(elastic.hessian, entries, dofs); });
  const double same_pattern =
      fastest_cpu([&] { (void)merged.merge(elastic.hessian, entries, dofs); });
  std::printf("| merge, new pattern / same | %.1f / %.1f |\n", 1e3 * new_pattern,
              1e3 * same_pattern);
  const SparseUpper& total = merged.matrix();
  factor_parts(total, elastic.hessian);
  padded_pattern_rows(sheet, x, elastic, dofs);
  SparseCholesky cholesky;
  cholesky.analyze(total);
  NewtonOptions options;
  ShiftLadder ladder;
  (void)factor_with_diagonal_shift(cholesky, total, options, ladder);
  const Eigen::VectorXd force = elastic.gradient + dofs.restrict_sum(gradient);
  const Eigen::VectorXd step = dofs.expand(-cholesky.solve(force));
  std::unique_ptr<SelfContactPotential> contact;
  double alpha = 1.0;
  const double bound =
      fastest_cpu_after([&] { contact = primed_contact(sheet, x); },
                        [&] { alpha = std::min(1.0, contact->max_step(x, step)); });
  const Eigen::VectorXd trial = x + alpha * step;
  const double energy = fastest_cpu_after([&] { contact = primed_contact(sheet, x); },
                                          [&] { (void)contact->energy(trial); });
  std::printf("| step bound (step %.3f) / trial energy | %.1f / %.1f |\n", alpha, 1e3 * bound,
              1e3 * energy);
}

/// `--contact STATEFILE`: one Newton iteration with contact active against the same without
/// (target <= 2x), at the snap-through state.
int contact_rows(const std::string& path) {
  const Sheet sheet = bench::square_sheet(40);
  Eigen::VectorXd x, rest, rest_next;
  if (!contact_state(sheet, path, x, rest, rest_next)) {
    std::fprintf(stderr, "scale_bench: the contact state could not be computed\n");
    return 1;
  }
  NewtonOptions options;
  options.max_iterations = 1;
  options.max_line_search_steps = 1;
  StaticSolver solver(sheet, options);
  double off = std::numeric_limits<double>::infinity(), on = off, inside = 0.0;
  std::string calls, fastest_calls;
  for (int r = 0; r < kRepetitions; ++r) {  // alternated, so that a drift in load reaches both
    off = std::min(off, contact_iteration(solver, sheet, x, rest_next, ContactMode::kOff).first);
    const auto [seconds, in_term] =
        contact_iteration(solver, sheet, x, rest_next, ContactMode::kAuto, &calls);
    if (seconds < on) {
      on = seconds;
      inside = in_term;
      fastest_calls = calls;
    }
  }
  std::printf(
      "| 40x40 mode %d, step %d of %g deg in %d steps | %.1f ms | %.1f ms (%.0f%% inside the "
      "contact term) | "
      "%.2f |\n",
      kContactMode, kContactStep, kContactFoldDegrees, kFoldSteps, 1e3 * off, 1e3 * on,
      1e2 * inside, on / off);
  std::printf("\nInside the term, in call order (CPU ms): %s\n", fastest_calls.c_str());
  contact_parts(sheet, x, rest_next);
  return 0;
}

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc > 2 && std::strcmp(argv[1], "--modes") == 0) {
    std::printf(
        "| sheet | wall time | process CPU time | peak memory | restarts "
        "|\n|---|---|---|---|---|\n");
    return modes_row(std::atoi(argv[2]));
  }
  if (argc > 2 && std::strcmp(argv[1], "--contact") == 0) {
    std::printf(
        "| state | iteration, contact off | contact auto (active) | ratio (target <= 2) "
        "|\n|---|---|---|---|\n");
    return contact_rows(argv[2]);
  }
  const bool small = argc > 1 && std::strcmp(argv[1], "--small") == 0;
  std::printf("modalfold scale benchmark (hinge model, paper's material)\n\n");
  std::vector<std::pair<const char*, int>> sizes = {{"40x40", 40}};
  if (!small) sizes.push_back({"160x160", 160});
  std::vector<Sheet> sheets;
  sheets.reserve(sizes.size());  // cases point into it
  std::vector<Case> cases;
  for (const auto& [label, cells] : sizes) {
    sheets.push_back(bench::square_sheet(cells));
    const Sheet& sheet = sheets.back();
    cases.push_back({label, &sheet, bent(sheet, kBend),
                     sheet.hinge_angles(bent(sheet, kTargetBendFactor * kBend))});
  }
  cases.push_back(mode_fold_case("40x40, mode 10 at c = 1, next step", sheets.front()));

  std::printf("## Numeric factorization by BLAS threads (bent sheet's Hessian)\n\n");
  std::printf(
      "| sheet | threads | factorization | speed-up | bit-identical run to run | same bits as 1 "
      "thread |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const Case& c : cases) factorization_rows(c);

  std::printf("\n## One Newton iteration ÷ its bare factorization (target <= 1.3)\n\n");
  std::printf(
      "| sheet | threads | iteration | factorization | ratio | assembly E+G+H | energy only | "
      "solve | "
      "factorizations in %d iterations |\n",
      kTimedIterations);
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) iteration_rows(c);
  return 0;
}
