#include "core/folding/extrapolation_schedule.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string_view>

#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "core/modes/strain_space_mode.h"

namespace modalfold {
namespace {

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

/// The schedule's rules: one end, each end and step count in range.
Status validate_schedule(const ExtrapolationRequest& request, std::string_view prefix) {
  const int ends = static_cast<int>(request.max_coefficient.has_value()) +
                   static_cast<int>(request.max_fold_angle_deg.has_value()) +
                   static_cast<int>(request.max_linearised_fold_angle_deg.has_value());
  if (ends != 1) {
    return invalid_argument(
        fmt::format("{}schedule: give exactly one of max_coefficient, max_fold_angle_deg and "
                    "max_linearised_fold_angle_deg",
                    prefix));
  }
  if (request.max_coefficient &&
      !(std::isfinite(*request.max_coefficient) && *request.max_coefficient != 0.0)) {
    return invalid_argument(
        fmt::format("{}schedule.max_coefficient: must be finite and non-zero, got {}", prefix,
                    *request.max_coefficient));
  }
  if (request.max_fold_angle_deg &&
      !(std::isfinite(*request.max_fold_angle_deg) && *request.max_fold_angle_deg > 0.0 &&
        *request.max_fold_angle_deg < kMaxMeasuredFoldDeg)) {
    return invalid_argument(fmt::format(
        "{}schedule.max_fold_angle_deg: must be in (0, {}) (a measured fold angle), got {}", prefix,
        kMaxMeasuredFoldDeg, *request.max_fold_angle_deg));
  }
  if (request.max_fold_angle_deg && request.method == ExtrapolationMethod::kCompliant) {
    return invalid_argument(
        fmt::format("{}schedule.max_fold_angle_deg: the compliant method takes max_coefficient or "
                    "max_linearised_fold_angle_deg",
                    prefix));
  }
  if (!(std::isfinite(request.fold_angle_tolerance_deg) &&
        request.fold_angle_tolerance_deg > 0.0)) {
    return invalid_argument(
        fmt::format("{}schedule.fold_angle_tolerance_deg: must be finite and > 0, got {}", prefix,
                    request.fold_angle_tolerance_deg));
  }
  if (request.max_linearised_fold_angle_deg &&
      !(std::isfinite(*request.max_linearised_fold_angle_deg) &&
        *request.max_linearised_fold_angle_deg > 0.0 &&
        *request.max_linearised_fold_angle_deg < kMaxLinearisedFoldDeg)) {
    return invalid_argument(
        fmt::format("{}schedule.max_linearised_fold_angle_deg: must be in (0, {}), got {}", prefix,
                    kMaxLinearisedFoldDeg, *request.max_linearised_fold_angle_deg));
  }
  if (request.steps < 1) {
    return invalid_argument(
        fmt::format("{}schedule.steps: must be >= 1, got {}", prefix, request.steps));
  }
  if (!(request.snap_step_fraction > 0.0 && request.snap_step_fraction <= 1.0)) {
    return invalid_argument(fmt::format("{}snap_step_fraction: must be in (0, 1], got {}", prefix,
                                        request.snap_step_fraction));
  }
  if (!(request.min_step_fraction > 0.0 && request.min_step_fraction <= 1.0)) {
    return invalid_argument(fmt::format("{}min_step_fraction: must be in (0, 1], got {}", prefix,
                                        request.min_step_fraction));
  }
  return {};
}

}  // namespace

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Status validate_extrapolation_request(const ExtrapolationRequest& request,
                                      std::string_view prefix) {
  if (request.modes.empty())
    return invalid_argument(fmt::format("{}modes: must list at least one mode", prefix));
  std::map<int, size_t> listed;  // mode -> where it was first listed
  for (size_t i = 0; i < request.modes.size(); ++i) {
    const ModeWeight& m = request.modes[i];
    const auto [first, inserted] = listed.emplace(m.mode, i);
    if (!inserted) {
      return invalid_argument(fmt::format("{}modes[{}].mode: {} listed twice (also modes[{}])",
                                          prefix, i, m.mode, first->second));
    }
    if (!std::isfinite(m.weight)) {
      return invalid_argument(
          fmt::format("{}modes[{}].weight: must be finite, got {}", prefix, i, m.weight));
    }
    if (m.weight == 0.0)
      return invalid_argument(fmt::format("{}modes[{}].weight: must be non-zero", prefix, i));
  }
  return validate_schedule(request, prefix);
}

Status validate_extrapolation(const Sheet& sheet, const LinearModes& modes,
                              const ExtrapolationRequest& request) {
  for (size_t i = 0; i < request.modes.size(); ++i) {
    const int mode = request.modes[i].mode;
    const std::string field = "modes[" + std::to_string(i) + "].mode: " + std::to_string(mode);
    if (mode < 0 || mode >= modes.vectors.cols()) {
      return invalid_argument(field + " out of range (" + std::to_string(modes.vectors.cols()) +
                              " modes computed)");
    }
    if (mode < modes.rigid_mode_count) {
      return invalid_argument(field + " is a rigid mode (the first " +
                              std::to_string(modes.rigid_mode_count) + " are rigid)");
    }
  }
  if (modes.vectors.rows() != sheet.dof_count()) {
    return invalid_argument("modes: computed for a different sheet (" +
                            std::to_string(modes.vectors.rows()) + " DOFs, sheet has " +
                            std::to_string(sheet.dof_count()) + ")");
  }
  return validate_extrapolation_request(request);
}

Eigen::VectorXd blend_modes(const LinearModes& modes, const std::vector<ModeWeight>& weights) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(modes.vectors.rows());
  for (const auto& m : weights) u += m.weight * modes.vectors.col(m.mode);
  return u;
}

