/// Snap-through: where the equilibrium branch of a fold ends, the extrapolation follows the
/// descent to the next branch instead of failing.

#include <gtest/gtest.h>

#include <cstdio>

#include "core/contact/distance/triangle_intersection.h"
#include "core/folding/extrapolation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

/// Mode 6 (the first bending mode) of a 12×12 square rolls the sheet into a tube. Along the
/// straight Newton step, past ~40° the touching layers slide and the branch ends for the
/// solver: measured, no sub-step down to 1/1024 of the nominal step converges within 100
/// Newton iterations. The snap-through tests use that solver; following rotations (the
/// default) the tube rolls on without a snap (the last test).
struct RolledTube : ::testing::Test {
  const Sheet sheet = testing::make_sheet(testing::square_mesh(12));
  LinearModes modes;
  void SetUp() override {
    ModeOptions options;
    options.count = 8;
    auto computed = compute_linear_modes(sheet, options);
    ASSERT_TRUE(computed.ok()) << computed.status().to_string();
    modes = *computed;
  }
  ExtrapolationRequest request(bool snap_through, bool follow_rotations = false) const {
    ExtrapolationRequest r;
    r.newton.follow_rotations = follow_rotations;
    r.modes = {{6, 1.0}};
    r.max_linearised_fold_angle_deg = 90.0;
    r.steps = 10;
    r.contact.mode = ContactMode::kOn;
    r.snap_through = snap_through;
    // Halving stops below the snap threshold: the failing run need not go to 1/1024.
    r.min_step_fraction = 1.0 / 16.0;
    return r;
  }
  /// Expects every step converged, free of intersections and with a positive clearance;
  /// returns how many snapped.
  int snaps_of_intersection_free_equilibria(const ExtrapolationResult& result) const {
    int snapped = 0;
    for (const StepRecord& s : result.steps) {
      snapped += s.snapped;
      EXPECT_TRUE(s.converged) << "step " << s.step;
      EXPECT_FALSE(mesh_self_intersects(sheet.mesh(), s.positions)) << "step " << s.step;
      EXPECT_GT(s.min_distance, 0.0) << "step " << s.step;
    }
    return snapped;
  }
};

TEST_F(RolledTube, WithoutSnapThroughTheBranchEndsInANumericalFailure) {
  const auto result = extrapolate(sheet, modes, request(false));
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  EXPECT_FALSE(result->completed);
  EXPECT_EQ(result->failure.code(), StatusCode::kNumericalFailure);
  EXPECT_LT(result->steps.size(), 10u);
}

TEST_F(RolledTube, SnapThroughReachesTheEndWithEveryStateAnIntersectionFreeEquilibrium) {
  const auto result = extrapolate(sheet, modes, request(true));
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  ASSERT_TRUE(result->completed) << result->failure.to_string();
  ASSERT_EQ(result->steps.size(), 10u);
  EXPECT_GE(snaps_of_intersection_free_equilibria(*result), 1)
      << "the scene must really end its branch";
  // The rolled tube keeps rolling: the last state folds further than the one before the snap.
  EXPECT_GT(result->steps.back().max_fold_angle_deg, result->steps.front().max_fold_angle_deg);
}

TEST_F(RolledTube, ASmallestStepAboveTheSnapFractionIsWhereTheSnapIsTaken) {
  // No sub-step below a quarter of the nominal one is ever tried, so a solve at that size
  // that runs out of iterations is the last attempt: taken for a snap (not a failure of the
  // request, although a quarter is above the snap fraction).
  ExtrapolationRequest coarse = request(true);
  coarse.min_step_fraction = 1.0 / 4.0;
  coarse.snap_step_fraction = 1.0 / 8.0;
  const auto result = extrapolate(sheet, modes, coarse);
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  ASSERT_TRUE(result->completed) << result->failure.to_string();
  ASSERT_EQ(result->steps.size(), 10u);
  EXPECT_GE(snaps_of_intersection_free_equilibria(*result), 1)
      << "the scene must really end its branch at that step size";
}

TEST_F(RolledTube, FollowingRotationsTheTubeRollsToTheEndWithoutASnap) {
  const auto straight = extrapolate(sheet, modes, request(true));
  const auto followed = extrapolate(sheet, modes, request(false, true));
  ASSERT_TRUE(straight.ok() && followed.ok());
  ASSERT_TRUE(followed->completed) << followed->failure.to_string();
  ASSERT_EQ(followed->steps.size(), 10u);
  for (const StepRecord& s : followed->steps) {
    EXPECT_TRUE(s.converged) << "step " << s.step;
    EXPECT_TRUE(s.stable) << "step " << s.step;
    EXPECT_FALSE(s.snapped) << "step " << s.step;
    EXPECT_FALSE(mesh_self_intersects(sheet.mesh(), s.positions)) << "step " << s.step;
  }
  EXPECT_GT(followed->steps.back().max_fold_angle_deg, followed->steps.front().max_fold_angle_deg);
  EXPECT_LT(followed->total_newton_iterations, straight->total_newton_iterations);
  std::printf("rolled tube: %d Newton iterations following rotations, %d straight\n",
              followed->total_newton_iterations, straight->total_newton_iterations);
}

}  // namespace
}  // namespace modalfold
