#include "core/folding/extrapolation.h"

#include <fmt/format.h>

#include <chrono>
#include <optional>
#include <string>

#include "core/folding/compliant_solver.h"
#include "core/folding/extrapolation_schedule.h"
#include "core/folding/step_metrics.h"
#include "core/folding/strain_space_continuation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "core/modes/strain_space_mode.h"
#include "core/solve/static_solver.h"

namespace modalfold {
namespace {

/// The linear baseline X + c u on the schedule (no solve; the residual says how far from
/// equilibrium each shape is).
StatusOr<ExtrapolationResult> extrapolate_linear(const ScheduleContext& context) {
  const Sheet& sheet = context.sheet;
  const ExtrapolationRequest& request = context.request;
  const Eigen::VectorXd& X = sheet.reference_positions();
  const Eigen::VectorXd& u = context.u;
  const Eigen::VectorXd& rest0 = sheet.reference_rest_strains();
  ExtrapolationResult& result = context.result;
  StaticSolver probe(sheet, request.newton);
  Evaluation evaluation;
  auto linear_step = [&](int k, double coefficient, double aim,
                         std::chrono::steady_clock::time_point start) {
    StepRecord record;
    record.step = k;
    record.coefficient = coefficient;
    record.aimed_fold_angle_deg = aim;
    const Eigen::VectorXd x = X + record.coefficient * u;
    fill_step_metrics(sheet, x, rest0, request.keep_positions, record);
    probe.assembler().evaluate(x, rest0, true, false, evaluation);
    // Not an equilibrium: the residual says how far from one the linear shape is.
    record.gradient_norm = evaluation.gradient.norm();
    record.residual = evaluation.gradient.cwiseAbs().maxCoeff() / sheet.force_scale();
    record.converged = true;
    record.seconds = seconds_since(start);
    return context.emit(record);
  };
  double c = 0.0;
  double c_lower = 0.0;
  double angle = 0.0;
  // Trials cost no solve: the shape X + c u is known in closed form.
  const AngleTrials trials{[&](double trial) -> std::optional<double> {
                             c = trial;
                             return max_fold_angle_deg(sheet, X + c * u);
                           },
                           [&] { c_lower = c; },
                           [&] {
                             c = c_lower;
                             return true;
                           },
                           {}};
  for (int k = 1; k <= request.steps; ++k) {
    const auto start = std::chrono::steady_clock::now();
    double aim = 0.0;
    if (request.max_fold_angle_deg) {
      c_lower = c;
      aim = angle_step(request, k, angle).aim;
      Status placed = place_angle_step(request, k, c, result.coefficient_per_degree,
                                       context.extent.limit, trials, "", angle);
      if (!placed.ok()) {
        result.failure = placed;
        return std::move(result);
      }
    } else {
      c = context.extent.nominal * k;
    }
    if (!linear_step(k, c, aim, start)) return cancelled("extrapolation cancelled");
  }
  result.completed = true;
  return std::move(result);
}

/// Nonlinear compliant modes: min W subject to the M-weighted amplitude of u being c.
StatusOr<ExtrapolationResult> extrapolate_compliant(const ScheduleContext& context) {
  const Sheet& sheet = context.sheet;
  const ExtrapolationRequest& request = context.request;
  const Eigen::VectorXd& X = sheet.reference_positions();
  const Eigen::VectorXd& u = context.u;
  // a = M u / (uᵀ M u): then aᵀ(x − X) = c is the M-weighted amplitude of u in x − X, the
  // same c as the linear baseline's X + c u.
  Eigen::VectorXd a = (context.modes.mass == MassModel::kLumped ? sheet.lumped_mass()
                                                                : Eigen::VectorXd::Ones(X.size()))
                          .cwiseProduct(u);
  a /= a.dot(u);
  CompliantSolver solver(sheet, a, request.newton);
  Eigen::VectorXd x = X;
  const double a_dot_u = a.dot(u);
  for (int k = 1; k <= request.steps; ++k) {
    const auto start = std::chrono::steady_clock::now();
    StepRecord record;
    record.step = k;
    record.coefficient = context.extent.nominal * k;
    // Feasible start: move along u until aᵀ(x − X) = c.
    const Eigen::VectorXd x0 = x + ((record.coefficient - a.dot(x - X)) / a_dot_u) * u;
    SolveResult solved = solver.solve(x0, context.callbacks.on_iteration);
    if (solved.status == SolveStatus::kCancelled) return cancelled("extrapolation cancelled");
    if (!solved.converged()) {
      context.result.failure = numerical_failure(
          "step " + std::to_string(k) + ": compliant solve " + solve_status_name(solved.status) +
          " at residual " + fmt::format("{:.3g}", solved.residual));
      return std::move(context.result);
    }
    x = solved.positions;
    fill_step_metrics(sheet, x, sheet.reference_rest_strains(), request.keep_positions, record);
    record.newton_iterations = solved.iterations;
    record.residual = solved.residual;
    record.gradient_norm = solved.gradient_norm;
    record.converged = true;
    record.stable = solved.stable;
    record.seconds = seconds_since(start);
    if (!context.emit(record)) return cancelled("extrapolation cancelled");
  }
  context.result.completed = true;
  return std::move(context.result);
}

}  // namespace

StatusOr<ExtrapolationResult> extrapolate(const Sheet& sheet, const LinearModes& modes,
                                          const ExtrapolationRequest& request,
                                          const ExtrapolationCallbacks& callbacks) {
  MODALFOLD_RETURN_IF_ERROR(validate_extrapolation(sheet, modes, request));
  const Eigen::VectorXd u = blend_modes(modes, request.modes);
  ExtrapolationResult result;
  result.rest_strain_direction = strain_space_mode(sheet, u);
  StatusOr<double> per_degree = blend_coefficient_per_degree(sheet, u);
  if (!per_degree.ok()) return per_degree.status();
  result.coefficient_per_degree = *per_degree;
  MODALFOLD_RETURN_IF_ERROR(check_coefficient_bound(request, result.coefficient_per_degree));
  const ScheduleContext context{
      sheet, modes, request, callbacks, u, schedule_extent(request, result.coefficient_per_degree),
      result};
  switch (request.method) {
    case ExtrapolationMethod::kLinear:
      return extrapolate_linear(context);
    case ExtrapolationMethod::kCompliant:
      return extrapolate_compliant(context);
    case ExtrapolationMethod::kStrainSpace:
      break;
  }
  return StrainSpaceContinuation(context).run();
}

}  // namespace modalfold
