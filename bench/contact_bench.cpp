/// Contact benchmark: the cost of self-contact in the static solver on the 40×40 sheet
/// (times on this machine; compare ratios within one run — the machine may be loaded).
///  1. One Newton iteration at a compacted state (mode 30 past first contact, the barrier
///     active) with contact on, against the same iteration without contact (target <= 2×).
///  2. The overhead of kAuto when nothing is near (target <= 5%): per Newton iteration at
///     two states, mode 30 at 60° (before the tips meet, but turned past vertical: no
///     projection embeds it, so the height-field certificate cannot help, and the
///     relative-motion tree keeps the lists instead) and mode 10 at c = 1 (a height field),
///     and over two whole extrapolations to those states; and the share of a kAuto solve's or
///     extrapolation's time spent inside the contact term, timed within the same runs. The
///     two timings of a row alternate, but their difference still drowns in the load of a
///     shared machine (measured here before they alternated, runs of the same code gave +14%
///     to +33% for the mode-30 row and +4% to +23% for the mode-10 row, and -20% to +112%
///     while other work ran); the in-run shares are the figures to compare.
///  3. Contact with periodic images: a free-lattice cell's fold with the cell's self-contact
///     alone against the cell with its 8 neighbours' images, whole and by parts.
///  4. `--flat-fold N`: what contact costs an N×N sheet folded flat onto itself (its memory).
/// Prints markdown tables; `--periodic` prints only those of 3, `--iteration` only the
/// one-iteration rows of 1, `--snap-through` those rows at issue #23's snap-through into
/// contact (40×40 mode 6, the end of step 4 of 10 to 90°).
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string_view>
#include <tuple>
#include <utility>

#include "bench/bench_sheets.h"
#include "bench/bench_timing.h"
#include "core/contact/contact_potential.h"
#include "core/contact/potentials/periodic_image_contact.h"
#include "core/contact/potentials/self_contact_potential.h"
#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"
#include "core/model/sheet_assembler.h"
#include "core/modes/linear_modes.h"
#include "core/solve/merged_hessian.h"
#include "core/solve/solve_memory.h"
#include "core/solve/sparse_cholesky.h"
#include "core/solve/static_solver.h"
#include "core/solve/timed_extra_potential.h"

using namespace modalfold;

