#pragma once
/// Places one schedule step at a measured fold angle (issue #25): the coefficient c where the
/// largest fold angle of the equilibrium equals an aim. The angle need not be monotone in c,
/// so trials keep a bracket [below, above] and fall back to bisection where the secant
/// leaves it or the trend is not increasing.

#include <functional>
#include <optional>

namespace modalfold {

class FoldAngleSearch {
 public:
  /// Starts below the aim at (c_start, angle_start). `degrees_to_coefficient` converts an
  /// angle gap into a first coefficient step (the linearised schedule's conversion);
  /// `c_limit` > c_start bounds every trial.
  FoldAngleSearch(double c_start, double angle_start, double aim_deg, double degrees_to_coefficient,
                  double c_limit);

  /// The next coefficient to try; > lower end, <= the upper end or the limit.
  double next_trial() const;
  /// A trial at c measured `angle` below the aim: the new lower end.
  void record_below(double c, double angle);
  /// A trial at c measured `angle` above the aim: the new upper end.
  void record_above(double c, double angle);

  double lower_coefficient() const { return lower_.c; }
  double lower_angle() const { return lower_.angle; }
  bool has_upper() const { return upper_.has_value(); }
  double upper_coefficient() const { return upper_ ? upper_->c : limit_; }
  double upper_angle() const { return upper_ ? upper_->angle : lower_.angle; }
  /// The lower end reached the coefficient limit without an upper end: the aim is out of reach.
  bool at_limit() const { return !upper_ && lower_.c >= limit_; }

 private:
  struct Point {
    double c = 0.0;
    double angle = 0.0;
  };
  Point lower_;
  std::optional<Point> previous_lower_;  ///< the lower end before the last, for the secant slope
  std::optional<Point> upper_;
  /// Bracketed trials in a row that moved the same end: the secant is stalling at the other
  /// (a jump, or a strongly curved angle), so the next trial bisects.
  int same_end_moves_ = 0;
  bool last_moved_lower_ = false;
  double aim_;
  double degrees_to_coefficient_;
  double limit_;
};

/// How the search for one step ended.
enum class AnglePlacement {
  kPlaced,  ///< a trial landed within the tolerance of the aim
  kJumped,  ///< the angle jumps over the aim (no coefficient lands on it); the upper state is kept
  kJumpsOver,    ///< as kJumped where no jump is allowed: the lower end is restored
  kTrialFailed,  ///< a trial could not be solved (or was cancelled): the caller knows why
  kOutOfReach,   ///< the angle stays below the aim up to the coefficient limit
  kNoLanding,    ///< the trial budget ran out
};

/// Callbacks of one step's search. `try_at(c)` moves the state from the lower end to c and
/// returns its measured angle, none if it failed; `keep_lower()` makes the current state the
/// lower end; `back_to_lower()` restores it (false: cancelled or failed).
struct AngleTrials {
  std::function<std::optional<double>(double)> try_at;
  std::function<void()> keep_lower;
  std::function<bool()> back_to_lower;
  /// Optional: the last trial's continuation snapped through (its branch ended on the way).
  std::function<bool()> last_trial_snapped;
};

/// Searches until a trial lands within `tolerance` of the aim. A bracket narrower than
/// `min_width`, or a trial above the aim that snapped through, is a jump; it is kept
/// (kJumped) when `jump_allowed`, else (narrow brackets only) the lower end is
/// restored (kJumpsOver). On return the current state is the placed or jumped one, or (out of
/// reach, no landing) the lower end.
AnglePlacement place_at_angle(FoldAngleSearch& search, double aim, double tolerance,
                              double min_width, int max_trials, bool jump_allowed,
                              const AngleTrials& trials, double& angle);

}  // namespace modalfold
