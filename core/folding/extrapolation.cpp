#include "core/folding/extrapolation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "core/folding/compliant_solver.h"
#include "core/folding/fold_angle_search.h"
#include "core/folding/step_metrics.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "core/modes/strain_space_mode.h"
#include "core/solve/static_solver.h"
#include "core/solve/timed_extra_potential.h"

namespace modalfold {
namespace {

/// A step that converged in at most this many Newton iterations lets the next sub-step grow
/// back toward the nominal schedule step.
constexpr int kEasyStepIterations = 6;
/// Size of the saddle-escape perturbation, as a fraction of the mean edge length: large
/// enough to leave the saddle's neighbourhood, small against the fold itself.
constexpr double kEscapeFraction = 0.05;
/// A sub-step at most this fraction of the nominal step whose Newton solve still runs out
/// of iterations (Armijo steps: it was descending all along) is taken for a snap-through:
/// the equilibrium branch ends (a limit point, e.g. rolled layers sliding past each other
/// under contact) and no smaller step reaches the next state along it; halving further only
/// repeats the long descent.
constexpr double kSnapStepFraction = 1.0 / 8.0;
/// Newton budget of a snap-through solve, in units of the request's iteration limit: the
/// sheet travels far to the next branch, one line-searched descent step at a time.
constexpr int kSnapIterationFactor = 10;
/// Intermediate steps of a measured-angle schedule land within this fraction of their angle
/// step of the aim (or the tolerance, if larger): evenly spread, without paying for the final
/// step's precision at every step.
constexpr double kIntermediateToleranceFraction = 0.1;
/// Trials (each a continuation from the last accepted state) one step's search may take:
/// the secant search needs 2 to 4 where the angle is smooth in c; a jump (snap-through) is
/// bisected down to the smallest sub-step, about 10 halvings of a nominal step.
constexpr int kMaxAngleTrials = 24;
/// An intermediate step takes a jump once its bracket is this fraction of a nominal step
/// wide (the angle rising faster than 32 times its mean rate is a snap-through), or at once
/// when the trial above the aim snapped: every trial past a snap pays for its long descent
/// again. Bisecting such a jump to the smallest sub-step cost 4.2x the Newton iterations of
/// an even-c schedule to the same end on the main job's mode 7; taking it, 1.2x.
constexpr double kIntermediateJumpWidthFraction = 1.0 / 32.0;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Status validate(const Sheet& sheet, const LinearModes& modes, const ExtrapolationRequest& request) {
  if (request.modes.empty()) return invalid_argument("modes: at least one mode is required");
  for (size_t i = 0; i < request.modes.size(); ++i) {
    const auto& m = request.modes[i];
    const std::string field = "modes[" + std::to_string(i) + "]";
    if (m.mode < 0 || m.mode >= modes.vectors.cols()) {
      return invalid_argument(field + ".mode: " + std::to_string(m.mode) + " out of range (" +
                              std::to_string(modes.vectors.cols()) + " modes computed)");
    }
    if (m.mode < modes.rigid_mode_count) {
      return invalid_argument(field + ".mode: " + std::to_string(m.mode) + " is a rigid mode (the first " +
                              std::to_string(modes.rigid_mode_count) + " are rigid)");
    }
    if (!std::isfinite(m.weight) || m.weight == 0.0) {
      return invalid_argument(field + ".weight: must be finite and non-zero, got " + std::to_string(m.weight));
    }
  }
  if (modes.vectors.rows() != sheet.dof_count()) {
    return invalid_argument("modes: computed for a different sheet (" + std::to_string(modes.vectors.rows()) +
                            " DOFs, sheet has " + std::to_string(sheet.dof_count()) + ")");
  }
  const int ends = static_cast<int>(request.max_coefficient.has_value()) +
                   static_cast<int>(request.max_fold_angle_deg.has_value()) +
                   static_cast<int>(request.max_linearised_fold_angle_deg.has_value());
  if (ends != 1) {
    return invalid_argument(
        "schedule: give exactly one of max_coefficient, max_fold_angle_deg and max_linearised_fold_angle_deg");
  }
  if (request.max_coefficient && !(std::isfinite(*request.max_coefficient) && *request.max_coefficient != 0.0)) {
    return invalid_argument("schedule.max_coefficient: must be finite and non-zero, got " +
                            std::to_string(*request.max_coefficient));
  }
  if (request.max_fold_angle_deg &&
      !(std::isfinite(*request.max_fold_angle_deg) && *request.max_fold_angle_deg > 0.0 &&
        *request.max_fold_angle_deg < kMaxMeasuredFoldDeg)) {
    return invalid_argument(fmt::format("schedule.max_fold_angle_deg: must be in (0, {}) (a measured fold angle), got {}",
                                        kMaxMeasuredFoldDeg, *request.max_fold_angle_deg));
  }
  if (request.max_fold_angle_deg && request.method == ExtrapolationMethod::kCompliant) {
    return invalid_argument("schedule.max_fold_angle_deg: the compliant method takes max_coefficient or "
                            "max_linearised_fold_angle_deg");
  }
  if (!(std::isfinite(request.fold_angle_tolerance_deg) && request.fold_angle_tolerance_deg > 0.0)) {
    return invalid_argument(
        fmt::format("fold_angle_tolerance_deg: must be finite and > 0, got {}", request.fold_angle_tolerance_deg));
  }
  if (request.max_linearised_fold_angle_deg &&
      !(std::isfinite(*request.max_linearised_fold_angle_deg) && *request.max_linearised_fold_angle_deg > 0.0 &&
        *request.max_linearised_fold_angle_deg < kMaxLinearisedFoldDeg)) {
    return invalid_argument(fmt::format("schedule.max_linearised_fold_angle_deg: must be in (0, {}), got {}",
                                        kMaxLinearisedFoldDeg, *request.max_linearised_fold_angle_deg));
  }
  if (request.steps < 1) return invalid_argument("schedule.steps: must be >= 1, got " + std::to_string(request.steps));
  if (!(request.min_step_fraction > 0.0 && request.min_step_fraction <= 1.0)) {
    return invalid_argument("min_step_fraction: must be in (0, 1], got " + std::to_string(request.min_step_fraction));
  }
  return {};
}

/// Solves at rest(c) from x, leaving a saddle for a lower minimum when asked.
SolveResult solve_with_escape(StaticSolver& solver, const Sheet& sheet, const Eigen::VectorXd& x0,
                              const Eigen::VectorXd& rest, const ExtrapolationRequest& request,
                              const NewtonCallback& callback, bool& escaped, int& iterations,
                              int max_iterations = 0) {
  SolveResult result = solver.solve(x0, rest, callback, max_iterations);
  iterations += result.iterations;
  escaped = false;
  if (!result.converged() || result.stable || !request.escape_saddles) return result;
  Eigen::VectorXd direction;
  double curvature = 0.0;
  if (!solver.negative_curvature_direction(direction, curvature)) return result;
  const double size = kEscapeFraction * sheet.mean_edge_length() * std::sqrt(static_cast<double>(sheet.vertex_count()));
  SolveResult best = result;
  for (double sign : {1.0, -1.0}) {
    Eigen::VectorXd perturbation = sign * size * direction;
    // With contact the perturbation is a step like any other: CCD keeps it intersection-free.
    if (solver.extra_potential() != nullptr) {
      perturbation *= solver.extra_potential()->max_step(result.positions, perturbation);
    }
    const Eigen::VectorXd start = result.positions + perturbation;
    SolveResult trial = solver.solve(start, rest, callback, max_iterations);
    iterations += trial.iterations;
    if (trial.status == SolveStatus::kCancelled) return trial;
    if (trial.converged() && trial.energy < best.energy) {
      best = trial;
      escaped = true;
    }
    if (best.stable) break;
  }
  if (escaped) {
    // Leave the solver's factorization at the accepted state for the next predictor.
    SolveResult settled = solver.solve(best.positions, rest, callback);
    iterations += settled.iterations;
    return settled.converged() ? settled : best;
  }
  return result;
}

/// Step k of a measured-angle schedule from the last accepted angle: the aim spreads the rest
/// of the way to the end evenly (k DEG / steps while every step lands on its aim).
struct AngleStep {
  double aim = 0.0;
  double tolerance = 0.0;
  bool last = false;
};

AngleStep angle_step(const ExtrapolationRequest& request, int k, double angle) {
  AngleStep step;
  const double end = *request.max_fold_angle_deg;
  step.last = k == request.steps;
  step.aim = angle + (end - angle) / static_cast<double>(request.steps - k + 1);
  step.tolerance = step.last ? request.fold_angle_tolerance_deg
                             : std::max(request.fold_angle_tolerance_deg,
                                        kIntermediateToleranceFraction * (step.aim - angle));
  return step;
}

/// Places step k from the accepted state (c, angle) by `trials`, which keep the caller's
/// coefficient and state; the failure status (with the angle reached) unless placed.
/// `trial_failure` is read after a trial failed. A jump over an intermediate aim is kept
/// while it stays short of the end.
Status place_angle_step(const ExtrapolationRequest& request, int k, double c, double coefficient_per_degree,
                        double c_limit, const AngleTrials& trials, const std::string& trial_failure, double& angle) {
  const AngleStep step = angle_step(request, k, angle);
  FoldAngleSearch search(c, angle, step.aim, coefficient_per_degree, c_limit);
  const double nominal = std::abs(coefficient_per_degree * *request.max_fold_angle_deg / request.steps);
  const double min_width = nominal * (step.last ? request.min_step_fraction
                                                : std::max(request.min_step_fraction, kIntermediateJumpWidthFraction));
  const double end = *request.max_fold_angle_deg;
  const double reached = search.lower_angle();
  const bool jump_allowed = !step.last;
  const AnglePlacement placement =
      place_at_angle(search, step.aim, step.tolerance, min_width, kMaxAngleTrials, jump_allowed, trials, angle);
  const std::string asked = fmt::format("the fold reached {:.1f} degrees of the {:.1f} asked", reached, end);
  switch (placement) {
    case AnglePlacement::kPlaced: return {};
    case AnglePlacement::kJumped:
      if (angle < end - request.fold_angle_tolerance_deg) return {};
      return numerical_failure(fmt::format("{}: step {} jumps from {:.1f} to {:.1f} degrees near coefficient {:.6g} "
                                           "(the branch snaps through past the end)",
                                           asked, k, reached, angle, search.upper_coefficient()));
    case AnglePlacement::kJumpsOver:
      return numerical_failure(fmt::format("{}: step {} jumps from {:.1f} to {:.1f} degrees near coefficient {:.6g} "
                                           "(the branch snaps through past {:.1f} +- {:.2g})",
                                           asked, k, reached, search.upper_angle(), search.upper_coefficient(),
                                           step.aim, step.tolerance));
    case AnglePlacement::kTrialFailed: return numerical_failure(fmt::format("{}: step {}: {}", asked, k, trial_failure));
    case AnglePlacement::kOutOfReach:
      return numerical_failure(fmt::format("{}: step {} stays at {:.1f} degrees up to the largest coefficient the "
                                           "rest angles allow ({:.6g})",
                                           asked, k, search.lower_angle(), search.lower_coefficient()));
    case AnglePlacement::kNoLanding: break;
  }
  return numerical_failure(fmt::format("{}: step {} found no coefficient putting the fold at {:.1f} +- {:.2g} "
                                       "degrees in {} trials (last bracket [{:.6g}, {:.6g}])",
                                       asked, k, step.aim, step.tolerance, kMaxAngleTrials,
                                       search.lower_coefficient(), search.upper_coefficient()));
}

/// What every method's schedule shares: the blend u, its nominal step and coefficient bound,
/// and the result being built.
struct ScheduleContext {
  const Sheet& sheet;
  const LinearModes& modes;
  const ExtrapolationRequest& request;
  const ExtrapolationCallbacks& callbacks;
  const Eigen::VectorXd& u;
  double nominal;  ///< coefficient per schedule step
  double c_limit;  ///< largest coefficient the rest angles allow
  ExtrapolationResult& result;

