#include "core/contact/potentials/step_memory.h"

#include <gtest/gtest.h>

namespace modalfold {
namespace {

/// Two vertices: x = (0,0,0), (1,0,0); the step moves both by (0, 0, 2).
struct TwoVertexStep : ::testing::Test {
  Eigen::VectorXd x = (Eigen::VectorXd(6) << 0, 0, 0, 1, 0, 0).finished();
  Eigen::VectorXd dx = (Eigen::VectorXd(6) << 0, 0, 2, 0, 0, 2).finished();
  Eigen::VectorXd at(double t) const { return x + t * dx; }
};

TEST_F(TwoVertexStep, OffsetIsTheLargestVertexDistanceFromTheNearestPathPoint) {
  EXPECT_DOUBLE_EQ(offset_from_path(x, dx, at(0.5)), 0.0);
  Eigen::VectorXd y = at(0.25);
  y[3] += 0.3;  // the second vertex off the path by 0.3 along x
  EXPECT_NEAR(offset_from_path(x, dx, y), 0.3, 1e-15);
  // Beyond the end the nearest point is the end itself.
  EXPECT_NEAR(offset_from_path(x, dx, at(1.5)), 1.0, 1e-15);
  EXPECT_TRUE(on_path(x, dx, at(0.7), 1e-12));
  EXPECT_FALSE(on_path(x, dx, y, 0.5));  // twice the offset, 0.6, is not within 0.5
  EXPECT_TRUE(on_path(x, dx, y, 0.7));
  EXPECT_FALSE(on_path(x, dx, Eigen::VectorXd::Zero(3), 1.0));  // another sheet's size
}

TEST_F(TwoVertexStep, PathCoverageShrinksByTwiceTheOffsetAndIsAbsentUntilRemembered) {
  ContactStepMemory memory;
  EXPECT_EQ(memory.path_coverage(at(0.5)), -1.0);
  ContactCandidates candidates;
  candidates.point_triangle.push_back({});
  memory.remember_path(x, dx, 1.0, candidates);
  EXPECT_EQ(memory.path_candidates().size(), 1u);
  EXPECT_DOUBLE_EQ(memory.path_coverage(at(0.5)), 1.0);
  Eigen::VectorXd y = at(0.5);
  y[0] += 0.1;
  EXPECT_NEAR(memory.path_coverage(y), 0.8, 1e-15);
  EXPECT_EQ(memory.path_coverage(Eigen::VectorXd::Zero(3)), -1.0);
}

TEST_F(TwoVertexStep, SegmentCoverageShrinksByTwiceTheSegmentsOffsetFromThePath) {
  ContactStepMemory memory;
  EXPECT_EQ(memory.segment_coverage(x, 0.5 * dx), -1.0);
  memory.remember_path(x, dx, 1.0, {});
  // Any part of the path from its start, or the whole path, is covered at the inflation.
  EXPECT_DOUBLE_EQ(memory.segment_coverage(x, 0.5 * dx), 1.0);
  EXPECT_DOUBLE_EQ(memory.segment_coverage(x, dx), 1.0);
  // A segment bent off it by 0.2 (the second vertex along x) at its end.
  Eigen::VectorXd bent = 0.5 * dx;
  bent[3] += 0.2;
  EXPECT_NEAR(memory.segment_coverage(x, bent), 0.6, 1e-15);
  // Beyond the path's end the end is the nearest point: a longer step is 1 off at its end.
  EXPECT_NEAR(memory.segment_coverage(x, 1.5 * dx), -1.0, 1e-15);
  // Backwards: the nearest path point is its start.
  EXPECT_NEAR(memory.segment_coverage(x, -0.25 * dx), 0.0, 1e-15);
  // From another start, or another sheet's size, nothing is known.
  EXPECT_EQ(memory.segment_coverage(at(0.5), 0.25 * dx), -1.0);
  EXPECT_EQ(memory.segment_coverage(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)), -1.0);
}

TEST_F(TwoVertexStep, CertifiedAndHeldStepsServeOnlyStatesOnThemAndHeldOnlyForItsBuild) {
  ContactStepMemory memory;
  EXPECT_FALSE(memory.on_certified_step(at(0.5), 0.1));
  EXPECT_FALSE(memory.on_held_step(at(0.5), 0.1, 0));
  memory.remember_certified_step(x, dx);
  memory.remember_held_step(x, dx, 3);
  EXPECT_TRUE(memory.on_certified_step(at(0.5), 0.1));
  EXPECT_FALSE(memory.on_certified_step(at(0.5) + Eigen::VectorXd::Constant(6, 0.1), 0.1));
  EXPECT_TRUE(memory.on_held_step(at(1.0), 0.1, 3));
  EXPECT_FALSE(memory.on_held_step(at(1.0), 0.1, 4));  // the lists were built again since
  // A newer step replaces the older one.
  memory.remember_certified_step(at(1.0), dx);
  EXPECT_FALSE(memory.on_certified_step(at(0.5), 0.1));
  EXPECT_TRUE(memory.on_certified_step(at(1.5), 0.1));
}

}  // namespace
}  // namespace modalfold
