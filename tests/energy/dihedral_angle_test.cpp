#include "core/energy/dihedral_angle.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "support/finite_difference.h"

namespace modalfold {
namespace {

using testing::fd_gradient;
using testing::fd_jacobian;
using testing::relative_error;

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;
constexpr double kDerivativeTolerance = 1e-6;

/// A hinge along the x axis: face0 flat in z = 0 (flap0 at +y), flap1 rotated by `fold` about
/// the edge toward +z, so the expected angle is −fold (flap toward the normal side).
Vector12d hinge_with_fold(double fold, double flap_length = 1.0) {
  Vector12d x;
  x << 0, 0, 0, 1, 0, 0, 0.4, 1, 0, 0.6, -flap_length * std::cos(fold),
      flap_length * std::sin(fold);
  return x;
}

Vector12d transformed(const Vector12d& x, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Vector12d y;
  for (int k = 0; k < 4; ++k) y.segment<3>(3 * k) = R * x.segment<3>(3 * k) + t;
  return y;
}

void expect_derivatives_match(const Vector12d& x) {
  Vector12d g;
  Matrix12d H;
  dihedral_angle(x, &g, &H);
  const double h = 1e-6 * x.cwiseAbs().maxCoeff();
  auto f = [](const Eigen::VectorXd& y) { return dihedral_angle(Vector12d(y)); };
  auto grad = [](const Eigen::VectorXd& y) {
    Vector12d gy;
    dihedral_angle(Vector12d(y), &gy);
    return Eigen::VectorXd(gy);
  };
  EXPECT_LT(relative_error(g, fd_gradient(f, x, h), 1e-12), kDerivativeTolerance);
  EXPECT_LT(relative_error(H, fd_jacobian(grad, x, h), 1e-12), kDerivativeTolerance);
  EXPECT_LT((H - H.transpose()).norm(), 1e-12 * std::max(1.0, H.norm()));
}

TEST(DihedralAngle, FlatPairIsZero) { EXPECT_DOUBLE_EQ(dihedral_angle(hinge_with_fold(0.0)), 0.0); }

TEST(DihedralAngle, MatchesConstructedFoldAndSign) {
  for (double deg : {-175.0, -120.0, -30.0, 10.0, 45.0, 90.0, 150.0, 175.0, 179.0}) {
    const double fold = deg * kRadiansPerDegree;
    EXPECT_NEAR(dihedral_angle(hinge_with_fold(fold)), -fold, 1e-12) << deg;
  }
}

TEST(DihedralAngle, IndependentOfWhichFaceIsFirst) {
  const Vector12d x = hinge_with_fold(0.7);
  Vector12d swapped;  // edge reversed, flaps swapped: face order exchanged
  swapped << x.segment<3>(3), x.segment<3>(0), x.segment<3>(9), x.segment<3>(6);
  EXPECT_NEAR(dihedral_angle(x), dihedral_angle(swapped), 1e-14);
}

TEST(DihedralAngle, InvariantUnderRigidMotion) {
  auto& rng = testing::test_rng();
  for (int trial = 0; trial < 20; ++trial) {
    const Vector12d x = hinge_with_fold(0.3 + 0.1 * trial);
    const Vector12d y =
        transformed(x, testing::random_rotation(rng), testing::random_vector(3, 5.0, rng));
    EXPECT_NEAR(dihedral_angle(x), dihedral_angle(y), 1e-12);
  }
}

TEST(DihedralAngle, DerivativesMatchFiniteDifferencesOnRandomStencils) {
  auto& rng = testing::test_rng();
  for (int trial = 0; trial < 200; ++trial) {
    const Vector12d x = hinge_with_fold(0.0) + testing::random_vector(12, 0.3, rng);
    expect_derivatives_match(x);
  }
}

TEST(DihedralAngle, DerivativesMatchNearHalfTurnAndUnderLargeRotations) {
  auto& rng = testing::test_rng();
  for (double deg : {90.0, 150.0, 170.0, 175.0, -175.0, 179.0}) {
    const Vector12d x = hinge_with_fold(deg * kRadiansPerDegree, 0.8);
    expect_derivatives_match(
        transformed(x, testing::random_rotation(rng), testing::random_vector(3, 2.0, rng)));
  }
}

TEST(DihedralAngle, DerivativesMatchForSliverAndTinyStencils) {
  // Sliver flap (height 1e-3 of the edge) and the same stencil scaled by 1e-4.
  Vector12d sliver;
  sliver << 0, 0, 0, 1, 0, 0, 0.5, 1e-3, 0, 0.5, -0.7, 0.4;
  expect_derivatives_match(sliver);
  expect_derivatives_match(1e-4 * hinge_with_fold(0.9));
}

TEST(DihedralAngle, CollapsedStencilGivesZeroNotNaN) {
  Vector12d x;
  x << 0, 0, 0, 1, 0, 0, 0.5, 0, 0, 0.5, -1, 0;  // face 0 has zero area
  Vector12d g;
  Matrix12d H;
  EXPECT_EQ(dihedral_angle(x, &g, &H), 0.0);
  EXPECT_TRUE(g.allFinite());
  EXPECT_TRUE(H.allFinite());
}

}  // namespace
}  // namespace modalfold