  /// Adds the step to the result and reports it; false when the caller cancels.
  bool emit(StepRecord& record) const {
    result.total_newton_iterations += record.newton_iterations;
    const bool go_on = !callbacks.on_step || callbacks.on_step(record);
    result.steps.push_back(std::move(record));
    return go_on;
  }
};

/// The linear baseline X + c u on the schedule (no solve; the residual says how far from
/// equilibrium each shape is).
StatusOr<ExtrapolationResult> extrapolate_linear(const ScheduleContext& context) {
  const Sheet& sheet = context.sheet;
  const ExtrapolationRequest& request = context.request;
  const Eigen::VectorXd& X = sheet.reference_positions();
  const Eigen::VectorXd& u = context.u;
  const Eigen::VectorXd& rest0 = sheet.reference_rest_strains();
  const double nominal = context.nominal;
  ExtrapolationResult& result = context.result;
  const double c_limit = context.c_limit;
  auto emit = [&](StepRecord& record) { return context.emit(record); };
  StaticSolver probe(sheet, request.newton);
  Evaluation evaluation;
  auto linear_step = [&](int k, double coefficient, double aim, std::chrono::steady_clock::time_point start) {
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
    return emit(record);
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
      Status placed = place_angle_step(request, k, c, result.coefficient_per_degree, c_limit, trials, "", angle);
      if (!placed.ok()) {
        result.failure = placed;
        return std::move(result);
      }
    } else {
      c = nominal * k;
    }
    if (!linear_step(k, c, aim, start)) return cancelled("extrapolation cancelled");
  }
  result.completed = true;
  return std::move(result);
}

/// Nonlinear compliant modes: min W subject to the M-weighted amplitude of u being c.
StatusOr<ExtrapolationResult> extrapolate_compliant(const ScheduleContext& context) {
  const Sheet& sheet = context.sheet;
  const LinearModes& modes = context.modes;
  const ExtrapolationCallbacks& callbacks = context.callbacks;
  const ExtrapolationRequest& request = context.request;
  const Eigen::VectorXd& X = sheet.reference_positions();
  const Eigen::VectorXd& u = context.u;
  const Eigen::VectorXd& rest0 = sheet.reference_rest_strains();
  const double nominal = context.nominal;
  ExtrapolationResult& result = context.result;
  auto emit = [&](StepRecord& record) { return context.emit(record); };
  // a = M u / (uᵀ M u): then aᵀ(x − X) = c is the M-weighted amplitude of u in x − X, the
  // same c as the linear baseline's X + c u.
  Eigen::VectorXd a = (modes.mass == MassModel::kLumped ? sheet.lumped_mass() : Eigen::VectorXd::Ones(X.size()))
                          .cwiseProduct(u);
  a /= a.dot(u);
  CompliantSolver solver(sheet, a, request.newton);
  Eigen::VectorXd x = X;
  const double a_dot_u = a.dot(u);
  for (int k = 1; k <= request.steps; ++k) {
    const auto start = std::chrono::steady_clock::now();
    StepRecord record;
    record.step = k;
    record.coefficient = nominal * k;
    // Feasible start: move along u until aᵀ(x − X) = c.
    const Eigen::VectorXd x0 = x + ((record.coefficient - a.dot(x - X)) / a_dot_u) * u;
    SolveResult solved = solver.solve(x0, callbacks.on_iteration);
    if (solved.status == SolveStatus::kCancelled) return cancelled("extrapolation cancelled");
    if (!solved.converged()) {
      result.failure = numerical_failure("step " + std::to_string(k) + ": compliant solve " +
                                         solve_status_name(solved.status) + " at residual " +
                                         fmt::format("{:.3g}", solved.residual));
      return std::move(result);
    }
    x = solved.positions;
    fill_step_metrics(sheet, x, rest0, request.keep_positions, record);
    record.newton_iterations = solved.iterations;
    record.residual = solved.residual;
    record.gradient_norm = solved.gradient_norm;
    record.converged = true;
    record.stable = solved.stable;
    record.seconds = seconds_since(start);
    if (!emit(record)) return cancelled("extrapolation cancelled");
  }
  result.completed = true;
  return std::move(result);
}

}  // namespace