namespace {

/// Repetitions per measurement; the minimum is reported (least disturbed by other load).
constexpr int kRepetitions = 7;

double seconds(const std::function<void()>& f) { return bench::fastest_of(f, kRepetitions); }

struct State {
  Eigen::VectorXd x;          ///< converged positions
  Eigen::VectorXd rest;       ///< rest strains there
  Eigen::VectorXd rest_next;  ///< a quarter schedule step further (the next solve's target)
  double contact_energy = 0.0;
  double min_distance = 0.0;
};

State state_of(const Sheet& sheet, const ExtrapolationResult& result) {
  const StepRecord& last = result.steps.back();
  const double step = result.steps.size() > 1
                          ? last.coefficient - result.steps[result.steps.size() - 2].coefficient
                          : last.coefficient;
  State s;
  s.x = last.positions;
  s.rest = sheet.reference_rest_strains() + last.coefficient * result.rest_strain_direction;
  s.rest_next = sheet.reference_rest_strains() +
                (last.coefficient + 0.25 * step) * result.rest_strain_direction;
  s.contact_energy = last.energy.contact;
  s.min_distance = last.min_distance;
  return s;
}

/// Seconds for one Newton iteration from the state toward the next rest strains: a solve
/// capped at one iteration with a one-trial line search, so that with and without contact
/// the work is the same (update, evaluation with derivatives, factorization, step, max_step,
/// one trial energy, and the next iteration's update and evaluation). Each timing gets a
/// contact term (none for kOff) primed with one update at the state before the clock
/// starts, as an extrapolation's term arrives at the state from the iteration before (a term
/// kept across repetitions would start from where the last repetition's step ended, and pay
/// for a second pair search at the state that no real iteration makes).
double one_iteration_seconds(StaticSolver& solver, const Sheet& sheet, const State& state,
                             ContactMode mode) {
  std::unique_ptr<ExtraPotential> contact =
      make_contact_potential(sheet, ContactOptions{mode, 0.0});
  if (contact != nullptr) contact->update(state.x);
  solver.set_extra_potential(contact.get());
  const double elapsed = bench::seconds_of([&] { (void)solver.solve(state.x, state.rest_next); });
  solver.set_extra_potential(nullptr);
  return elapsed;
}

/// The least of kRepetitions timings of a and of b, taken in alternation, so that a drift in
/// the machine's load reaches both alike.
std::pair<double, double> interleaved(const std::function<double()>& a,
                                      const std::function<double()>& b) {
  std::pair<double, double> best{1e300, 1e300};
  for (int r = 0; r < kRepetitions; ++r) {
    best.first = std::min(best.first, a());
    best.second = std::min(best.second, b());
  }
  return best;
}

/// The same for one Newton iteration at the state without contact and with it in `mode`.
std::pair<double, double> iteration_seconds(const Sheet& sheet, const State& state,
                                            ContactMode mode) {
  NewtonOptions options;
  options.max_iterations = 1;
  options.max_line_search_steps = 1;
  StaticSolver solver(sheet, options);
  return interleaved([&] { return one_iteration_seconds(solver, sheet, state, ContactMode::kOff); },
                     [&] { return one_iteration_seconds(solver, sheet, state, mode); });
}

/// Share of a kAuto solve's time (the one-iteration solve of one_iteration_seconds, repeated,
/// each with a freshly primed term) spent inside the contact term, measured in the same runs.
double auto_share_per_iteration(const Sheet& sheet, const State& state) {
  NewtonOptions options;
  options.max_iterations = 1;
  options.max_line_search_steps = 1;
  StaticSolver solver(sheet, options);
  double total = 0.0, in_contact = 0.0;
  for (int r = 0; r < kRepetitions; ++r) {
    SelfContactPotential contact(sheet, ContactOptions{ContactMode::kAuto, 0.0});
    contact.update(state.x);
    TimedExtraPotential timed(contact);
    solver.set_extra_potential(&timed);
    const auto start = std::chrono::steady_clock::now();
    (void)solver.solve(state.x, state.rest_next);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    in_contact += timed.seconds();
  }
  solver.set_extra_potential(nullptr);
  return in_contact / total;
}

/// Of the steps' wall time, the part spent inside the contact term, over several runs.
struct ContactShare {
  double contact = 0.0, total = 0.0;
  void add(const ExtrapolationResult& run) {
    for (const StepRecord& step : run.steps) {
      contact += step.contact_seconds;
      total += step.seconds;
    }
  }
  double share() const { return total > 0.0 ? contact / total : 0.0; }
  /// What the contact term adds to the rest of the same runs.
  double overhead() const { return total > contact ? contact / (total - contact) : 0.0; }
};

/// A whole extrapolation without contact and with kAuto, timed in alternation.
struct WholeRuns {
  double seconds_off = 0.0, seconds_auto = 0.0;
  int iterations_off = 0, iterations_auto = 0;
  ContactShare share;  ///< of the kAuto runs
};

WholeRuns whole_runs(const Sheet& sheet, const LinearModes& modes, ExtrapolationRequest request) {
  WholeRuns out;
  ExtrapolationRequest with_auto = request;
  request.contact.mode = ContactMode::kOff;
  with_auto.contact.mode = ContactMode::kAuto;
  std::tie(out.seconds_off, out.seconds_auto) = interleaved(
      [&] {
        return bench::seconds_of([&] {
          out.iterations_off = extrapolate(sheet, modes, request)->total_newton_iterations;
        });
      },
      [&] {
        return bench::seconds_of([&] {
          const auto run = extrapolate(sheet, modes, with_auto);
          out.iterations_auto = run->total_newton_iterations;
          out.share.add(*run);
        });
      });
  return out;
}

/// The cost of contact with a periodic cell's images (periodic_image_contact.h): the
/// example free-lattice cell (examples/scenes/periodic_cell_free_lattice.json) folded in
/// mode 3 to 170° (linearised) in 10 steps with contact on, the cell's self-contact alone
/// against the cell with its 8 neighbours' images, and the contact term's parts at the
/// fold's last state.
void periodic_image_rows() {
  SheetSpec spec;
  spec.mesh = std::move(rectangle_sheet(0.1, 0.1, 10, 10, TriangulationPattern::kUniform)).value();
  spec.material = IsotropicMaterial{4e6, 0.2, 5e-4, 500.0};
  PeriodicBoundary periodic;
  periodic.lattice_vector_0 = Eigen::Vector3d(0.1, 0, 0);
  periodic.lattice_vector_1 = Eigen::Vector3d(0, 0.1, 0);
  periodic.free_lattice = true;
  spec.boundary.periodic = periodic;
  const Sheet cell = std::move(Sheet::create(std::move(spec))).value();
  const LinearModes modes = bench::lowest_modes(cell, 12);
  ExtrapolationRequest fold = bench::contact_fold(3, 170.0, 10);
  ExtrapolationRequest with_images = fold;
  fold.contact.periodic_images = false;
  int iterations_cell = 0, iterations_images = 0;
  ContactShare share_cell, share_images;
  Eigen::VectorXd last;
  const auto [cell_seconds, images_seconds] = interleaved(
      [&] {
        return bench::seconds_of([&] {
          const auto run = extrapolate(cell, modes, fold);
          iterations_cell = run->total_newton_iterations;
          share_cell.add(*run);
        });
      },
      [&] {
        return bench::seconds_of([&] {
          const auto run = extrapolate(cell, modes, with_images);
          iterations_images = run->total_newton_iterations;
          share_images.add(*run);
          last = run->steps.back().positions;
        });
      });
  SelfContactPotential alone(cell, fold.contact);
  PeriodicImageContact patch(cell, with_images.contact);
  alone.update(last);
  patch.update(last);
  auto parts = [&](ExtraPotential& term) {
    Eigen::VectorXd gradient = Eigen::VectorXd::Zero(last.size());
    std::vector<Eigen::Triplet<double>> entries;
    const Eigen::VectorXd step =
        Eigen::VectorXd::Constant(last.size(), 1e-3 * cell.mean_edge_length());
    return std::array<double, 3>{seconds([&] { term.update(last); }), seconds([&] {
                                   gradient.setZero();
                                   entries.clear();
                                   term.add_derivatives(last, gradient, entries);
                                 }),
                                 seconds([&] { (void)term.max_step(last, step); })};
  };
  const auto alone_parts = parts(alone);
  const auto patch_parts = parts(patch);
  std::printf(
      "\n## Contact with periodic images (%d-vertex free-lattice cell, patch of %d vertices)\n\n",
      cell.vertex_count(), patch.patch().mesh.vertex_count);
  std::printf("| measurement | cell alone | cell and its 8 images | ratio |\n|---|---|---|---|\n");
  std::printf(
      "| extrapolation mode 3 to 170°, 10 steps, kOn (%d / %d iterations) | %.0f ms | %.0f ms | "
      "%.2fx |\n",
      iterations_cell, iterations_images, 1e3 * cell_seconds, 1e3 * images_seconds,
      images_seconds / cell_seconds);
  std::printf("| share of those steps inside the contact term | %.1f%% | %.1f%% | |\n",
              100.0 * share_cell.share(), 100.0 * share_images.share());
  const char* names[] = {"update (pair search, constraints)", "gradient and Hessian",
                         "max_step (CCD) of a small step"};
  for (int k = 0; k < 3; ++k) {
    std::printf("| %s at the last state | %.3f ms | %.3f ms | %.2fx |\n", names[k],
                1e3 * alone_parts[k], 1e3 * patch_parts[k], patch_parts[k] / alone_parts[k]);
  }
}

/// One Newton iteration at a state in contact: a solve capped at one iteration with and
/// without contact, and the iteration by parts.
void contact_iteration_rows(const Sheet& sheet, const State& dense) {
  const auto [off, on] = iteration_seconds(sheet, dense, ContactMode::kOn);
  std::printf("| measurement | without contact | with contact | ratio | target |\n");
  std::printf("|---|---|---|---|---|\n");
  std::printf(
      "| Newton solve capped at one iteration, compacted state, kOn (barrier active) | %.2f ms | "
      "%.2f ms | %.2fx | <= 2x |\n",
      1e3 * off, 1e3 * on, on / off);
  // One Newton iteration at the compacted state by parts, the same linear algebra on both
  // sides (the whole-solve rows above also differ in how many shifted factorizations each
  // Hessian needs: without the barrier the compacted state's Hessian is indefinite).
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kOn, 0.0});
  contact.update(dense.x);
  SheetAssembler assembler(sheet, sheet.solver_dofs(), {});
  const DofMap& dofs = assembler.dofs();
  Evaluation evaluation;
  assembler.evaluate(dense.x, dense.rest_next, true, true, evaluation);
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(dense.x.size());
  std::vector<Eigen::Triplet<double>> entries;
  contact.add_derivatives(dense.x, gradient, entries);
  // Elastic + contact Hessian on the free DOFs, as StaticSolver::evaluate_total combines them.
  MergedHessian merged;
  const SparseUpper& combined = merged.merge(evaluation.hessian, entries, dofs);
  auto combine = [&] { (void)merged.merge(evaluation.hessian, entries, dofs); };
  // A shift that makes both matrices positive definite, so that each factorization succeeds once.
  double diagonal = 0.0;
  for (int c = 0; c < evaluation.hessian.cols(); ++c)
    diagonal += std::abs(evaluation.hessian.coeff(c, c));
  const double shift = 1e-2 * diagonal / evaluation.hessian.cols();
  SparseCholesky elastic_factor, combined_factor;
  elastic_factor.analyze(evaluation.hessian);
  combined_factor.analyze(combined);
  const Eigen::VectorXd step =
      Eigen::VectorXd::Constant(dofs.free_count(), 1e-4 * sheet.mean_edge_length());
  Eigen::VectorXd trial = dense.x;
  dofs.add_reduced(step, trial);
  const double t_evaluate =
      seconds([&] { assembler.evaluate(dense.x, dense.rest_next, true, true, evaluation); });
  const double t_factor =
      seconds([&] { (void)elastic_factor.factorize(evaluation.hessian, shift); });
  const double t_factor_combined =
      seconds([&] { (void)combined_factor.factorize(combined, shift); });
  const double t_solve = seconds([&] { (void)elastic_factor.solve(evaluation.gradient); });
  Evaluation trial_evaluation;
  const double t_trial =
      seconds([&] { assembler.evaluate(trial, dense.rest_next, false, false, trial_evaluation); });
  const double t_update = seconds([&] { contact.update(dense.x); });
  const double t_energy = seconds([&] { (void)contact.energy(dense.x); });
  const double t_derivatives = seconds([&] {
    gradient.setZero();
    entries.clear();
    contact.add_derivatives(dense.x, gradient, entries);
  });
  const double t_combine = seconds(combine);
  const Eigen::VectorXd full_step = dofs.expand(step);
  const double t_step = seconds([&] { (void)contact.max_step(dense.x, full_step); });
  const double t_trial_contact = seconds([&] { (void)contact.energy(trial); });
  const double plain = t_evaluate + t_factor + t_solve + t_trial;
  const double with = t_evaluate + t_update + t_energy + t_derivatives + t_combine +
                      t_factor_combined + t_solve + t_step + t_trial + t_trial_contact;
  std::printf(
      "\n| one Newton iteration by parts, compacted state (%zu constraints, %zu kept candidates) | "
      "without | "
      "with contact |\n|---|---|---|\n",
      contact.constraints().size(), contact.broad_phase().candidates().size());
  std::printf("| elastic energy, gradient, Hessian | %.3f ms | %.3f ms |\n", 1e3 * t_evaluate,
              1e3 * t_evaluate);
  std::printf(
      "| contact update (narrow phase) + energy + gradient and Hessian (%zu entries) | — | %.3f ms "
      "|\n",
      entries.size(), 1e3 * (t_update + t_energy + t_derivatives));
  std::printf(
      "| combine elastic + contact Hessian (the solver's MergedHessian, same pattern) | — | %.3f "
      "ms |\n",
      1e3 * t_combine);
  std::printf("| factorization (%ld / %ld nonzeros) | %.3f ms | %.3f ms |\n",
              static_cast<long>(evaluation.hessian.nonZeros()),
              static_cast<long>(combined.nonZeros()), 1e3 * t_factor, 1e3 * t_factor_combined);
  std::printf("| solve | %.3f ms | %.3f ms |\n", 1e3 * t_solve, 1e3 * t_solve);
  std::printf("| max_step (CCD) | — | %.3f ms |\n", 1e3 * t_step);
  std::printf("| one line-search trial energy | %.3f ms | %.3f ms |\n", 1e3 * t_trial,
              1e3 * (t_trial + t_trial_contact));
  std::printf("| **total** | **%.2f ms** | **%.2f ms (%.2fx)** |\n", 1e3 * plain, 1e3 * with,
              with / plain);
}

