// The bracketed secant search of a measured-angle step on synthetic angle curves.
#include "core/folding/fold_angle_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace modalfold {
namespace {

constexpr double kTolerance = 0.5;
constexpr double kMinWidth = 1e-3;
constexpr int kTrials = 30;  ///< room for bisecting a jump down to kMinWidth
constexpr double kLimit = 100.0;

struct Outcome {
  AnglePlacement placement;
  double angle = 0.0;
  double c = 0.0;
  int trials = 0;
};

/// Runs a search from c = 0 on angle(c), the state being just c.
Outcome search(const std::function<double(double)>& angle_of, double aim,
               bool jump_allowed = false) {
  double c = 0.0;
  double c_lower = 0.0;
  int trials = 0;
  FoldAngleSearch search(0.0, angle_of(0.0), aim, 1.0, kLimit);
  const AngleTrials callbacks{[&](double trial) -> std::optional<double> {
                                ++trials;
                                c = trial;
                                return angle_of(c);
                              },
                              [&] { c_lower = c; },
                              [&] {
                                c = c_lower;
                                return true;
                              },
                              {}};
  Outcome out;
  out.placement = place_at_angle(search, aim, kTolerance, kMinWidth, kTrials, jump_allowed,
                                 callbacks, out.angle);
  out.c = c;
  out.trials = trials;
  return out;
}

TEST(FoldAngleSearch, LandsOnASmoothCurveInFewTrials) {
  const Outcome out = search([](double c) { return 120.0 * std::tanh(c / 40.0); }, 90.0);
  EXPECT_EQ(out.placement, AnglePlacement::kPlaced);
  EXPECT_NEAR(out.angle, 90.0, kTolerance);
  EXPECT_NEAR(120.0 * std::tanh(out.c / 40.0), out.angle, 1e-12) << "the state is the placed one";
  EXPECT_LE(out.trials, 6);
}

TEST(FoldAngleSearch, LandsWhereTheAngleIsNotMonotone) {
  // Rises, dips, rises again: the aim 60 is crossed once past the dip.
  const Outcome out = search(
      [](double c) {
        return c < 30.0 ? 1.5 * c : c < 40.0 ? 45.0 - (c - 30.0) : 35.0 + (c - 40.0);
      },
      60.0);
  EXPECT_EQ(out.placement, AnglePlacement::kPlaced);
  EXPECT_NEAR(out.angle, 60.0, kTolerance);
}

TEST(FoldAngleSearch, AngleThatStallsIsOutOfReach) {
  const Outcome out = search([](double c) { return 50.0 * (1.0 - std::exp(-c)); }, 60.0);
  EXPECT_EQ(out.placement, AnglePlacement::kOutOfReach);
  EXPECT_GT(out.angle, 49.0);
  EXPECT_LE(out.angle, 50.0);
  EXPECT_DOUBLE_EQ(out.c, kLimit);
}

TEST(FoldAngleSearch, AJumpOverTheAimIsReportedOrKept) {
  const auto jump = [](double c) { return c < 10.0 ? c : 80.0 + c; };
  const Outcome kept_lower = search(jump, 40.0, /*jump_allowed=*/false);
  EXPECT_EQ(kept_lower.placement, AnglePlacement::kJumpsOver);
  EXPECT_LT(kept_lower.c, 10.0) << "the lower end is restored";
  const Outcome jumped = search(jump, 40.0, /*jump_allowed=*/true);
  EXPECT_EQ(jumped.placement, AnglePlacement::kJumped);
  EXPECT_GE(jumped.angle, 90.0);
  EXPECT_NEAR(jumped.c, 10.0, kMinWidth);
}

TEST(FoldAngleSearch, ATrialThatSnappedPastTheAimIsTakenAtOnceWhereJumpsAreAllowed) {
  double c = 0.0;
  int trials = 0;
  FoldAngleSearch search(0.0, 0.0, 40.0, 1.0, kLimit);
  const AngleTrials callbacks{[&](double trial) -> std::optional<double> {
                                ++trials;
                                c = trial;
                                return c < 10.0 ? c : 80.0 + c;
                              },
                              [] {}, [] { return true; }, [&] { return c >= 10.0; }};
  double angle = 0.0;
  EXPECT_EQ(place_at_angle(search, 40.0, kTolerance, kMinWidth, kTrials, true, callbacks, angle),
            AnglePlacement::kJumped);
  EXPECT_EQ(trials, 1) << "no bisection across a snap";
  EXPECT_DOUBLE_EQ(angle, 120.0);
}

TEST(FoldAngleSearch, FailedTrialEndsTheSearch) {
  double c_lower = 0.0;
  FoldAngleSearch search(0.0, 0.0, 30.0, 1.0, kLimit);
  const AngleTrials callbacks{[](double) -> std::optional<double> { return std::nullopt; },
                              [&] { c_lower = 1.0; },
                              [] { return true; },
                              {}};
  double angle = -1.0;
  EXPECT_EQ(place_at_angle(search, 30.0, kTolerance, kMinWidth, kTrials, false, callbacks, angle),
            AnglePlacement::kTrialFailed);
  EXPECT_EQ(c_lower, 0.0);
}

}  // namespace
}  // namespace modalfold