StatusOr<double> blend_coefficient_per_degree(const Sheet& sheet, const Eigen::VectorXd& u) {
  const Eigen::VectorXd rates = hinge_angle_rate(sheet, u);
  if (rates.size() == 0) {
    return invalid_argument(
        "modes: the sheet has no hinge (no two faces share an edge), so no mode can fold it");
  }
  const double max_rate = rates.cwiseAbs().maxCoeff();
  if (!std::isfinite(max_rate) || !std::isfinite(u.squaredNorm())) {
    return invalid_argument(
        "modes: the blend's weights overflow double precision (the blended mode is not finite); "
        "scale them down: only their ratios shape the fold");
  }
  if (!(max_rate > 0.0)) {
    return invalid_argument(
        "modes: the blend does not bend any hinge (an in-plane mode cannot fold)");
  }
  return (std::numbers::pi / 180.0) / max_rate;
}

Status check_coefficient_bound(const ExtrapolationRequest& request, double coefficient_per_degree) {
  if (request.method == ExtrapolationMethod::kStrainSpace && request.max_coefficient &&
      !(std::abs(*request.max_coefficient) < kMaxLinearisedFoldDeg * coefficient_per_degree)) {
    return invalid_argument(fmt::format(
        "schedule.max_coefficient: {} is a linearised fold angle of {:.4g} degrees; it must be "
        "below {} "
        "degrees (below {:.6g} for this blend), as max_linearised_fold_angle_deg must",
        *request.max_coefficient, std::abs(*request.max_coefficient) / coefficient_per_degree,
        kMaxLinearisedFoldDeg, kMaxLinearisedFoldDeg * coefficient_per_degree));
  }
  return {};
}

ScheduleExtent schedule_extent(const ExtrapolationRequest& request, double coefficient_per_degree) {
  ScheduleExtent extent;
  extent.end = request.max_coefficient ? *request.max_coefficient
               : request.max_fold_angle_deg
                   ? *request.max_fold_angle_deg * coefficient_per_degree
                   : *request.max_linearised_fold_angle_deg * coefficient_per_degree;
  // The linear baseline's angles saturate there too.
  extent.limit = std::nextafter(kMaxLinearisedFoldDeg * coefficient_per_degree, 0.0);
  extent.nominal = extent.end / request.steps;
  return extent;
}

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
Status place_angle_step(const ExtrapolationRequest& request, int k, double c,
                        double coefficient_per_degree, double c_limit, const AngleTrials& trials,
                        const std::string& trial_failure, double& angle) {
  const AngleStep step = angle_step(request, k, angle);
  FoldAngleSearch search(c, angle, step.aim, coefficient_per_degree, c_limit);
  const double nominal =
      std::abs(coefficient_per_degree * *request.max_fold_angle_deg / request.steps);
  const double min_width =
      nominal * (step.last ? request.min_step_fraction
                           : std::max(request.min_step_fraction, kIntermediateJumpWidthFraction));
  const double end = *request.max_fold_angle_deg;
  const double reached = search.lower_angle();
  const bool jump_allowed = !step.last;
  const AnglePlacement placement = place_at_angle(search, step.aim, step.tolerance, min_width,
                                                  kMaxAngleTrials, jump_allowed, trials, angle);
  const std::string asked =
      fmt::format("the fold reached {:.1f} degrees of the {:.1f} asked", reached, end);
  switch (placement) {
    case AnglePlacement::kPlaced:
      return {};
    case AnglePlacement::kJumped:
      if (angle < end - request.fold_angle_tolerance_deg) return {};
      return numerical_failure(
          fmt::format("{}: step {} jumps from {:.1f} to {:.1f} degrees near coefficient {:.6g} "
                      "(the branch snaps through past the end)",
                      asked, k, reached, angle, search.upper_coefficient()));
    case AnglePlacement::kJumpsOver:
      return numerical_failure(
          fmt::format("{}: step {} jumps from {:.1f} to {:.1f} degrees near coefficient {:.6g} "
                      "(the branch snaps through past {:.1f} +- {:.2g})",
                      asked, k, reached, search.upper_angle(), search.upper_coefficient(), step.aim,
                      step.tolerance));
    case AnglePlacement::kTrialFailed:
      return numerical_failure(fmt::format("{}: step {}: {}", asked, k, trial_failure));
    case AnglePlacement::kOutOfReach:
      return numerical_failure(
          fmt::format("{}: step {} stays at {:.1f} degrees up to the largest coefficient the "
                      "rest angles allow ({:.6g})",
                      asked, k, search.lower_angle(), search.lower_coefficient()));
    case AnglePlacement::kNoLanding:
      break;
  }
  return numerical_failure(
      fmt::format("{}: step {} found no coefficient putting the fold at {:.1f} +- {:.2g} "
                  "degrees in {} trials (last bracket [{:.6g}, {:.6g}])",
                  asked, k, step.aim, step.tolerance, kMaxAngleTrials, search.lower_coefficient(),
                  search.upper_coefficient()));
}

bool ScheduleContext::emit(StepRecord& record) const {
  result.total_newton_iterations += record.newton_iterations;
  result.total_coarse_newton_iterations += record.coarse_newton_iterations;
  const bool go_on = !callbacks.on_step || callbacks.on_step(record);
  result.steps.push_back(std::move(record));
  return go_on;
}

}  // namespace modalfold
