#include "core/folding/strain_space_continuation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/contact/contact_potential.h"
#include "core/folding/coarse_start.h"
#include "core/folding/step_metrics.h"
#include "core/folding/sub_step_retry.h"
#include "core/model/sheet.h"

namespace modalfold {
namespace {

/// A step that converged in at most this many Newton iterations lets the next sub-step grow
/// back toward the nominal schedule step.
constexpr int kEasyStepIterations = 6;
/// Size of the saddle-escape perturbation, as a fraction of the mean edge length: large
/// enough to leave the saddle's neighbourhood, small against the fold itself.
constexpr double kEscapeFraction = 0.05;
/// Newton budget of a snap-through solve, in units of the request's iteration limit: the
/// sheet travels far to the next branch, one line-searched descent step at a time.
constexpr int kSnapIterationFactor = 10;
/// A reference state whose largest hinge angle is at most this [deg] is flat (round-off of
/// a planar mesh's angles is ~1e-12 degrees; a sheet meant to be curved bends far more).
constexpr double kFlatReferenceDeg = 1e-6;

}  // namespace

SolveResult solve_with_escape(StaticSolver& solver, const Sheet& sheet, const Eigen::VectorXd& x0,
                              const Eigen::VectorXd& rest, const ExtrapolationRequest& request,
                              const NewtonCallback& callback, bool& escaped, int& iterations,
                              int max_iterations) {
  SolveResult result = solver.solve(x0, rest, callback, max_iterations);
  iterations += result.iterations;
  escaped = false;
  if (!result.converged() || result.stable || !request.escape_saddles) return result;
  Eigen::VectorXd direction;
  double curvature = 0.0;
  if (!solver.negative_curvature_direction(direction, curvature)) return result;
  const double size = kEscapeFraction * sheet.mean_edge_length() *
                      std::sqrt(static_cast<double>(sheet.vertex_count()));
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
    if (ends_computation(trial.status)) return trial;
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
    return settled.converged() || ends_computation(settled.status) ? settled : best;
  }
  return result;
}

bool ends_computation(SolveStatus status) {
  return status == SolveStatus::kCancelled || status == SolveStatus::kMemoryExceeded;
}

bool StrainSpaceContinuation::stops(SolveStatus status) {
  was_cancelled_ = was_cancelled_ || status == SolveStatus::kCancelled;
  memory_exceeded_ = memory_exceeded_ || status == SolveStatus::kMemoryExceeded;
  return ends_computation(status);
}

Status StrainSpaceContinuation::memory_failure(const std::string& where) const {
  return {StatusCode::kResourceExhausted, where + ": " + solver_.memory_failure().message()};
}

StrainSpaceContinuation::StrainSpaceContinuation(const ScheduleContext& context)
    : context_(context),
      sheet_(context.sheet),
      request_(context.request),
      rest0_(context.sheet.reference_rest_strains()),
      direction_(context.result.rest_strain_direction),
      solver_(context.sheet, context.request.newton, context.request.newton_method),
      contact_term_(make_contact_potential(context.sheet, context.request.contact)),
      sub_step_(context.extent.nominal),
      min_step_(std::abs(context.extent.nominal) * context.request.min_step_fraction) {
  if (contact_term_ != nullptr) timed_contact_.emplace(*contact_term_);
  contact_ = timed_contact_ ? &*timed_contact_ : nullptr;
  solver_.set_extra_potential(contact_);
}

StrainSpaceContinuation::~StrainSpaceContinuation() = default;

StatusOr<bool> StrainSpaceContinuation::start() {
  state_ = solver_.solve(sheet_.reference_positions(), rest0_, context_.callbacks.on_iteration);
  if (state_.status == SolveStatus::kCancelled) return cancelled("extrapolation cancelled");
  if (state_.status == SolveStatus::kMemoryExceeded) {
    context_.result.failure = memory_failure("the reference state");
    return false;
  }
  if (!state_.converged()) {
    // Nothing to continue from (and no factorization for the predictor).
    context_.result.failure = numerical_failure(std::string("the reference state: Newton ") +
                                                solve_status_name(state_.status) + " at residual " +
                                                fmt::format("{:.3g}", state_.residual) +
                                                " (is the sheet in equilibrium at rest?)");
    return false;
  }
  x_ = state_.positions;
  adaptation_ = contact_adaptation();
  reference_flat_ = max_fold_angle_deg(sheet_, x_) <= kFlatReferenceDeg;
  if (reference_flat_) {
    const double activation_distance = contact_ == nullptr ? 0.0
                                       : request_.contact.activation_distance > 0.0
                                           ? request_.contact.activation_distance
                                           : default_activation_distance(sheet_);
    coarse_ = CoarseStart::create(context_, activation_distance);
  }
  return true;
}

bool StrainSpaceContinuation::return_to(const AcceptedState& state) {
  c_ = state.c;
  x_ = state.x;
  adaptation_ = state.adaptation;
  sub_step_ = state.sub_step;
  return !stops(refresh().status);
}

