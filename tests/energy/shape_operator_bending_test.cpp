#include "core/energy/shape_operator_bending.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/material/material.h"
#include "support/finite_difference.h"

namespace modalfold {
namespace {

using testing::fd_gradient;
using testing::fd_jacobian;
using testing::relative_error;

/// A triangle with each flap the mirror image of the opposite corner across its edge, so
/// every edge has a neighbour (full stencil). Lengths in metres, ~1 cm.
Vector18d mirrored_stencil() {
  const Eigen::Vector2d p[3] = {{0.0, 0.0}, {0.01, 0.001}, {0.004, 0.009}};
  Vector18d x = Vector18d::Zero();
  for (int i = 0; i < 3; ++i) x.segment<2>(3 * i) = p[i];
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d a = p[(i + 1) % 3], b = p[(i + 2) % 3];
    const Eigen::Vector2d d = (b - a).normalized();
    const Eigen::Vector2d q = p[i] - a;
    const Eigen::Vector2d mirrored = a + 2.0 * q.dot(d) * d - q;
    x.segment<2>(9 + 3 * i) = mirrored;
  }
  return x;
}

ShapeOperatorRest rest_of(const Vector18d& X, double thickness,
                          std::array<bool, 3> flaps = {true, true, true}) {
  return shape_operator_rest(X.segment<3>(0), X.segment<3>(3), X.segment<3>(6),
                             Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), thickness, flaps);
}

/// z = ½ (kxx x² + 2 kxy x y + kyy y²) applied to a flat stencil.
Vector18d on_quadratic(Vector18d x, double kxx, double kyy, double kxy) {
  for (int k = 0; k < 6; ++k) {
    const double px = x[3 * k], py = x[3 * k + 1];
    x[3 * k + 2] = 0.5 * (kxx * px * px + 2.0 * kxy * px * py + kyy * py * py);
  }
  return x;
}

Eigen::Matrix3d isotropic_stiffness(double youngs, double nu) {
  return derive_constants(IsotropicMaterial{youngs, nu, 1e-3, 500.0})->plane_stress;
}

TEST(ShapeOperator, ZeroOnFlatStencil) {
  const Vector18d X = mirrored_stencil();
  EXPECT_LT(shape_operator(X, rest_of(X, 1e-3)).norm(), 1e-14);
}

TEST(ShapeOperator, RecoversQuadraticSurfaceCurvature) {
  const Vector18d X = mirrored_stencil();
  const ShapeOperatorRest rest = rest_of(X, 1e-3);
  double previous_error = 1.0;
  for (double kappa : {10.0, 1.0, 0.1}) {
    const Eigen::Vector3d S = shape_operator(on_quadratic(X, kappa, 0.0, 0.0), rest);
    // Upward paraboloid: S = diag(−κ, 0) (sign of dihedral_angle.h).
    const double error = (S - Eigen::Vector3d(-kappa, 0.0, 0.0)).norm() / kappa;
    EXPECT_LT(error, 0.05) << kappa;
    EXPECT_LE(error, previous_error + 1e-12);
    previous_error = error;
  }
}

TEST(ShapeOperator, IsotropicEnergyIsKirchhoffPlate) {
  // With the consistent c, W_S = (D/2) A (k00² + k11² + 2ν k00 k11 + 2(1−ν) k01²).
  const double youngs = 4e6, nu = 0.2, h = 1e-3;
  const Vector18d X = mirrored_stencil();
  const ShapeOperatorRest rest = rest_of(X, h);
  const double area =
      0.5 * (X.segment<3>(3) - X.segment<3>(0)).cross(X.segment<3>(6) - X.segment<3>(0)).norm();
  const double D = youngs * h * h * h / (12.0 * (1.0 - nu * nu));
  for (const Eigen::Vector3d& k : {Eigen::Vector3d(2.0, 0, 0), Eigen::Vector3d(0, 3.0, 0),
                                   Eigen::Vector3d(0, 0, 1.5), Eigen::Vector3d(1.0, -2.0, 0.7)}) {
    const Vector18d x = on_quadratic(X, k[0], k[1], k[2]);
    const Eigen::Vector3d S = shape_operator(x, rest);
    const double expected =
        0.5 * D * area *
        (S[0] * S[0] + S[1] * S[1] + 2 * nu * S[0] * S[1] + 2 * (1 - nu) * S[2] * S[2]);
    const double w =
        shape_operator_energy(x, rest, isotropic_stiffness(youngs, nu), Eigen::Vector3d::Zero());
    EXPECT_NEAR(w / expected, 1.0, 1e-12);
  }
}

