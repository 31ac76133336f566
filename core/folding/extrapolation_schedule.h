#pragma once
/// The named steps of extrapolate() (extrapolation.h) that every method's schedule shares:
/// blending the modes, converting the schedule's end to a coefficient, and placing a step at
/// a measured fold angle. Internal to core/folding; declared here so that tests can call them.

#include <Eigen/Core>
#include <chrono>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/folding/extrapolation.h"
#include "core/folding/fold_angle_search.h"

namespace modalfold {

/// validate_extrapolation_request, then the rules that need the sheet and its computed modes
/// (extrapolate() checks them first): mode indices in range and not rigid, modes computed for
/// this sheet. Messages name the field (`modes[1].mode: ...`).
Status validate_extrapolation(const Sheet& sheet, const LinearModes& modes,
                              const ExtrapolationRequest& request);

/// u = sum_i w_i u_i over the request's modes (3n).
Eigen::VectorXd blend_modes(const LinearModes& modes, const std::vector<ModeWeight>& weights);

/// Coefficient per degree of linearised fold angle for the blend u: 1 degree over the largest
/// hinge-angle rate. kInvalidArgument where u cannot fold the sheet (no hinge, no bending, or
/// not finite).
StatusOr<double> blend_coefficient_per_degree(const Sheet& sheet, const Eigen::VectorXd& u);

/// The strain-space method moves rest angles, so its max_coefficient must stay below a full
/// turn of linearised fold angle; the other methods may reach any coefficient.
Status check_coefficient_bound(const ExtrapolationRequest& request, double coefficient_per_degree);

/// A schedule's extent in coefficient.
struct ScheduleExtent {
  /// The last step's coefficient; a linearised estimate for a measured-angle schedule, whose
  /// steps are placed by search (it sizes the sub-steps).
  double end = 0.0;
  double nominal = 0.0;  ///< coefficient per schedule step
  double limit = 0.0;    ///< largest coefficient the rest angles allow (beyond, they wrap around)
};
ScheduleExtent schedule_extent(const ExtrapolationRequest& request, double coefficient_per_degree);

/// Step k of a measured-angle schedule from the last accepted angle: the aim spreads the rest
/// of the way to the end evenly (k DEG / steps while every step lands on its aim).
struct AngleStep {
  double aim = 0.0;
  double tolerance = 0.0;
  bool last = false;
};
AngleStep angle_step(const ExtrapolationRequest& request, int k, double angle);

/// Places step k from the accepted state (c, angle) by `trials`, which keep the caller's
/// coefficient and state; the failure status (with the angle reached) unless placed.
/// `trial_failure` is read after a trial failed. A jump over an intermediate aim is kept
/// while it stays short of the end.
Status place_angle_step(const ExtrapolationRequest& request, int k, double c,
                        double coefficient_per_degree, double c_limit, const AngleTrials& trials,
                        const std::string& trial_failure, double& angle);

/// What every method's schedule shares: the blend u, the schedule's extent, and the result
/// being built.
struct ScheduleContext {
  const Sheet& sheet;
  const LinearModes& modes;
  const ExtrapolationRequest& request;
  const ExtrapolationCallbacks& callbacks;
  const Eigen::VectorXd& u;
  ScheduleExtent extent;
  ExtrapolationResult& result;

  /// Adds the step to the result and reports it; false when the caller cancels.
  bool emit(StepRecord& record) const;
};

double seconds_since(std::chrono::steady_clock::time_point start);

}  // namespace modalfold
