#include "core/design/design_problem.h"

#include <Eigen/SparseCholesky>

#include "core/design/design_objective.h"
#include "core/design/rigid_transform.h"
#include "core/folding/step_metrics.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "core/modes/strain_space_mode.h"

namespace modalfold {
namespace {

/// Default target-mesh tolerance as a fraction of the mean edge length: well below any
/// visible deviation, well above the equilibrium's round-off.
constexpr double kTargetToleranceFraction = 0.01;

}  // namespace

DesignProblem::DesignProblem(const Sheet& sheet, const LinearModes& modes,
                             const DesignOptions& options)
    : sheet_(&sheet),
      options_(&options),
      solver_(sheet, options.newton),
      centres_fold_(sheet.spec().boundary.empty()),
      warm_start_(sheet.reference_positions()) {
  for (int m : options.modes) {
    const Eigen::VectorXd u = modes.vectors.col(m);
    directions_.push_back(strain_space_mode(sheet, u));
    const Eigen::VectorXd rate = hinge_angle_rate(sheet, u);
    fold_rates_.push_back(rate.size() == 0 ? 0.0 : rate.cwiseAbs().maxCoeff());
  }
  target_tolerance_ = kTargetToleranceFraction * sheet.mean_edge_length();
  if (options.target_mesh && options.target_mesh->inside_tolerance > 0.0) {
    target_tolerance_ = options.target_mesh->inside_tolerance;
  }
}

Eigen::VectorXd DesignProblem::rest_strains(const Eigen::VectorXd& coefficients) const {
  Eigen::VectorXd rest = sheet_->reference_rest_strains();
  for (int i = 0; i < coefficient_count(); ++i) rest += coefficients[i] * directions_[i];
  return rest;
}

Eigen::VectorXd DesignProblem::adjoint_solve(const Eigen::VectorXd& x, const Eigen::VectorXd& rest,
                                             const Eigen::VectorXd& rhs, bool stable) {
  if (stable) return solver_.solve_last_hessian(rhs);
  Evaluation evaluation;
  solver_.assembler().evaluate(x, rest, false, true, evaluation);
  Eigen::SimplicialLDLT<SparseUpper, Eigen::Upper> ldlt(evaluation.hessian);
  if (ldlt.info() == Eigen::Success) {
    Eigen::VectorXd lambda = ldlt.solve(rhs);
    if (lambda.allFinite()) return lambda;
  }
  return solver_.solve_last_hessian(rhs);  // singular H: the shifted factor's approximation
}

Eigen::VectorXd DesignProblem::placement_of(const Eigen::VectorXd& x) const {
  return centres_fold_ ? centred(x) : x;
}

DesignEvaluation DesignProblem::evaluate(const Eigen::VectorXd& parameters, bool with_gradient) {
  const int m = coefficient_count();
  const Eigen::VectorXd coefficients = parameters.head(m);
  RigidParameters rigid = RigidParameters::Zero();
  if (options_->rigid_parameters) rigid = parameters.segment<6>(m);
  const Eigen::VectorXd rest = rest_strains(coefficients);

  DesignEvaluation out;
  if (stopped_ || stop_now()) {
    stopped_ = true;
    out.solve_status = SolveStatus::kCancelled;
    return out;
  }
  ++equilibrium_solves_;
  const NewtonCallback keep_going = [this](const NewtonIterationInfo&) { return !stop_now(); };
  SolveResult solved = solver_.solve(warm_start_, rest, keep_going);
  newton_iterations_ += solved.iterations;
  out.solve_status = solved.status;
  if (solved.status == SolveStatus::kCancelled) {
    stopped_ = true;
    return out;
  }
  if (!solved.converged()) {
    ++failed_evaluations_;
    return out;
  }
  out.solved = true;
  out.stable = solved.stable;
  out.equilibrium = std::move(solved.positions);
  const Eigen::VectorXd& x = out.equilibrium;
  const Eigen::VectorXd placed = placement_of(x);
  out.positions = options_->rigid_parameters ? apply_rigid_transform(placed, rigid) : placed;

  Eigen::VectorXd dT_dy;
  out.objective = design_objective(*options_, out.positions, with_gradient ? &dT_dy : nullptr);
  out.inside_fraction = inside_fraction(*options_, out.positions, target_tolerance_);
  if (!with_gradient) return out;

  out.gradient.setZero(parameter_count());
  Eigen::VectorXd dT_dx = dT_dy;
  if (options_->rigid_parameters) {
    RigidParameters dT_dr;
    rigid_transform_pullback(placed, rigid, dT_dy, dT_dx, dT_dr);
    out.gradient.tail<6>() = dT_dr;
  }
  // The centring x - x̄ is a symmetric projection: its pullback centres the gradient.
  if (centres_fold_) dT_dx = centred(dT_dx);
  const SheetAssembler& assembler = solver_.assembler();
  const Eigen::VectorXd lambda =
      adjoint_solve(x, rest, assembler.dofs().restrict_sum(dT_dx), out.stable);
  for (int i = 0; i < m; ++i) {
    out.gradient[i] = -lambda.dot(assembler.rest_strain_force_derivative(x, directions_[i]));
  }
  return out;
}

}  // namespace modalfold
