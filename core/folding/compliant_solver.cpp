#include "core/folding/compliant_solver.h"

#include <algorithm>
#include <cmath>

#include "core/model/sheet.h"
#include "core/solve/line_search.h"
#include "core/solve/newton_loop.h"
#include "core/solve/shifted_factorization.h"
#include "core/solve/static_solver.h"

namespace modalfold {
namespace {

/// The compliant solve's Newton problem: the force that must vanish is the gradient's part
/// tangent to the constraint surface aᵀ(x − X) = c; the step solves the KKT system.
class CompliantIteration final : public NewtonProblem {
 public:
  CompliantIteration(const Sheet& sheet, const SheetAssembler& assembler, SparseCholesky& cholesky,
                     const Eigen::VectorXd& constraint, const NewtonOptions& options)
      : sheet_(sheet),
        assembler_(assembler),
        cholesky_(cholesky),
        a_(constraint),
        a_squared_(constraint.squaredNorm()),
        options_(options),
        rest_(sheet.reference_rest_strains()) {}

  NewtonMeasures evaluate(const Eigen::VectorXd& x) override {
    assembler_.evaluate(x, rest_, true, true, evaluation_);
    const Eigen::VectorXd& g = evaluation_.gradient;
    // The force left after removing its component along the constraint normal (the
    // multiplier's share) is what equilibrium on the constraint surface must cancel.
    const Eigen::VectorXd tangential = g - (a_.dot(g) / a_squared_) * a_;
    return {evaluation_.energy.total(), tangential.cwiseAbs().maxCoeff() / sheet_.force_scale(),
            tangential.norm()};
  }

  bool settle() override { return cholesky_.factorize(evaluation_.hessian, 0.0); }

  NewtonStep step(const Eigen::VectorXd& x, double energy) override;

  const Eigen::VectorXd& candidate() const override { return candidate_; }

 private:
  double tangential_force(const Eigen::VectorXd& gradient) const {
    return (gradient - (a_.dot(gradient) / a_squared_) * a_).cwiseAbs().maxCoeff();
  }

  const Sheet& sheet_;
  const SheetAssembler& assembler_;
  SparseCholesky& cholesky_;
  const Eigen::VectorXd& a_;  ///< the constraint normal (reduced)
  const double a_squared_;
  const NewtonOptions& options_;
  const Eigen::VectorXd& rest_;
  Evaluation evaluation_, trial_;
  ShiftLadder ladder_;
  Eigen::VectorXd candidate_;
};

NewtonStep CompliantIteration::step(const Eigen::VectorXd& x, double energy) {
  const DofMap& dofs = assembler_.dofs();
  const Eigen::VectorXd& g = evaluation_.gradient;
  NewtonStep outcome;
  outcome.shift = factor_with_diagonal_shift(cholesky_, evaluation_.hessian, options_, ladder_);
  if (outcome.shift < 0.0) {
    outcome.diverged = true;
    return outcome;
  }
  // KKT: H dx + a λ = −g, aᵀ dx = 0  →  dx = −H⁻¹(g + a λ), λ = −aᵀH⁻¹g / aᵀH⁻¹a.
  const Eigen::VectorXd Hg = cholesky_.solve(g);
  const Eigen::VectorXd Ha = cholesky_.solve(a_);
  const double lambda = -a_.dot(Hg) / a_.dot(Ha);
  const Eigen::VectorXd step = -(Hg + lambda * Ha);
  const double slope = g.dot(step);
  // Near the solution the energy change is round-off (Armijo then backtracks to nothing,
  // as the static solver's would: measured, a periodic cell stuck at residual 1e-6 with
  // steps of 1e-7): a first step that reduces the tangential force is progress.
  auto reduces_force = [&](double) {
    assembler_.evaluate(candidate_, rest_, true, false, trial_);
    return tangential_force(trial_.gradient) < tangential_force(g);
  };
  const LineSearchOutcome line_search = armijo_backtracking(
      options_, energy, slope, 1.0,
      [&](double alpha) {
        candidate_ = x;
        dofs.add_reduced(alpha * step, candidate_);
        assembler_.evaluate(candidate_, rest_, false, false, trial_);
        return trial_.energy.total();
      },
      reduces_force);
  outcome.step_length = line_search.alpha;
  outcome.accepted = line_search.accepted;
  outcome.stalled = !line_search.accepted;
  return outcome;
}

}  // namespace

CompliantSolver::CompliantSolver(const Sheet& sheet, const Eigen::VectorXd& constraint,
                                 const NewtonOptions& options)
    : sheet_(&sheet),
      options_(options),
      assembler_(sheet, sheet.solver_dofs(), AssemblyOptions{options.threads, options.projection}),
      cholesky_(CholeskyMethod::kAuto, options.threads) {
  cholesky_.analyze(assembler_.pattern());
  constraint_ = assembler_.dofs().restrict_sum(constraint);
}

SolveResult CompliantSolver::solve(const Eigen::VectorXd& x0, const NewtonCallback& callback) {
  CompliantIteration iteration(*sheet_, assembler_, cholesky_, constraint_, options_);
  return run_newton(iteration, x0, std::max(options_.tolerance, round_off_residual_floor(*sheet_)),
                    options_.max_iterations, callback);
}

}  // namespace modalfold