/// Issue #23's contact case, `extrapolate --mode 6 --max-fold-angle 90 --steps 10` on the
/// 40×40 sheet (contact auto), to the end of its step 4, where it snaps through into contact:
/// the same four steps (evenly spread in measured angle), then the one-iteration rows there.
void snap_through_rows(const Sheet& sheet, const LinearModes& modes) {
  constexpr int kSnapThroughStep = 4;
  constexpr double kDegreesPerStep = 9.0;
  ExtrapolationRequest request;
  request.modes = {{6, 1.0}};
  request.max_fold_angle_deg = kSnapThroughStep * kDegreesPerStep;
  request.steps = kSnapThroughStep;
  request.contact.mode = ContactMode::kAuto;
  const double start = bench::steady_seconds();
  const auto run = extrapolate(sheet, modes, request);
  const double seconds = bench::steady_seconds() - start;
  if (!run.ok() || run->steps.empty()) {
    std::printf("fold failed: %s\n",
                run.ok() ? run->failure.to_string().c_str() : run.status().to_string().c_str());
    return;
  }
  const State state = state_of(sheet, *run);
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kOn, 0.0});
  contact.update(state.x);
  std::printf(
      "\n## Issue #23's snap-through, 40x40 mode 6 to %.0f° (%zu steps, %d iterations, %.1f s): "
      "%zu active constraints, min distance %.3g m\n\n",
      *request.max_fold_angle_deg, run->steps.size(), run->total_newton_iterations, seconds,
      contact.constraints().size(), state.min_distance);
  contact_iteration_rows(sheet, state);
}

