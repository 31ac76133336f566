#include "core/solve/static_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/model/sheet.h"
#include "core/solve/line_search.h"

namespace modalfold {
namespace {

/// Inverse-iteration sweeps when looking for negative curvature; the eigenvalue of interest
/// is isolated by the shift, so a few dozen sweeps converge it far beyond what the escape
/// step needs (it only needs a descent direction).
constexpr int kInverseIterations = 30;

double max_abs(const Eigen::VectorXd& v) { return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff(); }

}  // namespace

double round_off_residual_floor(const Sheet& sheet) {
  return kRoundOffFloor * sheet.membrane_force_scale() / sheet.force_scale();
}

const char* solve_status_name(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kStalled: return "stalled";
    case SolveStatus::kMaxIterations: return "max_iterations";
    case SolveStatus::kDiverged: return "diverged";
    case SolveStatus::kCancelled: return "cancelled";
  }
  return "unknown";
}

StaticSolver::StaticSolver(const Sheet& sheet, const NewtonOptions& options)
    : sheet_(&sheet),
      options_(options),
      assembler_(sheet, sheet.solver_dofs(),
                 AssemblyOptions{options.threads, options.projection}) {
  cholesky_.analyze(assembler_.pattern());
  analysed_outer_.assign(assembler_.pattern().outerIndexPtr(),
                         assembler_.pattern().outerIndexPtr() + assembler_.pattern().outerSize() + 1);
  analysed_inner_.assign(assembler_.pattern().innerIndexPtr(),
                         assembler_.pattern().innerIndexPtr() + assembler_.pattern().nonZeros());
}