bool StrainSpaceContinuation::solve_sub_step(double next, const Eigen::VectorXd& rest,
                                             StepRecord& record, SolveResult& solved,
                                             bool& escaped) {
  const NewtonCallback& on_iteration = context_.callbacks.on_iteration;
  // Before any solve: the tangent needs the factorization at the last accepted state.
  const Eigen::VectorXd own = predicted_start(next);
  if (coarse_ != nullptr) {
    if (const std::optional<CoarseState> coarse =
            coarse_->start_at(next, record.coarse_newton_iterations)) {
      solved = solve_with_escape(solver_, sheet_, coarse->positions, rest, request_, on_iteration,
                                 escaped, record.newton_iterations);
      if (stops(solved.status)) return false;
      if (solved.converged()) {
        // The coarse fold's snap-through carried the fine one to the next branch too.
        record.snapped = record.snapped || coarse->snapped;
        if (coarse->snapped) ++snaps_;
        return true;
      }
      // The coarse fold no longer describes this one (its coarser folds part from the fine
      // grid's as they tighten): the continuation goes on alone, from its own start, with the
      // contact term as it was at the last accepted state.
      coarse_.reset();
      if (contact_ != nullptr) contact_->restore(adaptation_);
    }
  }
  solved = solve_with_escape(solver_, sheet_, own, rest, request_, on_iteration, escaped,
                             record.newton_iterations);
  return !stops(solved.status);
}

Eigen::VectorXd StrainSpaceContinuation::predicted_start(double next) {
  const bool off_flat = c_ == 0.0 && reference_flat_;
  if (!request_.tangent_predictor || solver_.assembler().dofs().free_count() == 0 ||
      (off_flat && !request_.tangent_predictor_off_flat)) {
    return x_;
  }
  // The full tangent step, even where it stretches the membrane: Newton removes the stiff
  // membrane error in an iteration or two, and the bending shape it carries is what saves
  // iterations (measured: force- or energy-safeguarded predictors took 3x more iterations
  // per step on the 20x20 sheet). Along finite rotations where the solver follows them, so
  // that the faces it turns keep their lengths.
  Eigen::VectorXd predictor = (next - c_) * solver_.rest_strain_sensitivity(x_, direction_);
  if (solver_.follows_rotations()) {
    Eigen::VectorXd followed;
    solver_.follow_step(x_, predictor, 1.0, followed);
    predictor = followed - x_;
  }
  // With contact the predictor must not carry the sheet through itself (the solve starts
  // from x0 unchecked): shorten it to the CCD-safe fraction of the segment to its end.
  if (contact_ != nullptr) predictor *= contact_->max_step(x_, predictor);
  return x_ + predictor;
}

PotentialAdaptation StrainSpaceContinuation::contact_adaptation() const {
  return contact_ != nullptr ? contact_->adaptation() : PotentialAdaptation{};
}

SolveResult StrainSpaceContinuation::refresh() {
  // A failed solve may have stiffened the barrier (pairs kept closing on its path): then x
  // is no equilibrium of the problem it left, and this re-solve would wander off it.
  if (contact_ != nullptr) contact_->restore(adaptation_);
  return solver_.solve(x_, rest0_ + c_ * direction_, context_.callbacks.on_iteration);
}

bool StrainSpaceContinuation::advance_to(double target, StepRecord& record, SolveResult& solved,
                                         bool& escaped_any) {
  const double nominal = context_.extent.nominal;
  const NewtonCallback& on_iteration = context_.callbacks.on_iteration;
  while (std::abs(target - c_) > 1e-14 * std::abs(context_.extent.end)) {
    const double next = std::abs(target - c_) <= std::abs(sub_step_) ? target : c_ + sub_step_;
    const Eigen::VectorXd rest = rest0_ + next * direction_;
    bool escaped = false;
    if (!solve_sub_step(next, rest, record, solved, escaped)) return false;
    if (request_.adaptive && request_.snap_through &&
        solved.status == SolveStatus::kMaxIterations &&
        std::abs(sub_step_) <= snap_step_size(nominal, min_step_, request_)) {
      // Continue the same descent, from where it ran out of iterations, to the next branch.
      solved = solve_with_escape(solver_, sheet_, solved.positions, rest, request_, on_iteration,
                                 escaped, record.newton_iterations,
                                 kSnapIterationFactor * request_.newton.max_iterations);
      if (stops(solved.status)) return false;
      record.snapped = record.snapped || solved.converged();
      if (solved.converged()) ++snaps_;
    }
    if (solved.converged()) {
      escaped_any = escaped_any || escaped;
      c_ = next;
      x_ = solved.positions;
      adaptation_ = contact_adaptation();
      if (request_.adaptive && solved.iterations <= kEasyStepIterations &&
          std::abs(sub_step_) < std::abs(nominal)) {
        sub_step_ =
            std::min(std::abs(2.0 * sub_step_), std::abs(nominal)) * (nominal < 0 ? -1.0 : 1.0);
      }
      continue;
    }
    // The failed solve left a factorization at a bad state: refresh it at the last good x.
    const SolveResult refreshed = refresh();
    record.newton_iterations += refreshed.iterations;
    if (stops(refreshed.status)) return false;
    if (!request_.adaptive || std::abs(sub_step_) / 2.0 < min_step_) {
      failure_ = "step " + std::to_string(record.step) + " at coefficient " + std::to_string(next) +
                 ": Newton " + solve_status_name(solved.status) + " at residual " +
                 fmt::format("{:.3g}", solved.residual) +
                 (request_.adaptive ? " with the smallest sub-step" : "");
      return false;
    }
    sub_step_ = retry_sub_step(sub_step_, nominal, min_step_, solved.status, request_);
  }
  return true;
}

