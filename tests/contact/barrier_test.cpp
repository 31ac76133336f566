#include "core/contact/potentials/barrier.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "contact_test_util.h"
#include "core/contact/distance/edge_edge_distance.h"
#include "core/contact/distance/edge_edge_mollifier.h"
#include "core/contact/potentials/contact_constraints.h"

namespace modalfold {
namespace {

using testing::gradient_error;
using testing::hessian_error;
using testing::of_stacked4;
using testing::split4;

std::mt19937& barrier_rng() {
  static std::mt19937 generator(4242u);
  return generator;
}

TEST(Barrier, DerivativesMatchCentralDifferencesAcrossTheRange) {
  const double s_hat = 1e-6;  // d̂ = 1 mm
  for (double fraction = 1e-4; fraction < 1.0; fraction *= 1.3) {
    const double s = fraction * s_hat;
    const double h = 1e-6 * s;
    const double fd1 = (barrier(s + h, s_hat) - barrier(s - h, s_hat)) / (2 * h);
    const double fd2 =
        (barrier_first_derivative(s + h, s_hat) - barrier_first_derivative(s - h, s_hat)) / (2 * h);
    EXPECT_NEAR(barrier_first_derivative(s, s_hat), fd1, 1e-6 * std::abs(fd1)) << fraction;
    EXPECT_NEAR(barrier_second_derivative(s, s_hat), fd2, 1e-6 * std::abs(fd2)) << fraction;
    EXPECT_GT(barrier(s, s_hat), 0.0);
    EXPECT_LT(barrier_first_derivative(s, s_hat), 0.0);  // repulsive
    EXPECT_GT(barrier_second_derivative(s, s_hat), 0.0);
  }
}

TEST(Barrier, IsTwiceContinuouslyZeroAtTheActivationDistanceAndInfiniteAtContact) {
  const double s_hat = 4.0;
  for (double s : {4.0, 4.5, 100.0}) {
    EXPECT_EQ(barrier(s, s_hat), 0.0);
    EXPECT_EQ(barrier_first_derivative(s, s_hat), 0.0);
    EXPECT_EQ(barrier_second_derivative(s, s_hat), 0.0);
  }
  const double below = s_hat * (1.0 - 1e-6);
  EXPECT_LT(barrier(below, s_hat), 1e-15);
  EXPECT_LT(std::abs(barrier_first_derivative(below, s_hat)), 1e-10);
  EXPECT_LT(std::abs(barrier_second_derivative(below, s_hat)), 1e-5);
  EXPECT_GT(barrier(1e-300, s_hat), 1e3);
}

TEST(BarrierStiffness, CharacteristicRuleCarriesTheForceAtHalfTheActivationDistance) {
  const double force = 0.035, dhat = 1e-3;
  const double kappa = characteristic_barrier_stiffness(force, dhat);
  const double d = kTargetGapFraction * dhat;
  EXPECT_NEAR(-kappa * 2.0 * d * barrier_first_derivative(d * d, dhat * dhat), force,
              1e-12 * force);
  // Units: scaling lengths by λ scales κ by 1/λ³ for the same force.
  EXPECT_NEAR(characteristic_barrier_stiffness(force, 1e-3 * dhat), 1e9 * kappa,
              1e-6 * 1e9 * kappa);
}

TEST(BarrierStiffness, IpcInitialValueBalancesGradientsWithinItsClamp) {
  Eigen::VectorXd barrier_gradient(4), elastic(4);
  barrier_gradient << 1.0, -2.0, 0.0, 0.5;
  elastic = -3.0 * barrier_gradient;
  EXPECT_NEAR(initial_barrier_stiffness(elastic, barrier_gradient, 0.1, 10.0), 3.0, 1e-14);
  EXPECT_EQ(initial_barrier_stiffness(elastic, barrier_gradient, 5.0, 10.0), 5.0);
  EXPECT_EQ(initial_barrier_stiffness(-elastic, barrier_gradient, 0.1, 10.0), 0.1);
  EXPECT_EQ(initial_barrier_stiffness(elastic, Eigen::VectorXd::Zero(4), 0.1, 10.0), 0.1);
  // Doubling only while tiny distances keep shrinking, capped.
  const double dhat = 1.0;
  EXPECT_EQ(update_barrier_stiffness(1.0, 10.0, 5e-3, 4e-3, dhat), 2.0);
  EXPECT_EQ(update_barrier_stiffness(1.0, 10.0, 4e-3, 5e-3, dhat), 1.0);
  EXPECT_EQ(update_barrier_stiffness(1.0, 10.0, 0.5, 0.4, dhat), 1.0);
  EXPECT_EQ(update_barrier_stiffness(8.0, 10.0, 5e-3, 4e-3, dhat), 10.0);
}

TEST(Mollifier, DerivativesMatchFiniteDifferencesAndItIsC1AtItsThreshold) {
  const double eps = 2.0;
  for (double x : {0.01, 0.5, 1.3, 1.99}) {
    const double h = 1e-6;
    EXPECT_NEAR(mollifier_first_derivative(x, eps),
                (mollifier(x + h, eps) - mollifier(x - h, eps)) / (2 * h), 1e-8);
    EXPECT_NEAR(
        mollifier_second_derivative(x, eps),
        (mollifier_first_derivative(x + h, eps) - mollifier_first_derivative(x - h, eps)) / (2 * h),
        1e-6);
  }
  EXPECT_EQ(mollifier(0.0, eps), 0.0);
  EXPECT_EQ(mollifier(eps, eps), 1.0);
  EXPECT_NEAR(mollifier(eps * (1 - 1e-9), eps), 1.0, 1e-15);
  EXPECT_NEAR(mollifier_first_derivative(eps * (1 - 1e-9), eps), 0.0, 1e-8);
  // As a function of the 12 DOFs (cross norm and mollifier).
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd x = testing::random_vector(12, 1.0, barrier_rng());
    const auto [a0, a1, b0, b1] = split4(x);
    const double cross = edge_edge_cross_squarednorm(a0, a1, b0, b1);
    const double threshold = 1.5 * cross + 1e-3;
    const auto f =
        of_stacked4([&](const auto&... v) { return edge_edge_mollifier(v..., threshold); });
    const auto g = of_stacked4<Eigen::VectorXd>(
        [&](const auto&... v) { return edge_edge_mollifier_gradient(v..., threshold); });
    EXPECT_LE(gradient_error(f, x, g(x), 1e-6), 1e-6);
    EXPECT_LE(hessian_error(g, x, edge_edge_mollifier_hessian(a0, a1, b0, b1, threshold), 1e-6),
              1e-6);
    const auto cg = of_stacked4<Eigen::VectorXd>(
        [](const auto&... v) { return edge_edge_cross_squarednorm_gradient(v...); });
    EXPECT_LE(hessian_error(cg, x, edge_edge_cross_squarednorm_hessian(a0, a1, b0, b1), 1e-6),
              1e-6);
  }
}

/// The barrier term of every constraint kind (unprojected) against finite differences,
/// including mollified edge–edge pairs at small angles down to where the parallel switch sits.
TEST(ConstraintBarrier, DerivativesMatchFiniteDifferencesForEveryKind) {
  const double dhat = 0.1, s_hat = dhat * dhat;
  int checked[4] = {0, 0, 0, 0};
  for (int trial = 0; trial < 400; ++trial) {
    ContactConstraint c;
    c.kind = static_cast<ContactKind>(trial % 4);
    c.vertices = {0, 1, 2, 3};
    c.multiplicity = 1 + trial % 3;
    // A unit-size stencil with its closest features at a random distance below d̂.
    Eigen::VectorXd x(12);
    x << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0;
    x += testing::random_vector(12, 0.1, barrier_rng());
    const double gap = dhat * std::uniform_real_distribution<double>(0.05, 0.95)(barrier_rng());
    if (c.kind == ContactKind::kEdgeEdge) {
      const bool near_parallel = trial % 8 == 3;
      const double angle =
          near_parallel
              ? std::pow(10.0, -std::uniform_real_distribution<double>(1.0, 3.0)(barrier_rng()))
              : 1.0;
      x << 0, 0, 0, 1, 0, 0, 0.2, -0.3 * std::sin(angle), gap, 0.2 + std::cos(angle),
          0.7 * std::sin(angle), gap;
      if (near_parallel) {
        // Projections cross mid-way, so the closest points stay interior under the steps.
        x.segment<3>(6) << 0.1, -0.4 * angle, gap;
        x.segment<3>(9) << 0.9, 0.4 * angle, gap;
      }
      c.mollifier_threshold = near_parallel ? 1e-3 : 0.0;
      if (!near_parallel &&
          edge_edge_distance_type(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6),
                                  x.segment<3>(9)) != EdgeEdgeDistanceType::kEA_EB) {
        continue;
      }
    } else if (c.kind == ContactKind::kFaceVertex) {
      x.segment<3>(0) = (x.segment<3>(3) + x.segment<3>(6) + x.segment<3>(9)) / 3.0;
      const Eigen::Vector3d n =
          (x.segment<3>(6) - x.segment<3>(3)).cross(x.segment<3>(9) - x.segment<3>(3)).normalized();
      x.segment<3>(0) += gap * n;
    } else if (c.kind == ContactKind::kEdgeVertex) {
      const Eigen::Vector3d e = x.segment<3>(6) - x.segment<3>(3);
      Eigen::Vector3d n = e.unitOrthogonal();
      x.segment<3>(0) = x.segment<3>(3) + 0.4 * e + gap * n;
    } else {
      x.segment<3>(0) = x.segment<3>(3) + gap * Eigen::Vector3d(0.6, 0.0, 0.8);
    }
    const int dofs = 3 * c.vertex_count();
    auto f = [&](const Eigen::VectorXd& y) {
      Eigen::VectorXd full = x;
      full.head(dofs) = y;
      return constraint_barrier(c, full, s_hat);
    };
    auto g = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
      Eigen::VectorXd full = x;
      full.head(dofs) = y;
      Vector12d grad;
      Matrix12d hess;
      constraint_barrier_derivatives(c, full, s_hat, false, grad, hess);
      return grad.head(dofs);
    };
    Vector12d grad;
    Matrix12d hess;
    constraint_barrier_derivatives(c, x, s_hat, false, grad, hess);
    const Eigen::VectorXd local = x.head(dofs);
    const double h = 1e-7;
    EXPECT_LE(gradient_error(f, local, grad.head(dofs), h), 1e-6)
        << "kind " << int(c.kind) << " trial " << trial;
    EXPECT_LE(hessian_error(g, local, hess.topLeftCorner(dofs, dofs), h), 1e-6)
        << "kind " << int(c.kind) << " trial " << trial;
    // Projection leaves a PSD matrix with the same gradient.
    Vector12d grad_p;
    Matrix12d hess_p;
    constraint_barrier_derivatives(c, x, s_hat, true, grad_p, hess_p);
    EXPECT_EQ(grad_p, grad);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Matrix12d>(hess_p).eigenvalues().minCoeff(),
              -1e-9 * hess_p.norm());
    ++checked[static_cast<int>(c.kind)];
  }
  for (int k = 0; k < 4; ++k) EXPECT_GE(checked[k], 50) << k;
}

