#include "core/energy/membrane_stvk.h"

#include <gtest/gtest.h>

#include "core/material/material.h"
#include "support/finite_difference.h"

namespace modalfold {
namespace {

using testing::fd_gradient;
using testing::fd_jacobian;
using testing::relative_error;

constexpr double kMembraneDerivativeTolerance = 1e-6;

struct Triangle {
  Vector9d X;
  MembraneRest rest;
  Eigen::Matrix3d stiffness;
};

Triangle make_triangle(double thickness = 1e-3, double youngs = 4e6, double nu = 0.2) {
  Triangle t;
  t.X << 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.003, 0.008, 0.0;
  t.rest = membrane_rest(t.X.segment<3>(0), t.X.segment<3>(3), t.X.segment<3>(6),
                         Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  const auto c = derive_constants(IsotropicMaterial{youngs, nu, thickness, 500.0});
  t.stiffness = thickness * c->plane_stress;
  return t;
}

Vector9d rigidly_moved(const Vector9d& x, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Vector9d y;
  for (int k = 0; k < 3; ++k) y.segment<3>(3 * k) = R * x.segment<3>(3 * k) + t;
  return y;
}

TEST(MembraneStvk, ZeroEnergyAndGradientAtRest) {
  const Triangle t = make_triangle();
  Vector9d g;
  Matrix9d H;
  EXPECT_NEAR(membrane_energy(t.X, t.rest, t.stiffness, &g, &H), 0.0, 1e-30);
  // Round-off only: relative to the characteristic membrane force h Y l (~40 N here).
  const double force_scale = t.stiffness(0, 0) * 0.01;
  EXPECT_LT(g.norm(), 1e-14 * force_scale);
}

TEST(MembraneStvk, InvariantUnderRigidMotion) {
  auto& rng = testing::test_rng();
  const Triangle t = make_triangle();
  for (int trial = 0; trial < 20; ++trial) {
    const Vector9d x = t.X + testing::random_vector(9, 2e-3, rng);
    const double w = membrane_energy(x, t.rest, t.stiffness);
    const Vector9d y =
        rigidly_moved(x, testing::random_rotation(rng), testing::random_vector(3, 1.0, rng));
    EXPECT_NEAR(membrane_energy(y, t.rest, t.stiffness), w, 1e-10 * w);
    EXPECT_NEAR(
        membrane_energy(rigidly_moved(t.X, testing::random_rotation(rng), Eigen::Vector3d(1, 2, 3)),
                        t.rest, t.stiffness),
        0.0, 1e-20);
  }
}

TEST(MembraneStvk, UniaxialStretchMatchesClosedForm) {
  const double youngs = 4e6, nu = 0.3, h = 2e-4;
  const Triangle t = make_triangle(h, youngs, nu);
  for (double stretch : {0.8, 0.99, 1.01, 1.5}) {
    Vector9d x = t.X;
    for (int k = 0; k < 3; ++k) x[3 * k] *= stretch;
    const double e00 = 0.5 * (stretch * stretch - 1.0);
    const double expected = 0.5 * h * t.rest.area * youngs / (1.0 - nu * nu) * e00 * e00;
    EXPECT_NEAR(membrane_energy(x, t.rest, t.stiffness), expected, 1e-12 * expected) << stretch;
  }
}

TEST(MembraneStvk, DerivativesMatchFiniteDifferences) {
  auto& rng = testing::test_rng();
  for (double thickness : {1e-5, 1e-3, 1e-2}) {
    const Triangle t = make_triangle(thickness);
    for (int trial = 0; trial < 50; ++trial) {
      // Large rotations plus strains of up to ~30 %.
      const Vector9d x =
          rigidly_moved(t.X + testing::random_vector(9, 3e-3, rng), testing::random_rotation(rng),
                        testing::random_vector(3, 0.1, rng));
      Vector9d g;
      Matrix9d H;
      membrane_energy(x, t.rest, t.stiffness, &g, &H);
      const double h = 1e-7;
      auto f = [&](const Eigen::VectorXd& y) {
        return membrane_energy(Vector9d(y), t.rest, t.stiffness);
      };
      auto grad = [&](const Eigen::VectorXd& y) {
        Vector9d gy;
        membrane_energy(Vector9d(y), t.rest, t.stiffness, &gy);
        return Eigen::VectorXd(gy);
      };
      EXPECT_LT(relative_error(g, fd_gradient(f, x, h), 1e-30), kMembraneDerivativeTolerance);
      EXPECT_LT(relative_error(H, fd_jacobian(grad, x, h), 1e-30), kMembraneDerivativeTolerance);
    }
  }
}

TEST(MembraneStvk, GreenStrainOfEquibiaxialStretch) {
  const Triangle t = make_triangle();
  const Vector9d x = 1.01 * t.X;
  const Eigen::Matrix2d E = membrane_green_strain(x, t.rest);
  EXPECT_NEAR(E(0, 0), 0.5 * (1.01 * 1.01 - 1.0), 1e-14);
  EXPECT_NEAR(E(1, 1), 0.5 * (1.01 * 1.01 - 1.0), 1e-14);
  EXPECT_NEAR(E(0, 1), 0.0, 1e-14);
}

}  // namespace
}  // namespace modalfold
