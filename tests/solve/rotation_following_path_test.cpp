#include "core/solve/rotation_following_path.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "core/model/dof_map.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

/// A curved state of the square: its reference bent into part of a cylinder, so that faces
/// are not coplanar and the path's per-face frames differ.
Eigen::VectorXd curved_square(const TriangleMesh& mesh) {
  constexpr double kRadius = 0.3;  // [m], about the square's side: a strong bend
  Eigen::VectorXd x(3 * mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const double s = mesh.vertices(v, 0) / kRadius;
    x.segment<3>(3 * v) << kRadius * std::sin(s), mesh.vertices(v, 1), kRadius * (1 - std::cos(s));
  }
  return x;
}

/// p = ω × (x − centre): an infinitesimal rigid rotation of the whole state.
Eigen::VectorXd rotation_field(const Eigen::VectorXd& x, const Eigen::Vector3d& omega) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (Eigen::Index v = 0; v < x.size() / 3; ++v) centre += x.segment<3>(3 * v);
  centre /= static_cast<double>(x.size() / 3);
  Eigen::VectorXd p(x.size());
  for (Eigen::Index v = 0; v < x.size() / 3; ++v)
    p.segment<3>(3 * v) = omega.cross(x.segment<3>(3 * v) - centre);
  return p;
}

double largest_edge_strain(const TriangleMesh& mesh, const Eigen::VectorXd& from,
                           const Eigen::VectorXd& to) {
  double largest = 0.0;
  for (int f = 0; f < mesh.face_count(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int i = mesh.faces(f, c), j = mesh.faces(f, (c + 1) % 3);
      const double before = (from.segment<3>(3 * j) - from.segment<3>(3 * i)).norm();
      const double after = (to.segment<3>(3 * j) - to.segment<3>(3 * i)).norm();
      largest = std::max(largest, std::abs(after / before - 1.0));
    }
  }
  return largest;
}

TEST(RotationFollowingPath, TakesAFiniteRigidRotationWithoutStretchingAnyEdge) {
  const TriangleMesh mesh = testing::square_mesh(6);
  const DofMap dofs = DofMap::all_free(3 * mesh.vertex_count());
  const RotationFollowingPath path(mesh, dofs);
  ASSERT_TRUE(path.usable());
  const Eigen::VectorXd x = curved_square(mesh);
  const Eigen::Vector3d omega(0.6, -0.5, 0.4);  // |ω| ≈ 0.88 rad at α = 1
  const Eigen::VectorXd p = rotation_field(x, omega);
  Eigen::VectorXd rotated;
  path.positions(x, p, 1.0, rotated);
  EXPECT_LT(largest_edge_strain(mesh, x, rotated), 1e-9);
  // The straight step stretches the same edges by about |ω|²/2: the test can tell.
  EXPECT_GT(largest_edge_strain(mesh, x, x + p), 0.2);
  // And the state is turned by exp([ω]×): each edge becomes R·edge.
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
  const Eigen::Vector3d edge = x.segment<3>(3) - x.segment<3>(0);
  const Eigen::Vector3d turned = rotated.segment<3>(3) - rotated.segment<3>(0);
  EXPECT_LT((turned - rotation * edge).norm(), 1e-9 * edge.norm());
}

TEST(RotationFollowingPath, AgreesWithTheStraightStepToFirstOrder) {
  const TriangleMesh mesh = testing::square_mesh(6);
  const DofMap dofs = DofMap::all_free(3 * mesh.vertex_count());
  const RotationFollowingPath path(mesh, dofs);
  const Eigen::VectorXd x = curved_square(mesh);
  // A step with rotation and stretch in it: a smooth field, not a rigid motion.
  Eigen::VectorXd p(x.size());
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const double a = mesh.vertices(v, 0), b = mesh.vertices(v, 1);
    p.segment<3>(3 * v) << 0.3 * a * b, 0.2 * a * a, std::sin(4.0 * a) * std::cos(3.0 * b);
  }
  auto departure = [&](double alpha) {
    Eigen::VectorXd y;
    path.positions(x, p, alpha, y);
    return (y - (x + alpha * p)).norm();
  };
  // The departure from the straight path is second order: a quarter at half the step.
  const double ratio = departure(1e-2) / departure(5e-3);
  EXPECT_NEAR(ratio, 4.0, 0.2);
  EXPECT_GT(departure(1e-2), 0.0);
}

TEST(RotationFollowingPath, AStepReusedAcrossTrialsGivesTheOneOffPositionsExactly) {
  // A line search builds the step once and asks several α in any order; each answer must be
  // the one-off positions' to the bit, whatever was asked before and wherever x and p went.
  const TriangleMesh mesh = testing::square_mesh(5);
  const DofMap dofs = DofMap::with_fixed(3 * mesh.vertex_count(), {0, 1, 2, 3 * 4 + 2});
  const RotationFollowingPath path(mesh, dofs);
  ASSERT_TRUE(path.usable());
  Eigen::VectorXd x = curved_square(mesh);
  Eigen::VectorXd p = rotation_field(x, Eigen::Vector3d(0.2, 0.9, -0.3));
  for (int v = 0; v < mesh.vertex_count(); ++v) p[3 * v] += 0.05 * mesh.vertices(v, 1);
  p.head<3>().setZero();
  p[3 * 4 + 2] = 0.0;
  const std::vector<double> alphas = {1.0, 0.5, 2.0, 1e-3, 0.0, 0.25, 1.0};
  std::vector<Eigen::VectorXd> one_off(alphas.size());
  for (std::size_t k = 0; k < alphas.size(); ++k) path.positions(x, p, alphas[k], one_off[k]);
  const RotationFollowingPath::Step step = path.along(x, p);
  x.setZero();  // the step holds its own copies
  p.setZero();
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    Eigen::VectorXd y;
    step.positions(alphas[k], y);
    EXPECT_TRUE(y == one_off[k]) << "alpha " << alphas[k];
  }
  EXPECT_GT((one_off[0] - one_off[1]).norm(), 0.0);
}

TEST(RotationFollowingPath, HoldsEveryFixedDofWhereItIs) {
  const TriangleMesh mesh = testing::square_mesh(4);
  const std::vector<int> fixed = {0, 1, 2, 5, 3 * 7 + 2, 3 * 12};
  const DofMap dofs = DofMap::with_fixed(3 * mesh.vertex_count(), fixed);
  const RotationFollowingPath path(mesh, dofs);
  ASSERT_TRUE(path.usable());
  const Eigen::VectorXd x = curved_square(mesh);
  Eigen::VectorXd p = rotation_field(x, Eigen::Vector3d(0.0, 0.7, 0.0));
  for (int d : fixed) p[d] = 0.0;
  Eigen::VectorXd y;
  path.positions(x, p, 1.0, y);
  for (int d : fixed) EXPECT_EQ(y[d], x[d]) << "DOF " << d;
  EXPECT_GT((y - x).norm(), 0.1 * p.norm());
}

TEST(RotationFollowingPath, IsNotUsedWhereDofsAreIdentified) {
  const TriangleMesh mesh = testing::square_mesh(2);
  std::vector<int> representative(3 * mesh.vertex_count());
  for (int d = 0; d < static_cast<int>(representative.size()); ++d) representative[d] = d;
  representative[3] = 0;  // vertex 1's x moves with vertex 0's (a periodic seam's form)
  const RotationFollowingPath path(mesh, DofMap::identified(representative, {}));
  EXPECT_FALSE(path.usable());
}

}  // namespace
}  // namespace modalfold