TEST(ContactConstraints, ClosestFeaturesOfAPairBecomeTheirOwnConstraint) {
  using PT = PointTriangleDistanceType;
  const ContactConstraint to_edge = point_triangle_constraint(5, {1, 7, 3}, PT::kP_E2);
  EXPECT_EQ(to_edge.kind, ContactKind::kEdgeVertex);
  EXPECT_EQ(to_edge.vertices, (std::array<int, 4>{5, 1, 3, -1}));  // the edge t2–t0, sorted
  const ContactConstraint to_corner = point_triangle_constraint(5, {1, 7, 3}, PT::kP_T1);
  EXPECT_EQ(to_corner.kind, ContactKind::kVertexVertex);
  EXPECT_EQ(to_corner.vertices, (std::array<int, 4>{5, 7, -1, -1}));
  const ContactConstraint to_face = point_triangle_constraint(5, {1, 7, 3}, PT::kP_T);
  EXPECT_EQ(to_face.kind, ContactKind::kFaceVertex);
  EXPECT_EQ(to_face.vertices, (std::array<int, 4>{5, 1, 7, 3}));

  using EE = EdgeEdgeDistanceType;
  const ContactConstraint end_to_edge = edge_edge_constraint({4, 2}, {9, 6}, EE::kEA1_EB);
  EXPECT_EQ(end_to_edge.kind, ContactKind::kEdgeVertex);
  EXPECT_EQ(end_to_edge.vertices, (std::array<int, 4>{2, 6, 9, -1}));
  const ContactConstraint whole = edge_edge_constraint({4, 2}, {9, 6}, EE::kEA_EB);
  EXPECT_EQ(whole.kind, ContactKind::kEdgeEdge);
  EXPECT_EQ(whole.vertices, (std::array<int, 4>{4, 2, 9, 6}));
  EXPECT_EQ(whole.mollifier_threshold, 0.0);
}

TEST(ContactConstraints, IdenticalConstraintsMergeIntoOneCountedByItsMultiplicity) {
  // A point near the edge two triangles share, seen from both, and a point near a corner.
  using PT = PointTriangleDistanceType;
  const std::vector<ContactConstraint> merged =
      merge_duplicate_constraints({point_triangle_constraint(0, {1, 2, 3}, PT::kP_E0),
                                   point_triangle_constraint(0, {4, 2, 1}, PT::kP_E1),
                                   point_triangle_constraint(0, {1, 2, 3}, PT::kP_T0)});
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].kind, ContactKind::kVertexVertex);  // sorted by kind first
  EXPECT_EQ(merged[0].multiplicity, 1);
  EXPECT_EQ(merged[1].kind, ContactKind::kEdgeVertex);
  EXPECT_EQ(merged[1].vertices, (std::array<int, 4>{0, 1, 2, -1}));
  EXPECT_EQ(merged[1].multiplicity, 2);
}

}  // namespace
}  // namespace modalfold
