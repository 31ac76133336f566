#include "core/solve/static_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/model/sheet.h"

namespace modalfold {
namespace {

/// Inverse-iteration sweeps when looking for negative curvature; the eigenvalue of interest
/// is isolated by the shift, so a few dozen sweeps converge it far beyond what the escape
/// step needs (it only needs a descent direction).
constexpr int kInverseIterations = 30;
/// Forces below this fraction of the membrane force scale are round-off of the membrane
/// stresses (a few hundred ulps); on very thin sheets the bending-relative tolerance can ask
/// for less than that, and the floor keeps such a request attainable.
constexpr double kRoundOffFloor = 1e-13;
/// Relative energy changes below this are summation round-off over the elements (~1e4 ulps).
constexpr double kEnergyNoise = 1e-12;

double max_abs(const Eigen::VectorXd& v) { return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff(); }

}  // namespace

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
      std::vector<Eigen::Triplet<double>> entries;
      extra_->add_derivatives(x, gradient, entries);
      out.gradient += dofs.restrict_sum(gradient);
      std::vector<Eigen::Triplet<double>> reduced;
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

double StaticSolver::factor_with_shift(const SparseUpper& hessian) {
  // Unshifted first (keeps Newton quadratic wherever the Hessian is definite); after a
  // failure, start one decade below the shift that worked last time and grow x10.
  ++factorizations_;
  if (cholesky_.factorize(hessian, 0.0)) return 0.0;
  const double start = shift_memory_ / 10.0;
  const Eigen::Map<const Eigen::VectorXd> values(hessian.valuePtr(), hessian.nonZeros());
  // Mean |diagonal| gives the shift its scale (units of the Hessian, N/m).
  double diagonal_scale = 0.0;
  for (int c = 0; c < hessian.outerSize(); ++c) {
    const int last = hessian.outerIndexPtr()[c + 1] - 1;
    if (last >= hessian.outerIndexPtr()[c] && hessian.innerIndexPtr()[last] == c) {
      diagonal_scale += std::abs(values[last]);
    }
  }
  diagonal_scale /= std::max<Eigen::Index>(1, hessian.cols());
  for (double relative = std::max(start, options_.initial_shift); relative <= options_.max_shift;
       relative *= 10.0) {
    ++factorizations_;
    const double shift = relative * diagonal_scale;
    if (cholesky_.factorize(hessian, shift)) {
      shift_memory_ = relative;
      return shift;
    }
  }
  return -1.0;
}

SolveResult StaticSolver::solve(const Eigen::VectorXd& x0, const Eigen::VectorXd& rest_strains,
                                const NewtonCallback& callback, int max_iterations) {
  const int iteration_limit = max_iterations > 0 ? max_iterations : options_.max_iterations;
  const DofMap& dofs = assembler_.dofs();
  const double force_scale = sheet_->force_scale();
  shift_memory_ = 0.0;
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
    const double floor = kRoundOffFloor * sheet_->membrane_force_scale() / force_scale;
    const bool converged = result.residual <= std::max(options_.tolerance, floor);
    if (converged) {
      ++factorizations_;
      result.stable = cholesky_.factorize(hessian, 0.0);
      last_shift_ = 0.0;
      if (!result.stable) last_shift_ = factor_with_shift(hessian);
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

    const double shift = factor_with_shift(hessian);
    last_shift_ = shift;
    if (shift < 0.0) {
      result.status = SolveStatus::kDiverged;
      return result;
    }
    const Eigen::VectorXd step = -cholesky_.solve(g);
    const double slope = g.dot(step);

    // Armijo backtracking on the energy, from the largest step the extra term allows.
    double alpha = 1.0;
    if (extra_ != nullptr) alpha = std::min(1.0, extra_->max_step(x, dofs.expand(step)));
    bool accepted = false;
    Eigen::VectorXd candidate;
    for (int k = 0; k < options_.max_line_search_steps; ++k, alpha *= options_.backtrack) {
      candidate = x;
      dofs.add_reduced(alpha * step, candidate);
      const double energy = total_energy(candidate, rest_strains);
      if (!std::isfinite(energy)) continue;
      if (energy <= result.energy + options_.armijo * alpha * slope) {
        accepted = true;
        break;
      }
      if (k == 0 && std::abs(energy - result.energy) <= kEnergyNoise * std::max(std::abs(energy), std::abs(result.energy))) {
        // Near the solution the energy change drowns in round-off and says nothing; the
        // force then decides: a first step that reduces it is progress.
        assembler_.evaluate(candidate, rest_strains, true, false, trial);
        if (extra_ != nullptr && extra_->active()) {
          // g includes the extra term's force; compare like with like.
          Eigen::VectorXd extra_gradient = Eigen::VectorXd::Zero(candidate.size());
          std::vector<Eigen::Triplet<double>> unused;
          extra_->add_derivatives(candidate, extra_gradient, unused);
          trial.gradient += dofs.restrict_sum(extra_gradient);
        }
        if (max_abs(trial.gradient) < max_abs(g)) {
          accepted = true;
          break;
        }
      }
    }
    info.step_length = accepted ? alpha : 0.0;
    info.shift = shift;
    if (callback && !callback(info)) {
      result.status = SolveStatus::kCancelled;
      return result;
    }
    if (!accepted) {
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