StatusOr<ExtrapolationResult> extrapolate(const Sheet& sheet, const LinearModes& modes,
                                          const ExtrapolationRequest& request,
                                          const ExtrapolationCallbacks& callbacks) {
  MODALFOLD_RETURN_IF_ERROR(validate(sheet, modes, request));
  const Eigen::VectorXd& X = sheet.reference_positions();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(sheet.dof_count());
  for (const auto& m : request.modes) u += m.weight * modes.vectors.col(m.mode);

  ExtrapolationResult result;
  result.rest_strain_direction = strain_space_mode(sheet, u);
  const Eigen::VectorXd rates = hinge_angle_rate(sheet, u);
  if (rates.size() == 0) {
    return invalid_argument("modes: the sheet has no hinge (no two faces share an edge), so no mode can fold it");
  }
  const double max_rate = rates.cwiseAbs().maxCoeff();
  if (!std::isfinite(max_rate) || !std::isfinite(u.squaredNorm())) {
    return invalid_argument("modes: the blend's weights overflow double precision (the blended mode is not finite); "
                            "scale them down: only their ratios shape the fold");
  }
  if (!(max_rate > 0.0)) {
    return invalid_argument("modes: the blend does not bend any hinge (an in-plane mode cannot fold)");
  }
  result.coefficient_per_degree = (std::numbers::pi / 180.0) / max_rate;
  // Only the strain-space schedule moves rest angles, so only it is bounded by a full turn;
  // linear extrapolation may reach any coefficient.
  if (request.method == ExtrapolationMethod::kStrainSpace && request.max_coefficient &&
      !(std::abs(*request.max_coefficient) < kMaxLinearisedFoldDeg * result.coefficient_per_degree)) {
    return invalid_argument(fmt::format(
        "schedule.max_coefficient: {} is a linearised fold angle of {:.4g} degrees; it must be below {} "
        "degrees (below {:.6g} for this blend), as max_linearised_fold_angle_deg must",
        *request.max_coefficient, std::abs(*request.max_coefficient) / result.coefficient_per_degree,
        kMaxLinearisedFoldDeg, kMaxLinearisedFoldDeg * result.coefficient_per_degree));
  }
  // A measured-angle schedule's steps are placed by search; c_end is its linearised estimate,
  // which sizes the sub-steps.
  const double c_end = request.max_coefficient ? *request.max_coefficient
                       : request.max_fold_angle_deg
                           ? *request.max_fold_angle_deg * result.coefficient_per_degree
                           : *request.max_linearised_fold_angle_deg * result.coefficient_per_degree;
  // Beyond it rest angles wrap around (strain space); the linear baseline's angles saturate.
  const double c_limit = std::nextafter(kMaxLinearisedFoldDeg * result.coefficient_per_degree, 0.0);
  const double nominal = c_end / request.steps;
  const Eigen::VectorXd& rest0 = sheet.reference_rest_strains();
  const Eigen::VectorXd& direction = result.rest_strain_direction;

  const ScheduleContext context{sheet, modes, request, callbacks, u, nominal, c_limit, result};
  auto emit = [&](StepRecord& record) { return context.emit(record); };

  if (request.method == ExtrapolationMethod::kLinear) return extrapolate_linear(context);
  if (request.method == ExtrapolationMethod::kCompliant) return extrapolate_compliant(context);

  // Strain-space extrapolation with continuation.
  StaticSolver solver(sheet, request.newton, request.newton_method);
  const std::unique_ptr<ExtraPotential> contact_term = make_contact_potential(sheet, request.contact);
  std::optional<TimedExtraPotential> timed_contact;
  if (contact_term != nullptr) timed_contact.emplace(*contact_term);
  ExtraPotential* const contact = timed_contact ? &*timed_contact : nullptr;
  solver.set_extra_potential(contact);
  SolveResult state = solver.solve(X, rest0, callbacks.on_iteration);  // factors H(X) for the predictor
  if (state.status == SolveStatus::kCancelled) return cancelled("extrapolation cancelled");
  if (!state.converged()) {
    // Nothing to continue from (and no factorization for the predictor).
    result.failure = numerical_failure(std::string("the reference state: Newton ") + solve_status_name(state.status) +
                                       " at residual " + fmt::format("{:.3g}", state.residual) +
                                       " (is the sheet in equilibrium at rest?)");
    return result;
  }
  Eigen::VectorXd x = state.positions;
  double c = 0.0;
  double sub_step = nominal;
  const double min_step = std::abs(nominal) * request.min_step_fraction;
  // Continuation from (c, x) to the target coefficient by sub-steps; false on failure
  // (`failure` says why; c and x stay at the last converged sub-step) or cancellation.
  std::string failure;
  bool was_cancelled = false;
  int snaps = 0;  // snap-throughs so far, to tell whether a trial snapped
  auto advance_to = [&](double target, StepRecord& record, SolveResult& solved, bool& escaped_any) -> bool {
    while (std::abs(target - c) > 1e-14 * std::abs(c_end)) {
      const double next = std::abs(target - c) <= std::abs(sub_step) ? target : c + sub_step;
      const Eigen::VectorXd rest = rest0 + next * direction;
      Eigen::VectorXd x0 = x;
      if (request.tangent_predictor && solver.assembler().dofs().free_count() > 0) {
        // The full tangent step, even where it stretches the membrane: Newton removes the
        // stiff membrane error in an iteration or two, and the bending shape it carries is
        // what saves iterations (measured: force- or energy-safeguarded predictors took 3x
        // more iterations per step on the 20x20 sheet).
        Eigen::VectorXd predictor = (next - c) * solver.rest_strain_sensitivity(x, direction);
        // With contact the predictor must not carry the sheet through itself (the solve
        // starts from x0 unchecked): shorten it to the CCD-safe fraction.
        if (contact != nullptr) predictor *= contact->max_step(x, predictor);
        x0 += predictor;
      }
      bool escaped = false;
      solved = solve_with_escape(solver, sheet, x0, rest, request, callbacks.on_iteration, escaped,
                                 record.newton_iterations);
      if (solved.status == SolveStatus::kCancelled) {
        was_cancelled = true;
        return false;
      }
      if (request.adaptive && request.snap_through && solved.status == SolveStatus::kMaxIterations &&
          std::abs(sub_step) <= kSnapStepFraction * std::abs(nominal)) {
        // Continue the same descent, from where it ran out of iterations, to the next branch.
        solved = solve_with_escape(solver, sheet, solved.positions, rest, request, callbacks.on_iteration, escaped,
                                   record.newton_iterations, kSnapIterationFactor * request.newton.max_iterations);
        if (solved.status == SolveStatus::kCancelled) {
          was_cancelled = true;
          return false;
        }
        record.snapped = record.snapped || solved.converged();
        if (solved.converged()) ++snaps;
      }
      if (solved.converged()) {
        escaped_any = escaped_any || escaped;
        c = next;
        x = solved.positions;
        if (request.adaptive && solved.iterations <= kEasyStepIterations && std::abs(sub_step) < std::abs(nominal)) {
          sub_step = std::min(std::abs(2.0 * sub_step), std::abs(nominal)) * (nominal < 0 ? -1.0 : 1.0);
        }
        continue;
      }
      // The failed solve left a factorization at a bad state: refresh it at the last good x.
      SolveResult refresh = solver.solve(x, rest0 + c * direction, callbacks.on_iteration);
      record.newton_iterations += refresh.iterations;
      if (!request.adaptive || std::abs(sub_step) / 2.0 < min_step) {
        failure = "step " + std::to_string(record.step) + " at coefficient " + std::to_string(next) + ": Newton " +
                  solve_status_name(solved.status) + " at residual " + fmt::format("{:.3g}", solved.residual) +
                  (request.adaptive ? " with the smallest sub-step" : "");
        return false;
      }
      sub_step /= 2.0;
    }
    return true;
  };
  double angle = 0.0;  // of the last accepted step (the reference state is flat)
  for (int k = 1; k <= request.steps; ++k) {
    const auto start = std::chrono::steady_clock::now();
    const double contact_start = timed_contact ? timed_contact->seconds() : 0.0;
    StepRecord record;
    record.step = k;
    SolveResult solved = state;
    bool escaped_any = false;
    if (request.max_fold_angle_deg) {
      record.aimed_fold_angle_deg = angle_step(request, k, angle).aim;
      // Each trial continues from the lower end of the bracket; one above the aim is undone.
      double c_lower = c;
      Eigen::VectorXd x_lower = x;
      SolveResult solved_lower = solved;
      // What an undone trial went through (a snap, a saddle) is not the accepted state's.
      bool snapped_lower = false;
      bool escaped_lower = false;
      int snaps_before_trial = snaps;
      const AngleTrials trials{[&](double trial) -> std::optional<double> {
                                 snaps_before_trial = snaps;
                                 if (!advance_to(trial, record, solved, escaped_any)) return std::nullopt;
                                 return max_fold_angle_deg(sheet, x);
                               },
                               [&] {
                                 c_lower = c;
                                 x_lower = x;
                                 solved_lower = solved;
                                 snapped_lower = record.snapped;
                                 escaped_lower = escaped_any;
                               },
                               [&] {
                                 c = c_lower;
                                 x = x_lower;
                                 solved = solved_lower;
                                 record.snapped = snapped_lower;
                                 escaped_any = escaped_lower;
                                 // The predictor of the next trial needs the factorization here.
                                 const SolveResult refresh =
                                     solver.solve(x, rest0 + c * direction, callbacks.on_iteration);
                                 record.newton_iterations += refresh.iterations;
                                 was_cancelled = refresh.status == SolveStatus::kCancelled;
                                 return !was_cancelled;
                               },
                               [&] { return snaps > snaps_before_trial; }};
      Status placed = place_angle_step(request, k, c, result.coefficient_per_degree, c_limit, trials, failure, angle);
      if (was_cancelled) return cancelled("extrapolation cancelled");
      if (!placed.ok()) {
        result.total_newton_iterations += record.newton_iterations;
        result.failure = placed;
        return result;
      }
    } else if (!advance_to(nominal * k, record, solved, escaped_any)) {
      if (was_cancelled) return cancelled("extrapolation cancelled");
      result.failure = numerical_failure(failure);
      return result;
    }
    record.coefficient = c;
    fill_step_metrics(sheet, x, rest0 + c * direction, request.keep_positions, record);
    if (contact != nullptr) {
      contact->update(x);
      record.contact_active = contact->active();
      record.min_distance = contact->min_distance();
      if (record.contact_active) record.energy.contact = contact->energy(x);
      record.contact_seconds = timed_contact->seconds() - contact_start;
    }
    record.residual = solved.residual;
    record.gradient_norm = solved.gradient_norm;
    record.converged = true;
    record.stable = solved.stable;
    record.escaped_saddle = escaped_any;
    record.seconds = seconds_since(start);
    if (!emit(record)) return cancelled("extrapolation cancelled");
  }
  result.completed = true;
  return result;
}

}  // namespace modalfold