TEST(ShapeOperator, OrthotropicWithIsotropicParametersEqualsIsotropic) {
  const double youngs = 4e6, nu = 0.2;
  OrthotropicMaterial ortho;
  ortho.youngs_modulus_0 = ortho.youngs_modulus_1 = youngs;
  ortho.poisson_ratio_01 = nu;
  ortho.shear_modulus_01 = youngs / (2.0 * (1.0 + nu));
  const Eigen::Matrix3d C_ortho = derive_constants(ortho)->plane_stress;
  const Eigen::Matrix3d C_iso = isotropic_stiffness(youngs, nu);
  EXPECT_LT((C_ortho - C_iso).norm(), 1e-9 * C_iso.norm());
  const Vector18d X = mirrored_stencil();
  const ShapeOperatorRest rest = rest_of(X, 1e-3);
  const Vector18d x = on_quadratic(X, 1.0, -0.5, 0.8);
  EXPECT_NEAR(shape_operator_energy(x, rest, C_ortho, Eigen::Vector3d::Zero()) /
                  shape_operator_energy(x, rest, C_iso, Eigen::Vector3d::Zero()),
              1.0, 1e-12);
}

TEST(ShapeOperator, OrthotropicEnergyMatchesGargFormula) {
  OrthotropicMaterial m;  // Y0 = Y/10, Y1 = Y, nu01 = 0.2, G = Y/8 (supplement Sec. 3)
  m.youngs_modulus_0 = 0.4e6;
  m.youngs_modulus_1 = 4e6;
  m.poisson_ratio_01 = 0.2;
  m.shear_modulus_01 = 0.5e6;
  const double h = 1e-3;
  const Eigen::Matrix3d C = derive_constants(m)->plane_stress;
  const Vector18d X = mirrored_stencil();
  const ShapeOperatorRest rest = rest_of(X, h);
  const double area =
      0.5 * (X.segment<3>(3) - X.segment<3>(0)).cross(X.segment<3>(6) - X.segment<3>(0)).norm();
  const Vector18d x = on_quadratic(X, 1.0, -0.5, 0.8);
  const Eigen::Vector3d S = shape_operator(x, rest);
  const double eta = area * h * h * h / 12.0;
  const double y0 = m.youngs_modulus_0, y1 = m.youngs_modulus_1, y01 = m.poisson_ratio_01 * y1;
  const double c = eta * y0 * y1 / (2.0 * (y0 * y1 - y01 * y01));
  const double expected = c * (y0 * S[0] * S[0] + y1 * S[1] * S[1] + 2 * y01 * S[0] * S[1]) +
                          2 * eta * m.shear_modulus_01 * S[2] * S[2];
  EXPECT_NEAR(shape_operator_energy(x, rest, C, Eigen::Vector3d::Zero()) / expected, 1.0, 1e-12);
}

void expect_shape_operator_derivatives_match(const Vector18d& x, const ShapeOperatorRest& rest,
                                             const Eigen::Matrix3d& C,
                                             const Eigen::Vector3d& rest_shape) {
  Vector18d g;
  Matrix18d H;
  shape_operator_energy(x, rest, C, rest_shape, &g, &H);
  const double h = 1e-8;
  auto f = [&](const Eigen::VectorXd& y) {
    return shape_operator_energy(Vector18d(y), rest, C, rest_shape);
  };
  auto grad = [&](const Eigen::VectorXd& y) {
    Vector18d gy;
    shape_operator_energy(Vector18d(y), rest, C, rest_shape, &gy);
    return Eigen::VectorXd(gy);
  };
  EXPECT_LT(relative_error(g, fd_gradient(f, x, h), 1e-30), 1e-6);
  EXPECT_LT(relative_error(H, fd_jacobian(grad, x, h), 1e-30), 1e-6);
}

TEST(ShapeOperator, DerivativesMatchFiniteDifferences) {
  auto& rng = testing::test_rng();
  const Vector18d X = mirrored_stencil();
  const Eigen::Matrix3d C = isotropic_stiffness(4e6, 0.3);
  for (double h : {1e-5, 1e-3}) {
    for (std::array<bool, 3> flaps :
         {std::array<bool, 3>{true, true, true}, std::array<bool, 3>{true, false, true},
          std::array<bool, 3>{false, false, true}}) {
      const ShapeOperatorRest rest = rest_of(X, h, flaps);
      for (int trial = 0; trial < 10; ++trial) {
        const Vector18d x =
            on_quadratic(X, 30.0, -10.0, 5.0) + testing::random_vector(18, 1e-3, rng);
        expect_shape_operator_derivatives_match(x, rest, C, Eigen::Vector3d(5.0, -2.0, 1.0));
      }
    }
  }
}

TEST(ShapeOperator, RestForceDerivativeMatchesFiniteDifference) {
  const Vector18d X = mirrored_stencil();
  const ShapeOperatorRest rest = rest_of(X, 1e-3);
  const Eigen::Matrix3d C = isotropic_stiffness(4e6, 0.3);
  const Vector18d x = on_quadratic(X, 20.0, 5.0, -3.0);
  const Eigen::Vector3d S0(1.0, 2.0, -0.5), direction(0.3, -1.0, 0.7);
  const double h = 1e-6;
  Vector18d gp, gm;
  shape_operator_energy(x, rest, C, S0 + h * direction, &gp);
  shape_operator_energy(x, rest, C, S0 - h * direction, &gm);
  EXPECT_LT(relative_error(shape_operator_rest_force_derivative(x, rest, C, direction),
                           (gp - gm) / (2 * h), 1e-30),
            1e-7);
}

}  // namespace
}  // namespace modalfold