/// How far above the bottom half the flat fold lays the top half, in units of d̂: well inside
/// the barrier, so that every pair of the two layers within reach is active.
constexpr double kFlatFoldGapFraction = 0.5;

/// The process's peak resident memory so far [bytes] (the kernel's high-water mark).
double peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * static_cast<double>(usage.ru_maxrss);
}

/// The sheet with its top half (beyond the middle row) mirrored onto the bottom half, `gap`
/// above it: the most contact one layer can have.
Eigen::VectorXd folded_flat(const Sheet& sheet, double gap) {
  Eigen::VectorXd x = sheet.reference_positions();
  double lo = x[1], hi = x[1];
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    lo = std::min(lo, x[3 * v + 1]);
    hi = std::max(hi, x[3 * v + 1]);
  }
  const double middle = 0.5 * (lo + hi);
  const double rounding = 1e-3 * sheet.mean_edge_length();
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    if (x[3 * v + 1] <= middle + rounding) continue;
    x[3 * v + 1] = 2.0 * middle - x[3 * v + 1];
    x[3 * v + 2] = gap;
  }
  return x;
}

/// What contact costs at the flat fold of a cells × cells sheet (docs/contact.md, "Memory of a
/// fold with contact"): the active constraints, the Hessian entries the term emits (per
/// constraint), the peak RSS of a Newton solve capped at one iteration without contact and then
/// with it (the process's high-water mark: run alone), and the two solves' times.
void flat_fold_rows(int cells) {
  const Sheet sheet = bench::square_sheet(cells);
  const Eigen::VectorXd x =
      folded_flat(sheet, kFlatFoldGapFraction * default_activation_distance(sheet));
  const Eigen::VectorXd rest = sheet.reference_rest_strains();
  NewtonOptions options;
  options.max_iterations = 1;
  options.max_line_search_steps = 1;
  StaticSolver solver(sheet, options);
  const double plain = bench::seconds_of([&] { (void)solver.solve(x, rest); });
  const double plain_peak = peak_rss_bytes();
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kOn, 0.0});
  contact.update(x);
  const std::size_t constraints = contact.constraints().size();
  const std::size_t entries = contact.hessian_entry_count(x);
  solver.set_extra_potential(&contact);
  const double with = bench::seconds_of([&] { (void)solver.solve(x, rest); });
  const double with_peak = peak_rss_bytes();
  // What the solve's runtime memory check counts for it (solve_memory.h), per face: the
  // merged pattern's factor from its symbolic analysis and the entries at their bytes each.
  SheetAssembler assembler(sheet, sheet.solver_dofs(), {});
  Evaluation evaluation;
  assembler.evaluate(x, rest, true, true, evaluation);
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(x.size());
  std::vector<Eigen::Triplet<double>> emitted;
  contact.add_derivatives(x, gradient, emitted);
  MergedHessian merged;
  SparseCholesky cholesky;
  cholesky.analyze(merged.merge(evaluation.hessian, emitted, assembler.dofs()));
  const double counted = static_cast<double>(analysed_factor_bytes(cholesky)) +
                         static_cast<double>(entries) * kExtraHessianEntryBytes;
  std::printf(
      "| flat fold %dx%d | active constraints | Hessian entries (per constraint) | peak RSS "
      "without → with contact | the runtime check's count (per face) | one-iteration solve "
      "without → with contact |\n|---|---|---|---|---|---|\n",
      cells, cells);
  std::printf(
      "| | %zu | %.2fM (%.1f) | %.0f → %.0f MB | %.0f MB (%.1f KiB) | %.0f → %.0f ms (%.2fx) |\n",
      constraints, 1e-6 * static_cast<double>(entries),
      static_cast<double>(entries) / static_cast<double>(std::max<std::size_t>(1, constraints)),
      1e-6 * plain_peak, 1e-6 * with_peak, 1e-6 * counted,
      counted / 1024.0 / static_cast<double>(sheet.mesh().faces.rows()), 1e3 * plain, 1e3 * with,
      with / plain);
}

}  // namespace

