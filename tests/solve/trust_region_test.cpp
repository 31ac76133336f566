#include "core/solve/trust_region.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <vector>

namespace modalfold {
namespace {

using Matrix = SparseCholesky::Matrix;

/// Upper triangle of a dense symmetric matrix given row by row.
Matrix upper_of(const std::vector<std::vector<double>>& rows) {
  const int n = static_cast<int>(rows.size());
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < n; ++j) entries.emplace_back(i, j, rows[i][j]);
  }
  Matrix m(n, n);
  m.setFromTriplets(entries.begin(), entries.end());
  m.makeCompressed();
  return m;
}

Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

constexpr double kNoMaxShift = 1e12;

TEST(TrustRegionStep, DefiniteHessianInsideTheRadiusTakesTheNewtonStep) {
  const Matrix h = upper_of({{4.0, 1.0}, {1.0, 3.0}});
  const Eigen::VectorXd g = vec({1.0, -2.0});
  SparseCholesky cholesky;
  cholesky.analyze(h);
  const TrustRegionStep step = trust_region_step(cholesky, h, g, 10.0, 0.0, kNoMaxShift);
  const Eigen::VectorXd newton = -Eigen::Matrix2d{{4.0, 1.0}, {1.0, 3.0}}.ldlt().solve(g);
  EXPECT_EQ(step.shift, 0.0);
  EXPECT_FALSE(step.indefinite);
  EXPECT_EQ(step.factorizations, 1);
  EXPECT_LT((step.step - newton).norm(), 1e-12);
  EXPECT_NEAR(step.predicted(), 0.5 * g.dot(newton), 1e-12);
}

TEST(TrustRegionStep, LongNewtonStepIsShiftedOntoTheBoundary) {
  const Matrix h = upper_of({{1.0, 0.0}, {0.0, 100.0}});
  const Eigen::VectorXd g = vec({-1.0, -1.0});  // Newton step (1, 0.01)
  SparseCholesky cholesky;
  cholesky.analyze(h);
  const double radius = 0.1;
  const TrustRegionStep step = trust_region_step(cholesky, h, g, radius, 0.0, kNoMaxShift);
  EXPECT_GT(step.shift, 0.0);
  EXPECT_NEAR(step.step.norm(), radius, 0.2 * radius);
  // The step solves the shifted system (no rescaling was needed).
  const Eigen::Vector2d residual =
      Eigen::Vector2d{(1.0 + step.shift) * step.step[0], (100.0 + step.shift) * step.step[1]} + g;
  EXPECT_LT(residual.norm(), 1e-10);
  // At least the decrease of the steepest-descent step to the boundary (the Cauchy point).
  const Eigen::Vector2d cauchy = -radius * g.normalized();
  const double cauchy_model =
      g.dot(cauchy) + 0.5 * (cauchy[0] * cauchy[0] + 100.0 * cauchy[1] * cauchy[1]);
  EXPECT_LT(step.predicted(), cauchy_model);
}

TEST(TrustRegionStep, AtASaddleTheStepFollowsNegativeCurvatureToTheBoundary) {
  // f = x² − y²/2 at its saddle, with a gradient that has no weight on y (the hard case).
  const Matrix h = upper_of({{2.0, 0.0}, {0.0, -1.0}});
  const Eigen::VectorXd g = vec({1e-3, 0.0});
  SparseCholesky cholesky;
  cholesky.analyze(h);
  const double radius = 0.5;
  const TrustRegionStep step = trust_region_step(cholesky, h, g, radius, 0.0, kNoMaxShift);
  EXPECT_TRUE(step.indefinite);
  EXPECT_TRUE(step.negative_curvature);
  EXPECT_GT(step.shift, 1.0);  // H + μI definite
  EXPECT_NEAR(step.step.norm(), radius, 1e-9);
  EXPECT_GT(std::abs(step.step[1]), 0.99 * radius);
  EXPECT_LT(step.predicted(), -0.1);  // ≈ −½ · 0.5²
}

TEST(TrustRegionStep, NoShiftUpToTheLimitFactorsLeavesNoStep) {
  const Matrix h = upper_of({{-5.0, 0.0}, {0.0, 1.0}});
  SparseCholesky cholesky;
  cholesky.analyze(h);
  const TrustRegionStep step = trust_region_step(cholesky, h, vec({1.0, 1.0}), 1.0, 0.0, 2.0);
  EXPECT_EQ(step.step.size(), 0);
}

TEST(TrustRadius, RatioTestShrinksKeepsAndGrows) {
  EXPECT_DOUBLE_EQ(next_trust_radius(1.0, -3.0, 0.8), 0.25 * 0.8);    // energy rose
  EXPECT_DOUBLE_EQ(next_trust_radius(1.0, 0.1, 1.0), 0.25);           // poor model
  EXPECT_DOUBLE_EQ(next_trust_radius(1.0, 0.5, 1.0), 1.0);            // fair model
  EXPECT_DOUBLE_EQ(next_trust_radius(1.0, 0.9, 1.0), 2.0);            // good, on the boundary
  EXPECT_DOUBLE_EQ(next_trust_radius(1.0, 0.9, 0.3), 1.0);            // good, but well inside
  EXPECT_DOUBLE_EQ(next_trust_radius(1.0, std::nan(""), 1.0), 0.25);  // a non-finite trial
}

/// f(x, y) = x² + y⁴/4 − y²/2: a saddle at the origin, minima at (0, ±1).
struct DoubleWell {
  static double energy(const Eigen::VectorXd& p) {
    return p[0] * p[0] + 0.25 * std::pow(p[1], 4) - 0.5 * p[1] * p[1];
  }
  static Eigen::VectorXd gradient(const Eigen::VectorXd& p) {
    return vec({2.0 * p[0], std::pow(p[1], 3) - p[1]});
  }
  static Matrix hessian(const Eigen::VectorXd& p) {
    return upper_of({{2.0, 0.0}, {0.0, 3.0 * p[1] * p[1] - 1.0}});
  }
};

TEST(TrustRegionNewton, LeavesTheSaddleOfADoubleWellForAMinimum) {
  // From the saddle with a gradient across the well only: Newton on the exact Hessian would
  // converge to the saddle; the trust region leaves it along negative curvature.
  constexpr int kMaxIterations = 20;
  Eigen::VectorXd p = vec({0.3, 0.0});
  double radius = 0.1;
  double shift = 0.0;
  SparseCholesky cholesky;
  cholesky.analyze(DoubleWell::hessian(p));
  int iterations = 0;
  for (; iterations < kMaxIterations && DoubleWell::gradient(p).norm() > 1e-10; ++iterations) {
    const Matrix h = DoubleWell::hessian(p);
    const Eigen::VectorXd g = DoubleWell::gradient(p);
    const TrustRegionStep step = trust_region_step(cholesky, h, g, radius, shift, kNoMaxShift);
    ASSERT_GT(step.step.size(), 0);
    shift = step.indefinite ? step.shift : 0.0;
    const Eigen::VectorXd trial = p + step.step;
    const double ratio = (DoubleWell::energy(trial) - DoubleWell::energy(p)) / step.predicted();
    radius = next_trust_radius(radius, ratio, step.step.norm());
    if (ratio > 1e-4) p = trial;
  }
  EXPECT_LT(iterations, kMaxIterations);  // measured: 11
  EXPECT_NEAR(std::abs(p[1]), 1.0, 1e-9);
  EXPECT_NEAR(p[0], 0.0, 1e-9);
}

}  // namespace
}  // namespace modalfold