const SparseUpper& StaticSolver::evaluate_total(const Eigen::VectorXd& x, const Eigen::VectorXd& rest,
                                                bool derivatives, Evaluation& out) {
  assembler_.evaluate(x, rest, derivatives, derivatives, out);
  const SparseUpper* hessian = &out.hessian;
  if (extra_ != nullptr && extra_->active()) {
    out.energy.contact = extra_->energy(x);
    if (derivatives) {
      const DofMap& dofs = assembler_.dofs();
      Eigen::VectorXd gradient = Eigen::VectorXd::Zero(x.size());
      std::vector<Eigen::Triplet<double>>& entries = extra_entries_;
      entries.clear();
      extra_->add_derivatives(x, gradient, entries);
      out.gradient += dofs.restrict_sum(gradient);
      std::vector<Eigen::Triplet<double>>& reduced = merged_entries_;
      reduced.clear();
      reduced.reserve(entries.size() + out.hessian.nonZeros());
      for (int c = 0; c < out.hessian.outerSize(); ++c) {
        for (SparseUpper::InnerIterator it(out.hessian, c); it; ++it) reduced.emplace_back(it.row(), it.col(), it.value());
      }
      // Pᵀ H P entry by entry (one weight-1 entry per DOF except on a free lattice's seam).
      for (const auto& t : entries) {
        for (const DofEntry& r : dofs.entries(t.row())) {
          for (const DofEntry& q : dofs.entries(t.col())) {
            if (r.index <= q.index)
              reduced.emplace_back(r.index, q.index, r.weight * q.weight * t.value());
          }
        }
      }
      combined_.resize(out.hessian.rows(), out.hessian.cols());
      combined_.setFromTriplets(reduced.begin(), reduced.end());
      combined_.makeCompressed();
      hessian = &combined_;
    }
  }
  if (derivatives) {
    // Re-analyse only when the sparsity pattern differs from the analysed one.
    const bool same = hessian->outerSize() + 1 == static_cast<Eigen::Index>(analysed_outer_.size()) &&
                      hessian->nonZeros() == static_cast<Eigen::Index>(analysed_inner_.size()) &&
                      std::equal(analysed_outer_.begin(), analysed_outer_.end(), hessian->outerIndexPtr()) &&
                      std::equal(analysed_inner_.begin(), analysed_inner_.end(), hessian->innerIndexPtr());
    if (!same) {
      cholesky_.analyze(*hessian);
      analysed_outer_.assign(hessian->outerIndexPtr(), hessian->outerIndexPtr() + hessian->outerSize() + 1);
      analysed_inner_.assign(hessian->innerIndexPtr(), hessian->innerIndexPtr() + hessian->nonZeros());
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

SolveResult StaticSolver::solve(const Eigen::VectorXd& x0, const Eigen::VectorXd& rest_strains,
                                const NewtonCallback& callback, int max_iterations) {
  const int iteration_limit = max_iterations > 0 ? max_iterations : options_.max_iterations;
  const DofMap& dofs = assembler_.dofs();
  const double force_scale = sheet_->force_scale();
  ladder_.memory = 0.0;
  SolveResult result;
  result.positions = x0;
  Eigen::VectorXd& x = result.positions;
  Evaluation trial;

  for (int iteration = 0;; ++iteration) {
    if (extra_ != nullptr) extra_->update(x);
    const SparseUpper& hessian = evaluate_total(x, rest_strains, true, evaluation_);
    const Eigen::VectorXd& g = evaluation_.gradient;
    result.energy = evaluation_.energy.total();
    result.residual = max_abs(g) / force_scale;
    result.gradient_norm = g.norm();
    result.iterations = iteration;
    if (!std::isfinite(result.energy) || !std::isfinite(result.residual)) {
      result.status = SolveStatus::kDiverged;
      return result;
    }
    const double floor = round_off_residual_floor(*sheet_);
    const bool converged = result.residual <= std::max(options_.tolerance, floor);
    if (converged) {
      // Stable: the exact reduced Hessian factors unshifted. An unstable state keeps the
      // shifted factorization for negative_curvature_direction().
      last_shift_ = factor_with_diagonal_shift(cholesky_, hessian, options_, ladder_);
      result.stable = last_shift_ == 0.0;
      result.status = SolveStatus::kConverged;
    }
    NewtonIterationInfo info{iteration, result.energy, result.residual, result.gradient_norm, 0.0, 0.0};
    if (converged) {
      if (callback && !callback(info)) result.status = SolveStatus::kCancelled;
      return result;
    }
    if (iteration >= iteration_limit) {
      result.status = SolveStatus::kMaxIterations;
      return result;
    }

    const double shift = factor_with_diagonal_shift(cholesky_, hessian, options_, ladder_);
    last_shift_ = shift;
    if (shift < 0.0) {
      result.status = SolveStatus::kDiverged;
      return result;
    }
    const Eigen::VectorXd step = -cholesky_.solve(g);
    const double slope = g.dot(step);

    // Armijo backtracking on the energy, from the largest step the extra term allows.
    const double alpha0 = extra_ != nullptr ? std::min(1.0, extra_->max_step(x, dofs.expand(step))) : 1.0;
    Eigen::VectorXd candidate;
    auto energy_at = [&](double alpha) {
      candidate = x;
      dofs.add_reduced(alpha * step, candidate);
      return total_energy(candidate, rest_strains);
    };
    // Where the energy change is round-off, a first step that reduces the force is progress.
    auto reduces_force = [&](double) {
      assembler_.evaluate(candidate, rest_strains, true, false, trial);
      if (extra_ != nullptr && extra_->active()) {
        // g includes the extra term's force; compare like with like.
        Eigen::VectorXd extra_gradient = Eigen::VectorXd::Zero(candidate.size());
        std::vector<Eigen::Triplet<double>> unused;
        extra_->add_derivatives(candidate, extra_gradient, unused);
        trial.gradient += dofs.restrict_sum(extra_gradient);
      }
      return max_abs(trial.gradient) < max_abs(g);
    };
    const LineSearchOutcome line_search =
        armijo_backtracking(options_, result.energy, slope, alpha0, energy_at, reduces_force);
    info.step_length = line_search.alpha;
    info.shift = shift;
    if (callback && !callback(info)) {
      result.status = SolveStatus::kCancelled;
      return result;
    }
    if (!line_search.accepted) {
      result.status = SolveStatus::kStalled;
      return result;
    }
    x = candidate;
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
