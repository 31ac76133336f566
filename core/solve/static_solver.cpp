#include "core/solve/static_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/common/enum_table.h"
#include "core/model/sheet.h"
#include "core/solve/column_groups.h"
#include "core/solve/geodesic_acceleration.h"
#include "core/solve/line_search.h"
#include "core/solve/solve_memory.h"
#include "core/solve/trust_region.h"

namespace modalfold {
namespace {

/// Inverse-iteration sweeps when looking for negative curvature; the eigenvalue of interest
/// is isolated by the shift, so a few dozen sweeps converge it far beyond what the escape
/// step needs (it only needs a descent direction).
constexpr int kInverseIterations = 30;

/// How far a shifted step may be lengthened (2^8 times): enough to leave a saddle in a few
/// iterations where the shift lets its escape grow by ~10 % per iteration (measured on the
/// first step of 40x40 mode 7: 27 iterations at residual ~1e-4 growing 1.11x each).
constexpr int kMaxSaddleStepDoublings = 8;

/// The trust-region step is accepted when the energy falls by more than this fraction of
/// the model's prediction (any real decrease: a rejected step costs a factorization).
constexpr double kAcceptRatio = 1e-4;
/// The first trust radius, in units of the sheet's RMS-displacement scale (mean edge length
/// times √vertices): a step moving every vertex by about one edge.
constexpr double kInitialRadiusEdges = 1.0;
/// Cap on the radius a solve starts with, relative to the first radius. Measured on
/// fold_bench (first steps off the flat 40x40 sheet, modes 6-12 / the main job): carried
/// uncapped 533 / 1907 iterations (mode 8 of the main job 538 alone), capped at 0.25
/// 454 / 1551, at 0.1 433 / 1500.
constexpr double kSolveStartRadiusFraction = 0.1;
/// A radius this far below the initial one is below double precision of the positions: the
/// solve has stalled (the line search's 40 halvings reach about the same).
constexpr double kMinRadiusFraction = 1e-12;

double max_abs(const Eigen::VectorXd& v) { return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff(); }

}  // namespace

double round_off_residual_floor(const Sheet& sheet) {
  return kRoundOffFloor * sheet.membrane_force_scale() / sheet.force_scale();
}

const char* solve_status_name(SolveStatus status) {
  static constexpr TableRow<SolveStatus, const char*> kNames[] = {
      {SolveStatus::kConverged, "converged"},
      {SolveStatus::kStalled, "stalled"},
      {SolveStatus::kMaxIterations, "max_iterations"},
      {SolveStatus::kDiverged, "diverged"},
      {SolveStatus::kCancelled, "cancelled"},
      {SolveStatus::kMemoryExceeded, "memory_exceeded"}};
  return lookup_or(kNames, status, "unknown");
}

StaticSolver::StaticSolver(const Sheet& sheet, const NewtonOptions& options, NewtonMethod method)
    : sheet_(&sheet),
      options_(options),
      method_(method),
      assembler_(sheet, sheet.solver_dofs(), AssemblyOptions{options.threads, options.projection}),
      cholesky_(CholeskyMethod::kAuto, options.threads),
      initial_radius_(kInitialRadiusEdges * sheet.mean_edge_length() *
                      std::sqrt(static_cast<double>(sheet.vertex_count()))),
      radius_(initial_radius_) {
  cholesky_.set_column_groups(vertex_groups(assembler_.dofs()));
  cholesky_.analyze(assembler_.pattern());
  analysed_outer_.assign(
      assembler_.pattern().outerIndexPtr(),
      assembler_.pattern().outerIndexPtr() + assembler_.pattern().outerSize() + 1);
  analysed_inner_.assign(assembler_.pattern().innerIndexPtr(),
                         assembler_.pattern().innerIndexPtr() + assembler_.pattern().nonZeros());
}

const SparseUpper& StaticSolver::evaluate_total(const Eigen::VectorXd& x,
                                                const Eigen::VectorXd& rest, bool derivatives,
                                                Evaluation& out) {
  assembler_.evaluate(x, rest, derivatives, derivatives, out);
  const SparseUpper* hessian = &out.hessian;
  std::size_t extra_entries = 0;
  if (extra_ != nullptr && extra_->active()) {
    out.energy.contact = extra_->energy(x);
    if (derivatives) {
      // The entries, and the factor they will be merged into (at least the present one),
      // must fit the solve's memory before any of them is allocated.
      if (options_.memory_limit_bytes > 0 || options_.memory_grant) {
        extra_entries = extra_->hessian_entry_count(x);
        memory_failure_ = check_solve_memory(analysed_factor_bytes(cholesky_), extra_entries,
                                             options_.memory_limit_bytes, options_.memory_grant);
        if (!memory_failure_.ok()) return out.hessian;
      }
      const DofMap& dofs = assembler_.dofs();
      Eigen::VectorXd gradient = Eigen::VectorXd::Zero(x.size());
      std::vector<Eigen::Triplet<double>>& entries = extra_entries_;
      entries.clear();
      extra_->add_derivatives(x, gradient, entries);
      out.gradient += dofs.restrict_sum(gradient);
      hessian = &combined_.merge(out.hessian, entries, dofs);
    }
  }
  if (derivatives) {
    // Re-analyse only when the sparsity pattern differs from the analysed one.
    const bool same =
        hessian->outerSize() + 1 == static_cast<Eigen::Index>(analysed_outer_.size()) &&
        hessian->nonZeros() == static_cast<Eigen::Index>(analysed_inner_.size()) &&
        std::equal(analysed_outer_.begin(), analysed_outer_.end(), hessian->outerIndexPtr()) &&
        std::equal(analysed_inner_.begin(), analysed_inner_.end(), hessian->innerIndexPtr());
    if (!same) {
      cholesky_.analyze(*hessian);
      analysed_outer_.assign(hessian->outerIndexPtr(),
                             hessian->outerIndexPtr() + hessian->outerSize() + 1);
      analysed_inner_.assign(hessian->innerIndexPtr(),
                             hessian->innerIndexPtr() + hessian->nonZeros());
      // The symbolic analysis knows the new factor's size before its values are allocated.
      memory_failure_ = check_solve_memory(analysed_factor_bytes(cholesky_), extra_entries,
                                           options_.memory_limit_bytes, options_.memory_grant);
    }
    current_hessian_ = hessian;
  }
  return *hessian;
}

double StaticSolver::total_energy(const Eigen::VectorXd& x, const Eigen::VectorXd& rest) {
  Evaluation trial;
  assembler_.evaluate(x, rest, false, false, trial);
  double energy = trial.energy.total();
  if (extra_ != nullptr && extra_->active()) energy += extra_->energy(x);
  return energy;
}

/// The static solve's Newton problem: the force is the free-DOF gradient of the elastic and
/// the extra energy; the step is the solver's line search or trust region.
class StaticSolver::Iteration final : public NewtonProblem {
 public:
  Iteration(StaticSolver& solver, const Eigen::VectorXd& rest) : solver_(solver), rest_(rest) {}

