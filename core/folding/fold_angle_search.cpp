#include "core/folding/fold_angle_search.h"

#include <algorithm>
#include <cmath>

namespace modalfold {
namespace {

/// Without an upper end a secant step may grow to at most this many times the linearised
/// estimate of the gap: the angle can stall in c (contact, a flattening branch), and an
/// unbounded secant would jump far past the aim.
constexpr double kMaxGrowth = 4.0;
/// Inside a bracket the secant point must stay this fraction of the width away from both
/// ends; closer, bisection makes surer progress (regula falsi stalls at one end).
constexpr double kBracketMargin = 0.1;
/// After this many bracketed trials in a row on one side, bisect (the Illinois idea: a
/// secant that keeps landing on one side converges only linearly, if at all, at a jump).
constexpr int kStallingMoves = 2;

}  // namespace

FoldAngleSearch::FoldAngleSearch(double c_start, double angle_start, double aim_deg,
                                 double degrees_to_coefficient, double c_limit)
    : lower_{c_start, angle_start},
      aim_(aim_deg),
      degrees_to_coefficient_(degrees_to_coefficient),
      limit_(c_limit) {}

double FoldAngleSearch::next_trial() const {
  const double gap = aim_ - lower_.angle;
  if (upper_) {
    const double width = upper_->c - lower_.c;
    const double rise = upper_->angle - lower_.angle;
    double c = lower_.c + 0.5 * width;
    if (rise > 0.0 && same_end_moves_ < kStallingMoves) c = lower_.c + width * gap / rise;
    const double margin = kBracketMargin * width;
    if (!(c >= lower_.c + margin && c <= upper_->c - margin)) c = lower_.c + 0.5 * width;
    return c;
  }
  const double linearised = gap * degrees_to_coefficient_;
  double step = linearised;
  if (previous_lower_) {
    const double rise = lower_.angle - previous_lower_->angle;
    const double run = lower_.c - previous_lower_->c;
    if (rise > 0.0 && run > 0.0) step = std::min(gap * run / rise, kMaxGrowth * linearised);
  }
  return std::min(lower_.c + step, limit_);
}

void FoldAngleSearch::record_below(double c, double angle) {
  if (upper_) {
    same_end_moves_ = last_moved_lower_ ? same_end_moves_ + 1 : 1;
    last_moved_lower_ = true;
  }
  previous_lower_ = lower_;
  lower_ = {c, angle};
}

void FoldAngleSearch::record_above(double c, double angle) {
  same_end_moves_ = upper_ && !last_moved_lower_ ? same_end_moves_ + 1 : 1;
  last_moved_lower_ = false;
  upper_ = Point{c, angle};
}

AnglePlacement place_at_angle(FoldAngleSearch& search, double aim, double tolerance,
                              double min_width, int max_trials, bool jump_allowed,
                              const AngleTrials& trials, double& angle) {
  for (int trial = 0; trial < max_trials; ++trial) {
    if (search.at_limit()) return AnglePlacement::kOutOfReach;
    const double c = search.next_trial();
    const std::optional<double> measured = trials.try_at(c);
    if (!measured) return AnglePlacement::kTrialFailed;
    angle = *measured;
    if (std::abs(angle - aim) <= tolerance) return AnglePlacement::kPlaced;
    if (angle < aim) {
      search.record_below(c, angle);
      trials.keep_lower();
      if (!(search.has_upper() &&
            search.upper_coefficient() - search.lower_coefficient() < min_width))
        continue;
      // Closed in on the jump from below: the state is the lower end; keep it, or take the jump.
      if (!jump_allowed) return AnglePlacement::kJumpsOver;
      const std::optional<double> above = trials.try_at(search.upper_coefficient());
      if (!above) return AnglePlacement::kTrialFailed;
      angle = *above;
      return std::abs(angle - aim) <= tolerance ? AnglePlacement::kPlaced : AnglePlacement::kJumped;
    }
    search.record_above(c, angle);
    const bool narrow = search.upper_coefficient() - search.lower_coefficient() < min_width;
    // A snap past the aim: narrowing the bracket would pay for the snap's descent each trial.
    const bool snapped = trials.last_trial_snapped && trials.last_trial_snapped();
    if ((narrow || snapped) && jump_allowed) return AnglePlacement::kJumped;
    if (!trials.back_to_lower()) return AnglePlacement::kTrialFailed;
    angle = search.lower_angle();
    if (narrow) return AnglePlacement::kJumpsOver;
  }
  return AnglePlacement::kNoLanding;
}

}  // namespace modalfold
