#include "core/folding/compliant_solver.h"

#include <algorithm>
#include <cmath>

#include "core/model/sheet.h"
#include "core/solve/line_search.h"
#include "core/solve/shifted_factorization.h"
#include "core/solve/static_solver.h"

namespace modalfold {

CompliantSolver::CompliantSolver(const Sheet& sheet, const Eigen::VectorXd& constraint, const NewtonOptions& options)
    : sheet_(&sheet),
      options_(options),
      assembler_(sheet, sheet.solver_dofs(),
                 AssemblyOptions{options.threads, options.projection}) {
  cholesky_.analyze(assembler_.pattern());
  constraint_ = assembler_.dofs().restrict_sum(constraint);
}

SolveResult CompliantSolver::solve(const Eigen::VectorXd& x0, const NewtonCallback& callback) {
  const DofMap& dofs = assembler_.dofs();
  const Eigen::VectorXd& rest = sheet_->reference_rest_strains();
  const Eigen::VectorXd& a = constraint_;
  const double a_squared = a.squaredNorm();
  SolveResult result;
  result.positions = x0;
  Eigen::VectorXd& x = result.positions;
  Evaluation evaluation, trial;
  ShiftLadder ladder;
  for (int iteration = 0;; ++iteration) {
    assembler_.evaluate(x, rest, true, true, evaluation);
    const Eigen::VectorXd& g = evaluation.gradient;
    // The force left after removing its component along the constraint normal (the
    // multiplier's share) is what equilibrium on the constraint surface must cancel.
    const Eigen::VectorXd tangential = g - (a.dot(g) / a_squared) * a;
    result.energy = evaluation.energy.total();
    result.residual = tangential.cwiseAbs().maxCoeff() / sheet_->force_scale();
    result.gradient_norm = tangential.norm();
    result.iterations = iteration;
    if (!std::isfinite(result.energy) || !std::isfinite(result.residual)) {
      result.status = SolveStatus::kDiverged;
      return result;
    }
    NewtonIterationInfo info{iteration, result.energy, result.residual, result.gradient_norm, 0.0, 0.0};
    if (result.residual <= std::max(options_.tolerance, round_off_residual_floor(*sheet_))) {
      result.status = SolveStatus::kConverged;
      result.stable = cholesky_.factorize(evaluation.hessian, 0.0);
      if (callback && !callback(info)) result.status = SolveStatus::kCancelled;
      return result;
    }
    if (iteration >= options_.max_iterations) {
      result.status = SolveStatus::kMaxIterations;
      return result;
    }
    const double shift = factor_with_diagonal_shift(cholesky_, evaluation.hessian, options_, ladder);
    if (shift < 0.0) {
      result.status = SolveStatus::kDiverged;
      return result;
    }
    // KKT: H dx + a λ = −g, aᵀ dx = 0  →  dx = −H⁻¹(g + a λ), λ = −aᵀH⁻¹g / aᵀH⁻¹a.
    const Eigen::VectorXd Hg = cholesky_.solve(g);
    const Eigen::VectorXd Ha = cholesky_.solve(a);
    const double lambda = -a.dot(Hg) / a.dot(Ha);
    const Eigen::VectorXd step = -(Hg + lambda * Ha);
    const double slope = g.dot(step);
    Eigen::VectorXd candidate;
    auto tangential_force = [&](const Eigen::VectorXd& gradient) {
      return (gradient - (a.dot(gradient) / a_squared) * a).cwiseAbs().maxCoeff();
    };
    // Near the solution the energy change is round-off (Armijo then backtracks to nothing,
    // as the static solver's would: measured, a periodic cell stuck at residual 1e-6 with
    // steps of 1e-7): a first step that reduces the tangential force is progress.
    auto reduces_force = [&](double) {
      assembler_.evaluate(candidate, rest, true, false, trial);
      return tangential_force(trial.gradient) < tangential_force(g);
    };
    const LineSearchOutcome line_search = armijo_backtracking(
        options_, result.energy, slope, 1.0,
        [&](double alpha) {
          candidate = x;
          dofs.add_reduced(alpha * step, candidate);
          assembler_.evaluate(candidate, rest, false, false, trial);
          return trial.energy.total();
        },
        reduces_force);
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

}  // namespace modalfold