Status StrainSpaceContinuation::place_by_angle(int k, StepRecord& record, SolveResult& solved,
                                               bool& escaped_any, double& angle) {
  record.aimed_fold_angle_deg = angle_step(request_, k, angle).aim;
  // Each trial continues from the lower end of the bracket; one above the aim is undone.
  double c_lower = c_;
  Eigen::VectorXd x_lower = x_;
  PotentialAdaptation adaptation_lower = adaptation_;
  SolveResult solved_lower = solved;
  // What an undone trial went through (a snap, a saddle) is not the accepted state's.
  bool snapped_lower = false;
  bool escaped_lower = false;
  int snaps_before_trial = snaps_;
  const AngleTrials trials{[&](double trial) -> std::optional<double> {
                             snaps_before_trial = snaps_;
                             if (!advance_to(trial, record, solved, escaped_any))
                               return std::nullopt;
                             return max_fold_angle_deg(sheet_, x_);
                           },
                           [&] {
                             c_lower = c_;
                             x_lower = x_;
                             adaptation_lower = adaptation_;
                             solved_lower = solved;
                             snapped_lower = record.snapped;
                             escaped_lower = escaped_any;
                           },
                           [&] {
                             c_ = c_lower;
                             x_ = x_lower;
                             adaptation_ = adaptation_lower;
                             solved = solved_lower;
                             record.snapped = snapped_lower;
                             escaped_any = escaped_lower;
                             // The predictor of the next trial needs the factorization here.
                             const SolveResult refreshed = refresh();
                             record.newton_iterations += refreshed.iterations;
                             return !stops(refreshed.status);
                           },
                           [&] { return snaps_ > snaps_before_trial; }};
  return place_angle_step(request_, k, c_, context_.result.coefficient_per_degree,
                          context_.extent.limit, trials, failure_, angle);
}

bool StrainSpaceContinuation::finish_step(StepRecord& record, const SolveResult& solved,
                                          bool escaped_any,
                                          std::chrono::steady_clock::time_point start,
                                          double contact_start) {
  record.coefficient = c_;
  fill_step_metrics(sheet_, x_, rest0_ + c_ * direction_, request_.keep_positions, record);
  if (contact_ != nullptr) {
    contact_->update(x_);
    record.contact_active = contact_->active();
    record.min_distance = contact_->min_distance();
    if (record.contact_active) record.energy.contact = contact_->energy(x_);
    record.contact_seconds = timed_contact_->seconds() - contact_start;
  }
  record.residual = solved.residual;
  record.gradient_norm = solved.gradient_norm;
  record.converged = true;
  record.stable = solved.stable;
  record.escaped_saddle = escaped_any;
  record.seconds = seconds_since(start);
  return context_.emit(record);
}

StatusOr<ExtrapolationResult> StrainSpaceContinuation::run() {
  ExtrapolationResult& result = context_.result;
  const StatusOr<bool> started = start();
  if (!started.ok()) return started.status();
  if (!*started) return result;
  double angle = 0.0;  // of the last accepted step (the reference state is flat)
  for (int k = 1; k <= request_.steps; ++k) {
    const auto start = std::chrono::steady_clock::now();
    const double contact_start = timed_contact_ ? timed_contact_->seconds() : 0.0;
    StepRecord record;
    record.step = k;
    SolveResult solved = state_;
    bool escaped_any = false;
    if (request_.max_fold_angle_deg) {
      const Status placed = place_by_angle(k, record, solved, escaped_any, angle);
      if (was_cancelled_) return cancelled("extrapolation cancelled");
      if (memory_exceeded_) {
        result.total_newton_iterations += record.newton_iterations;
        result.failure = memory_failure("step " + std::to_string(k));
        return result;
      }
      if (!placed.ok()) {
        result.total_newton_iterations += record.newton_iterations;
        result.failure = placed;
        return result;
      }
    } else if (!advance_to(context_.extent.nominal * k, record, solved, escaped_any)) {
      if (was_cancelled_) return cancelled("extrapolation cancelled");
      result.failure = memory_exceeded_ ? memory_failure("step " + std::to_string(k))
                                        : numerical_failure(failure_);
      return result;
    }
    if (!finish_step(record, solved, escaped_any, start, contact_start))
      return cancelled("extrapolation cancelled");
  }
  result.completed = true;
  return result;
}

}  // namespace modalfold
