#include "core/contact/potentials/projected_barrier_hessian.h"

#include <gtest/gtest.h>

#include "core/contact/potentials/contact_constraints.h"
#include "core/energy/psd_projection.h"
#include "support/finite_difference.h"

namespace modalfold {
namespace {

/// d̂² of the tests: the random stencils below are within it.
constexpr double kSHat = 4.0;
/// Agreement of the closed form with the numerical projection, relative to the largest
/// entry: both are the same matrix up to rounding (a few hundred ulps after the products).
constexpr double kRelativeTolerance = 1e-9;

ContactConstraint constraint_of(ContactKind kind, int multiplicity) {
  ContactConstraint c;
  c.kind = kind;
  c.vertices = {0, 1, 2, 3};
  if (kind == ContactKind::kVertexVertex) c.vertices = {0, 1, -1, -1};
  if (kind == ContactKind::kEdgeVertex) c.vertices = {0, 1, 2, -1};
  c.multiplicity = multiplicity;
  return c;
}

/// The numerical reference: the exact Hessian, projected in the translation-free dimensions.
Matrix12d numerically_projected(const ContactConstraint& c, const Eigen::VectorXd& x) {
  Vector12d gradient;
  Matrix12d hessian;
  constraint_barrier_derivatives(c, x, kSHat, false, gradient, hessian);
  project_translation_invariant_to_psd(hessian, c.vertex_count());
  return 0.5 * (hessian + hessian.transpose());
}

TEST(ProjectedBarrierHessian, EqualsTheNumericalProjectionForEveryFixedTypeDistance) {
  auto& rng = testing::test_rng();
  int compared = 0;
  for (ContactKind kind : {ContactKind::kVertexVertex, ContactKind::kEdgeVertex,
                           ContactKind::kFaceVertex, ContactKind::kEdgeEdge}) {
    for (int trial = 0; trial < 50; ++trial) {
      const ContactConstraint c = constraint_of(kind, 1 + trial % 3);
      const Eigen::VectorXd x = testing::random_vector(12, 1.0, rng);
      if (!(constraint_barrier(c, x, kSHat) > 0.0)) continue;  // beyond d̂: no term
      Matrix12d unused;
      ASSERT_TRUE(projected_barrier_hessian(c, x, -1.0, 1.0, unused));  // not the fallback
      Vector12d gradient;
      Matrix12d closed_form;
      constraint_barrier_derivatives(c, x, kSHat, true, gradient, closed_form);
      const Matrix12d expected = numerically_projected(c, x);
      const double scale = expected.cwiseAbs().maxCoeff();
      ASSERT_GT(scale, 0.0);
      EXPECT_LE((closed_form - expected).cwiseAbs().maxCoeff(), kRelativeTolerance * scale)
          << "kind " << static_cast<int>(kind) << ", trial " << trial;
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);  // most random stencils of unit size are within d̂ = 2
}

TEST(ProjectedBarrierHessian, IsPositiveSemiDefiniteAndBlindToTranslations) {
  auto& rng = testing::test_rng();
  const ContactConstraint c = constraint_of(ContactKind::kEdgeEdge, 1);
  Eigen::VectorXd x = testing::random_vector(12, 0.5, rng);
  Matrix12d hessian;
  ASSERT_TRUE(projected_barrier_hessian(c, x, -3.0, 5.0, hessian));
  const Eigen::SelfAdjointEigenSolver<Matrix12d> eigen(hessian);
  EXPECT_GE(eigen.eigenvalues().minCoeff(), -1e-12 * eigen.eigenvalues().cwiseAbs().maxCoeff());
  Vector12d translation;
  for (int i = 0; i < 4; ++i) translation.segment<3>(3 * i) = Eigen::Vector3d(0.3, -1.0, 2.0);
  EXPECT_LE((hessian * translation).norm(), 1e-12 * hessian.norm() * translation.norm());
}

TEST(ProjectedBarrierHessian, LeavesDegenerateProblemsToTheNumericalProjection) {
  Eigen::VectorXd x(12);
  // Parallel lines: the closest points are not unique.
  x << 0, 0, 0, 1, 0, 0, 0, 0.1, 0, 1, 0.1, 0;
  Matrix12d hessian = Matrix12d::Identity();
  EXPECT_FALSE(
      projected_barrier_hessian(constraint_of(ContactKind::kEdgeEdge, 1), x, -1.0, 1.0, hessian));
  EXPECT_EQ(hessian, Matrix12d::Identity());
  // A mollified edge–edge term is not of fixed type.
  ContactConstraint mollified = constraint_of(ContactKind::kEdgeEdge, 1);
  mollified.mollifier_threshold = 1e-3;
  x << 0, 0, 0, 1, 0, 0, 0.5, -0.5, 0.1, 0.5, 0.5, 0.1;
  EXPECT_FALSE(projected_barrier_hessian(mollified, x, -1.0, 1.0, hessian));
}

}  // namespace
}  // namespace modalfold
