#include "core/energy/hinge_bending.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/energy/dihedral_angle.h"
#include "support/finite_difference.h"

namespace modalfold {
namespace {

using testing::fd_gradient;
using testing::fd_jacobian;
using testing::relative_error;

constexpr double kPi = std::numbers::pi;

Vector12d bending_hinge_with_fold(double fold) {
  Vector12d x;
  x << 0, 0, 0, 1, 0, 0, 0.4, 1, 0, 0.6, -std::cos(fold), std::sin(fold);
  return 0.01 * x;
}

TEST(HingeBending, WeightIsThreeKbEdgeSquaredOverAreas) {
  EXPECT_DOUBLE_EQ(hinge_weight(2.0, 3.0, 1.0, 2.0), 3.0 * 2.0 * 9.0 / 3.0);
}

TEST(HingeBending, WrappedDifferenceStaysInHalfOpenInterval) {
  EXPECT_NEAR(wrapped_angle_difference(0.9 * kPi, -0.9 * kPi), -0.2 * kPi, 1e-14);
  EXPECT_NEAR(wrapped_angle_difference(-0.9 * kPi, 0.9 * kPi), 0.2 * kPi, 1e-14);
  EXPECT_DOUBLE_EQ(wrapped_angle_difference(kPi, 0.0), kPi);
  EXPECT_DOUBLE_EQ(wrapped_angle_difference(-kPi, 0.0), kPi);
}

TEST(HingeBending, WrapsRestAnglesOfAnySize) {
  // Extrapolation makes rest angles c times a mode's angle: many turns, or absurdly many
  // (a subtract-2π loop never ends once 2π is below the angle's ulp).
  EXPECT_NEAR(wrapped_angle_difference(0.1, 0.1 + 2e6 * kPi), 0.0, 1e-8);
  EXPECT_NEAR(wrapped_angle_difference(0.1, 0.1 - 7.5 * kPi), -0.5 * kPi, 1e-12);
  for (double rest : {1e17, -1e17, 1e300, -1e300}) {
    const double d = wrapped_angle_difference(0.3, rest);
    EXPECT_TRUE(d > -kPi && d <= kPi) << rest << " -> " << d;
  }
}

TEST(HingeBending, EnergyIsWeightTimesSquaredAngleChange) {
  const double fold = 0.8, rest = -0.3, weight = 2e-3;
  EXPECT_NEAR(hinge_energy(bending_hinge_with_fold(fold), weight, rest),
              weight * std::pow(-fold - rest, 2), 1e-15);
  EXPECT_NEAR(hinge_energy(bending_hinge_with_fold(fold), weight, -fold), 0.0, 1e-20);
}

TEST(HingeBending, SmoothAcrossHalfTurnWithRestAngleNearPi) {
  // A rest angle of 179° and a state at −179° differ by 2°, not 358°.
  const double rest = 179.0 * kPi / 180.0;
  const Vector12d x = bending_hinge_with_fold(179.0 * kPi / 180.0);  // theta = −179°
  EXPECT_NEAR(hinge_energy(x, 1.0, rest), std::pow(2.0 * kPi / 180.0, 2), 1e-10);
}

TEST(HingeBending, DerivativesMatchFiniteDifferences) {
  auto& rng = testing::test_rng();
  for (double deg : {0.0, 30.0, 90.0, 150.0, 175.0, -175.0}) {
    for (double rest : {0.0, 0.5, -2.5}) {
      const Vector12d x =
          bending_hinge_with_fold(deg * kPi / 180.0) + testing::random_vector(12, 5e-4, rng);
      const double weight = 1.7e-4;
      Vector12d g;
      Matrix12d H;
      hinge_energy(x, weight, rest, &g, &H);
      const double h = 1e-8;
      auto f = [&](const Eigen::VectorXd& y) { return hinge_energy(Vector12d(y), weight, rest); };
      auto grad = [&](const Eigen::VectorXd& y) {
        Vector12d gy;
        hinge_energy(Vector12d(y), weight, rest, &gy);
        return Eigen::VectorXd(gy);
      };
      EXPECT_LT(relative_error(g, fd_gradient(f, x, h), 1e-30), 1e-6) << deg << " " << rest;
      EXPECT_LT(relative_error(H, fd_jacobian(grad, x, h), 1e-30), 1e-6) << deg << " " << rest;
    }
  }
}

TEST(HingeBending, RestAngleForceDerivativeMatchesFiniteDifference) {
  const Vector12d x = bending_hinge_with_fold(0.6);
  const double weight = 3e-4, rest = 0.1, h = 1e-7;
  Vector12d gp, gm;
  hinge_energy(x, weight, rest + h, &gp);
  hinge_energy(x, weight, rest - h, &gm);
  EXPECT_LT(
      relative_error(hinge_rest_angle_force_derivative(x, weight), (gp - gm) / (2 * h), 1e-30),
      1e-7);
}

}  // namespace
}  // namespace modalfold