  NewtonMeasures evaluate(const Eigen::VectorXd& x) override {
    if (solver_.extra_ != nullptr) solver_.extra_->update(x);
    solver_.evaluate_total(x, rest_, true, solver_.evaluation_);
    const Eigen::VectorXd& g = solver_.evaluation_.gradient;
    return {solver_.evaluation_.energy.total(), max_abs(g) / solver_.sheet_->force_scale(),
            g.norm(), !solver_.memory_failure_.ok()};
  }

  bool settle() override {
    // Stable: the exact reduced Hessian factors unshifted. An unstable state keeps the
    // shifted factorization for negative_curvature_direction().
    solver_.last_shift_ = factor_with_diagonal_shift(solver_.cholesky_, *solver_.current_hessian_,
                                                     solver_.options_, solver_.ladder_);
    return solver_.last_shift_ == 0.0;
  }

  NewtonStep step(const Eigen::VectorXd& x, double energy) override {
    return solver_.method_ == NewtonMethod::kTrustRegion
               ? solver_.trust_region_step(x, rest_, *solver_.current_hessian_, energy)
               : solver_.line_search_step(x, rest_, *solver_.current_hessian_, energy);
  }

  const Eigen::VectorXd& candidate() const override { return solver_.candidate_; }

 private:
  StaticSolver& solver_;
  const Eigen::VectorXd& rest_;
};

SolveResult StaticSolver::solve(const Eigen::VectorXd& x0, const Eigen::VectorXd& rest_strains,
                                const NewtonCallback& callback, int max_iterations) {
  const int iteration_limit = max_iterations > 0 ? max_iterations : options_.max_iterations;
  ladder_.memory = 0.0;
  memory_failure_ = Status{};
  // A solve starts near its equilibrium (a continuation predictor): a radius grown over a
  // long descent before would let its first steps jump to another branch.
  radius_ = std::min(radius_, kSolveStartRadiusFraction * initial_radius_);
  Iteration iteration(*this, rest_strains);
  return run_newton(iteration, x0, std::max(options_.tolerance, round_off_residual_floor(*sheet_)),
                    iteration_limit, callback);
}

const Eigen::VectorXd& StaticSolver::total_gradient(const Eigen::VectorXd& state,
                                                    const Eigen::VectorXd& rest) {
  Evaluation& trial = trial_evaluation_;
  assembler_.evaluate(state, rest, true, false, trial);
  if (extra_ != nullptr && extra_->active()) {
    // The current gradient includes the extra term's force; compare like with like (the
    // gradient alone: a Hessian here would be built and thrown away at every force check).
    Eigen::VectorXd extra_gradient = Eigen::VectorXd::Zero(state.size());
    extra_->add_gradient(state, extra_gradient);
    trial.gradient += assembler_.dofs().restrict_sum(extra_gradient);
  }
  return trial.gradient;
}

bool StaticSolver::reduces_force(const Eigen::VectorXd& candidate, const Eigen::VectorXd& rest,
                                 double max_force) {
  return max_abs(total_gradient(candidate, rest)) < max_force;
}

NewtonStep StaticSolver::line_search_step(const Eigen::VectorXd& x, const Eigen::VectorXd& rest,
                                          const SparseUpper& hessian, double energy) {
  const DofMap& dofs = assembler_.dofs();
  const Eigen::VectorXd& g = evaluation_.gradient;
  NewtonStep outcome;
  const double shift = factor_with_diagonal_shift(cholesky_, hessian, options_, ladder_);
  last_shift_ = shift;
  outcome.shift = shift;
  if (shift < 0.0) {
    outcome.diverged = true;
    return outcome;
  }
  const Eigen::VectorXd step = -cholesky_.solve(g);
  const double slope = g.dot(step);
  const bool extra_active = extra_ != nullptr && extra_->active();
  Eigen::VectorXd acceleration;
  if (method_ == NewtonMethod::kGeodesicAcceleration) {
    auto gradient_at = [&](const Eigen::VectorXd& offset) -> Eigen::VectorXd {
      // The extra term is defined only where the straight path there stays valid.
      if (extra_active && extra_->max_step(x, dofs.expand(offset)) < 1.0)
        return Eigen::VectorXd::Constant(offset.size(), std::numeric_limits<double>::quiet_NaN());
      candidate_ = x;
      dofs.add_reduced(offset, candidate_);
      return total_gradient(candidate_, rest);
    };
    acceleration = geodesic_acceleration(
        g, step, gradient_at, [&](const Eigen::VectorXd& rhs) { return cholesky_.solve(rhs); });
  }

  // Armijo backtracking on the energy (along the curve, its slope at 0 the step's), from the
  // largest step the extra term allows. Along finite rotations the trial point is checked
  // instead: the straight segment to it must be valid for the extra term (CCD), which keeps
  // the path intersection-free however far the straight step would have gone.
  const bool follow = follows_rotations();
  // The path's per-face rotations and stretches depend on x and the step only: built once
  // for all the trials below.
  std::optional<RotationFollowingPath::Step> followed;
  if (follow) followed.emplace(rotation_path_->along(x, dofs.expand(step)));
  const double alpha0 =
      extra_ != nullptr && !follow ? std::min(1.0, extra_->max_step(x, dofs.expand(step))) : 1.0;
  auto energy_at = [&](double alpha) {
    if (follow) {
      followed->positions(alpha, candidate_);
      if (extra_ != nullptr && extra_->max_step(x, candidate_ - x) < 1.0)
        return std::numeric_limits<double>::infinity();
      return total_energy(candidate_, rest);
    }
    candidate_ = x;
    dofs.add_reduced(alpha * step, candidate_);
    if (acceleration.size() > 0) {
      // Off the straight path, the extra term holds if the second leg, from the straight
      // point to the curve's, is valid too (the two legs join x to the trial point).
      const Eigen::VectorXd bend = curvilinear_offset(step, acceleration, alpha) - alpha * step;
      if (!extra_active || extra_->max_step(candidate_, dofs.expand(bend)) >= 1.0)
        dofs.add_reduced(bend, candidate_);
    }
    return total_energy(candidate_, rest);
  };
  // Where the energy change is round-off, a first step that reduces the force is progress.
  const double max_force = max_abs(g);
  auto round_off = [&](double) { return reduces_force(candidate_, rest, max_force); };
  LineSearchOutcome line_search =
      armijo_backtracking(options_, energy, slope, alpha0, energy_at, round_off);
  if (follow && line_search.accepted && shift > 0.0 && line_search.alpha == alpha0) {
    // A shifted step taken whole is short along the negative curvature it escapes (with
    // the straight path, kept as it was for comparison: follow_rotations off).
    line_search.alpha =
        expand_while_decreasing(alpha0, line_search.energy, kMaxSaddleStepDoublings, energy_at);
  }
  outcome.step_length = line_search.alpha;
  outcome.accepted = line_search.accepted;
  outcome.stalled = !line_search.accepted;
  return outcome;
}

NewtonStep StaticSolver::trust_region_step(const Eigen::VectorXd& x, const Eigen::VectorXd& rest,
                                           const SparseUpper& hessian, double energy) {
  const DofMap& dofs = assembler_.dofs();
  const Eigen::VectorXd& g = evaluation_.gradient;
  NewtonStep outcome;
  const double max_shift = options_.max_shift * mean_abs_diagonal(hessian);
  const TrustRegionStep region =
      modalfold::trust_region_step(cholesky_, hessian, g, radius_, region_shift_, max_shift);
  ladder_.factorizations += region.factorizations;
  last_shift_ = region.shift;
  outcome.shift = region.shift;
  if (region.step.size() == 0) {
    outcome.diverged = true;
    return outcome;
  }
  // The next indefinite Hessian starts its search at this shift (a definite one forgets it).
  region_shift_ = region.indefinite ? region.shift : 0.0;
  // The extra term (CCD) may allow only part of the step.
  const double fraction =
      extra_ != nullptr ? std::min(1.0, extra_->max_step(x, dofs.expand(region.step))) : 1.0;
  auto energy_at = [&](double alpha) {
    candidate_ = x;
    dofs.add_reduced(alpha * region.step, candidate_);
    return total_energy(candidate_, rest);
  };
  const double trial_energy = energy_at(fraction);
  const double predicted = region.predicted(fraction);
  const double step_norm = fraction * region.step.norm();
  double ratio =
      std::isfinite(trial_energy) && predicted < 0.0 ? (trial_energy - energy) / predicted : -1.0;
  if (std::isfinite(trial_energy) && energy_change_is_round_off(energy, trial_energy)) {
    // The energy change is round-off: near a solution the force judges the step instead.
    ratio = reduces_force(candidate_, rest, max_abs(g)) ? 1.0 : -1.0;
  }
  if (ratio > kAcceptRatio) {
    outcome.accepted = true;
    outcome.step_length = fraction;
    radius_ = next_trust_radius(radius_, ratio, step_norm);
    return outcome;
  }
  // Rejected: backtrack along the step (energy evaluations only) rather than pay another
  // iteration's factorizations at a smaller radius; the radius becomes the length taken.
  if (region.slope < 0.0) {
    const LineSearchOutcome back = armijo_backtracking(options_, energy, region.slope,
                                                       options_.backtrack * fraction, energy_at);
    if (back.accepted) {
      outcome.accepted = true;
      outcome.step_length = back.alpha;
      radius_ = back.alpha * region.step.norm();
      return outcome;
    }
  }
  radius_ = next_trust_radius(radius_, ratio, step_norm);
  outcome.stalled = radius_ < kMinRadiusFraction * initial_radius_;
  return outcome;
}

bool StaticSolver::follows_rotations() {
  if (!options_.follow_rotations || method_ != NewtonMethod::kLineSearch) return false;
  if (!rotation_path_) rotation_path_.emplace(sheet_->mesh(), assembler_.dofs());
  return rotation_path_->usable();
}

void StaticSolver::follow_step(const Eigen::VectorXd& x, const Eigen::VectorXd& step, double alpha,
                               Eigen::VectorXd& out) {
  if (follows_rotations()) {
    rotation_path_->positions(x, step, alpha, out);
  } else {
    out = x + alpha * step;
  }
}

Eigen::VectorXd StaticSolver::solve_last_hessian(const Eigen::VectorXd& rhs) const {
  return cholesky_.solve(rhs);
}

Eigen::VectorXd StaticSolver::rest_strain_sensitivity(const Eigen::VectorXd& x,
                                                      const Eigen::VectorXd& direction) {
  const Eigen::VectorXd force_derivative = assembler_.rest_strain_force_derivative(x, direction);
  // No factorization (no solve yet, or its first factorization failed): no tangent to offer.
  if (!cholesky_.factorized()) return Eigen::VectorXd::Zero(x.size());
  return assembler_.dofs().expand(-cholesky_.solve(force_derivative));
}

bool StaticSolver::negative_curvature_direction(Eigen::VectorXd& direction, double& curvature) {
  if (last_shift_ <= 0.0 || !cholesky_.factorized()) return false;
  const int n = assembler_.dofs().free_count();
  // Deterministic start: a fixed pseudo-random vector.
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = std::sin(1.0 + 12.9898 * i);
  v.normalize();
  for (int k = 0; k < kInverseIterations; ++k) {
    v = cholesky_.solve(v);
    v.normalize();
  }
  const SparseUpper& H = current_hessian_ != nullptr ? *current_hessian_ : evaluation_.hessian;
  const Eigen::VectorXd Hv = H.selfadjointView<Eigen::Upper>() * v;
  curvature = v.dot(Hv);
  if (!(curvature < 0.0)) return false;
  direction = assembler_.dofs().expand(v);
  return true;
}

}  // namespace modalfold