int main(int argc, char** argv) {
  // `--periodic`: only the periodic-image rows (seconds, where the rest takes minutes).
  if (argc > 1 && std::string_view(argv[1]) == "--periodic") {
    periodic_image_rows();
    return 0;
  }
  // `--flat-fold N`: only the memory and iteration rows of an N×N sheet folded flat.
  if (argc > 2 && std::string_view(argv[1]) == "--flat-fold") {
    flat_fold_rows(std::atoi(argv[2]));
    return 0;
  }
  // `--iteration`: only the compacted state's one-iteration rows.
  const bool iteration_only = argc > 1 && std::string_view(argv[1]) == "--iteration";
  const int cells = 40;
  const Sheet sheet = bench::square_sheet(cells);
  const LinearModes modes = bench::lowest_modes(sheet, 32);
  // `--snap-through`: the same rows at the end of issue #23's snap-through into contact.
  if (argc > 1 && std::string_view(argv[1]) == "--snap-through") {
    snap_through_rows(sheet, modes);
    return 0;
  }

  // Compacted: mode 30, 15° per step, 8 steps (the tips meet near step 5).
  const ExtrapolationRequest compact = bench::contact_fold(30, 120.0, 8);
  const auto compacted = extrapolate(sheet, modes, compact);
  if (!compacted.ok() || compacted->steps.empty()) {
    std::printf("compaction failed: %s\n", compacted.ok() ? compacted->failure.to_string().c_str()
                                                          : compacted.status().to_string().c_str());
    return 1;
  }
  const State dense = state_of(sheet, *compacted);

  // Nothing near: mode 30 at 60°.
  ExtrapolationRequest open = compact;
  open.max_linearised_fold_angle_deg = 60.0;
  open.steps = 4;
  open.contact.mode = ContactMode::kOff;
  const auto opened = extrapolate(sheet, modes, open);
  const State far = state_of(sheet, *opened);

  std::printf("\n## Contact cost on the %dx%d sheet (%d vertices)\n\n", cells, cells,
              sheet.vertex_count());
  std::printf(
      "Compacted state: mode 30 at %.0f° (%zu steps%s), contact energy %.3g J, min distance %.3g m "
      "(d̂ %.3g m).\n\n",
      *compact.max_linearised_fold_angle_deg, compacted->steps.size(),
      compacted->completed ? "" : ", incomplete", dense.contact_energy, dense.min_distance,
      0.1 * sheet.mean_edge_length());

  contact_iteration_rows(sheet, dense);
  if (iteration_only) return 0;
  std::printf("\n");
  const auto [far_off, far_auto] = iteration_seconds(sheet, far, ContactMode::kAuto);

  // Whole extrapolation with nothing near: kOff against kAuto.
  const WholeRuns whole = whole_runs(sheet, modes, open);

  // The same for issue #3's extrapolation task, a gentler schedule: its Newton steps move
  // the sheet less, so the far certificate spares more of them a pair search.
  ExtrapolationRequest gentle;
  gentle.modes = {{10, 1.0}};
  gentle.max_coefficient = 1.0;
  gentle.steps = 10;
  gentle.contact.mode = ContactMode::kOff;
  // The same one-iteration measurement at the end of that schedule: a gently folded sheet,
  // still a height field over one plane (height_field_certificate.h), where the mode-30
  // state above has its tips turned past vertical and is not.
  const State gentle_end = state_of(sheet, *extrapolate(sheet, modes, gentle));
  const auto [gentle_iteration_off, gentle_iteration_auto] =
      iteration_seconds(sheet, gentle_end, ContactMode::kAuto);
  const WholeRuns gentle_whole = whole_runs(sheet, modes, gentle);

  std::printf("| measurement | without contact | with contact | ratio | target |\n");
  std::printf("|---|---|---|---|---|\n");
  std::printf(
      "| Newton solve capped at one iteration, nothing near (mode 30 at 60°, tips past vertical), "
      "kAuto | %.2f ms | %.2f ms | %+.1f%% | <= 5%% |\n",
      1e3 * far_off, 1e3 * far_auto, 100.0 * (far_auto / far_off - 1.0));
  std::printf(
      "| Newton solve capped at one iteration, nothing near (mode 10 at c = 1, a height field), "
      "kAuto | %.2f ms | %.2f ms | %+.1f%% | <= 5%% |\n",
      1e3 * gentle_iteration_off, 1e3 * gentle_iteration_auto,
      100.0 * (gentle_iteration_auto / gentle_iteration_off - 1.0));
  std::printf(
      "| extrapolation mode 30 to 60° (4 steps, %d / %d iterations), kAuto | %.0f ms | %.0f ms | "
      "%+.1f%% | "
      "<= 5%% |\n",
      whole.iterations_off, whole.iterations_auto, 1e3 * whole.seconds_off,
      1e3 * whole.seconds_auto, 100.0 * (whole.seconds_auto / whole.seconds_off - 1.0));
  std::printf(
      "| extrapolation mode 10 to c = 1 (10 steps, %d / %d iterations; issue #3's task), kAuto | "
      "%.0f ms | %.0f ms | %+.1f%% | <= 5%% |\n",
      gentle_whole.iterations_off, gentle_whole.iterations_auto, 1e3 * gentle_whole.seconds_off,
      1e3 * gentle_whole.seconds_auto,
      100.0 * (gentle_whole.seconds_auto / gentle_whole.seconds_off - 1.0));
  std::printf("\n(min of %d runs each, the two of a row taken in alternation)\n", kRepetitions);
  std::printf(
      "\nShare of a kAuto one-iteration solve spent in the contact term, nothing near (same "
      "runs): mode 30 at 60° %.1f%%, mode 10 at c = 1 %.1f%% (target <= 5%%)\n",
      100.0 * auto_share_per_iteration(sheet, far),
      100.0 * auto_share_per_iteration(sheet, gentle_end));
  std::printf(
      "Share of the kAuto extrapolations' steps spent in the contact term (StepRecord::"
      "contact_seconds, same runs; overhead against the rest of the run = share / (1 - share)): "
      "mode 30 to 60° %.1f%% (overhead %+.1f%%), mode 10 to c = 1 %.1f%% (overhead %+.1f%%) "
      "(target <= 5%%)\n",
      100.0 * whole.share.share(), 100.0 * whole.share.overhead(),
      100.0 * gentle_whole.share.share(), 100.0 * gentle_whole.share.overhead());

  // A smooth deforming step, z displacement from −h/2 to h/2 across the sheet's x extent (a
  // common translation would not use up the kept lists' margin).
  const Eigen::VectorXd& X = sheet.reference_positions();
  double x_lo = X[0], x_hi = X[0];
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    x_lo = std::min(x_lo, X[3 * v]);
    x_hi = std::max(x_hi, X[3 * v]);
  }
  Eigen::VectorXd big = Eigen::VectorXd::Zero(dense.x.size());
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kOn, 0.0});
  contact.update(dense.x);
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    big[3 * v + 2] = sheet.mean_edge_length() * ((X[3 * v] - x_lo) / (x_hi - x_lo) - 0.5);
  }
  std::printf(
      "\n(max_step for a smooth deforming step of up to h/2, which needs a swept search: %.3f "
      "ms)\n",
      1e3 * seconds([&] { (void)contact.max_step(dense.x, big); }));
  periodic_image_rows();
  return 0;
}
