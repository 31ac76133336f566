#include "core/contact/certificates/relative_motion_tree.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <utility>

#include "contact_test_util.h"
#include "core/contact/potentials/self_contact_potential.h"
#include "support/contact_meshes.h"
#include "support/finite_difference.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

constexpr int kTreeCells = 8;
constexpr double kTreeSheetSize = 0.2;
constexpr double kTreeCellSize = kTreeSheetSize / kTreeCells;
/// Samples of a path in the brute-force check (distances at them bound the path's minimum
/// from above, so a pair seen within the distance at a sample truly comes within it).
constexpr int kTreePathSamples = 24;
constexpr size_t kUnlimited = size_t{1} << 40;

std::mt19937& tree_rng() {
  static std::mt19937 generator(90417u);
  return generator;
}

using testing::contact_mesh;

/// The square sheet rolled about the y axis through `turn` radians: past a half turn no
/// plane sees it as a height field, and near a full turn its two ends meet.
Eigen::VectorXd rolled(const TriangleMesh& square, double turn) {
  const double radius = kTreeSheetSize / turn;
  Eigen::VectorXd x(3 * square.vertex_count());
  for (int v = 0; v < square.vertex_count(); ++v) {
    const double angle = (square.vertices(v, 0) + 0.5 * kTreeSheetSize) / radius;
    x.segment<3>(3 * v) << radius * std::sin(angle), square.vertices(v, 1),
        radius * (1.0 - std::cos(angle));
  }
  return x;
}

/// The square sheet rolled by three quarters of a turn, and a tree referred to that state.
struct RolledSheet {
  RolledSheet() { tree.set_reference(mesh, reference); }
  TriangleMesh square =
      testing::square_mesh(kTreeCells, TriangulationPattern::kUniform, kTreeSheetSize);
  ContactMesh mesh = contact_mesh(square);
  Eigen::VectorXd reference = rolled(square, 1.5 * std::numbers::pi);
  RelativeMotionTree tree{mesh, flatten(square.vertices)};
};

using PairSet = std::set<std::pair<int, int>>;

PairSet point_triangle_set(const ContactCandidates& c) {
  PairSet out;
  for (const auto& p : c.point_triangle) out.insert({p.vertex, p.face});
  return out;
}
PairSet edge_edge_set(const ContactCandidates& c) {
  PairSet out;
  for (const auto& p : c.edge_edge) out.insert({p.edge0, p.edge1});
  return out;
}

/// Every pair sharing no vertex that is farther than `radius` at the reference and comes
/// within `distance` at a sample of x + t dx (or at x) is listed; returns how many such
/// pairs there were.
int expect_lists_every_closing_pair(const ContactMesh& mesh, const RelativeMotionTree& tree,
                                    const Eigen::VectorXd& reference, const Eigen::VectorXd& x,
                                    const Eigen::VectorXd* dx, double radius, double distance) {
  const auto listed = tree.pairs_beyond(mesh, x, dx, radius, distance, kUnlimited);
  EXPECT_TRUE(listed.has_value());
  if (!listed) return 0;
  const PairSet point_triangle = point_triangle_set(*listed);
  const PairSet edge_edge = edge_edge_set(*listed);
  std::vector<Eigen::VectorXd> samples;
  const int count = dx != nullptr ? kTreePathSamples : 0;
  for (int k = 0; k <= count; ++k)
    samples.push_back(dx != nullptr ? Eigen::VectorXd(x + (static_cast<double>(k) / count) * *dx)
                                    : x);
  auto closes = [&](const auto& pair) {
    if (squared_distance(mesh, reference, pair) <= radius * radius) return false;
    for (const Eigen::VectorXd& y : samples)
      if (squared_distance(mesh, y, pair) <= distance * distance) return true;
    return false;
  };
  int closing = 0;
  for (int v : mesh.points) {
    for (int f = 0; f < mesh.faces.rows(); ++f) {
      if (face_has_vertex(mesh, f, v) || !closes(PointTriangleCandidate{v, f})) continue;
      ++closing;
      EXPECT_TRUE(point_triangle.count({v, f})) << "point " << v << " face " << f;
    }
  }
  const int edges = static_cast<int>(mesh.edges.size());
  for (int a = 0; a < edges; ++a) {
    for (int b = a + 1; b < edges; ++b) {
      if (edges_share_vertex(mesh, a, b) || !closes(EdgeEdgeCandidate{a, b})) continue;
      ++closing;
      EXPECT_TRUE(edge_edge.count({a, b})) << "edges " << a << " " << b;
    }
  }
  return closing;
}

TEST(RelativeMotionTree, ListsEveryPairThatClosesInAndWasLeftOut) {
  const TriangleMesh square =
      testing::square_mesh(kTreeCells, TriangulationPattern::kUniform, kTreeSheetSize);
  const ContactMesh mesh = contact_mesh(square);
  RelativeMotionTree tree(mesh, flatten(square.vertices));
  ASSERT_TRUE(tree.available());
  const double radius = 0.2 * kTreeCellSize, distance = 0.1 * kTreeCellSize;
  int closing = 0;
  for (int trial = 0; trial < 6; ++trial) {
    // Rolled past a half turn, then rolled on until the ends meet or pass, with noise.
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Eigen::VectorXd reference =
        rolled(square, std::numbers::pi * (1.2 + 0.5 * u(tree_rng())));
    tree.set_reference(mesh, reference);
    const Eigen::VectorXd target =
        rolled(square, std::numbers::pi * (1.9 + 0.2 * u(tree_rng()))) +
        testing::random_vector(reference.size(), 0.05 * kTreeCellSize, tree_rng());
    const Eigen::VectorXd start =
        reference + testing::random_vector(reference.size(), 0.05 * kTreeCellSize, tree_rng());
    const Eigen::VectorXd dx = target - start;
    closing += expect_lists_every_closing_pair(mesh, tree, reference, start, &dx, radius, distance);
    closing +=
        expect_lists_every_closing_pair(mesh, tree, reference, target, nullptr, radius, distance);
  }
  // The ends did meet: the check had pairs to find.
  EXPECT_GT(closing, 0);

  // Neighbours that start just beyond the radius and close in by a relative displacement
  // just above the slack radius − distance: every vertex jittered on its own (the reference
  // too, which spreads the neighbours' distances across each radius tried).
  int closing_near = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const double near_radius = (0.3 + 0.05 * trial) * kTreeCellSize,
                 near_distance = 0.5 * near_radius;
    const Eigen::VectorXd reference =
        rolled(square, 1.5 * std::numbers::pi) +
        testing::random_vector(3 * square.vertex_count(), 0.2 * kTreeCellSize, tree_rng());
    tree.set_reference(mesh, reference);
    const Eigen::VectorXd start =
        reference + testing::random_vector(reference.size(), 0.2 * kTreeCellSize, tree_rng());
    const Eigen::VectorXd dx =
        testing::random_vector(reference.size(), 0.3 * kTreeCellSize, tree_rng());
    closing_near += expect_lists_every_closing_pair(mesh, tree, reference, start, &dx, near_radius,
                                                    near_distance);
    closing_near += expect_lists_every_closing_pair(mesh, tree, reference, start, nullptr,
                                                    near_radius, near_distance);
  }
  EXPECT_GT(closing_near, 0);
}

TEST(RelativeMotionTree, ListsAPairThatClosesByJustMoreThanTheSlack) {
  // A triangle and, above it, a triangle whose lowest vertex starts just beyond the radius
  // over the first one's interior, then moves straight down by a little more than the slack
  // radius − distance: it ends within the distance. By a little less it would not.
  const double radius = 0.3, distance = 0.1, start_height = radius + 0.01;
  TriangleMesh pair;
  pair.vertices.resize(6, 3);
  pair.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0,  //
      0.2, 0.2, start_height, 0.2, 0.2, start_height + 1.0, 1.2, 0.2, start_height + 1.0;
  pair.faces.resize(2, 3);
  pair.faces << 0, 1, 2, 3, 4, 5;
  const ContactMesh mesh = contact_mesh(pair);
  const Eigen::VectorXd reference = flatten(pair.vertices);
  RelativeMotionTree tree(mesh, reference);
  tree.set_reference(mesh, reference);
  for (const double drop : {radius - distance + 0.015, radius - distance - 0.015}) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(reference.size());
    for (int v = 3; v < 6; ++v) dx[3 * v + 2] = -drop;
    const Eigen::VectorXd end = reference + dx;
    const int closing =
        expect_lists_every_closing_pair(mesh, tree, reference, reference, &dx, radius, distance) +
        expect_lists_every_closing_pair(mesh, tree, reference, end, nullptr, radius, distance);
    const auto listed = tree.pairs_beyond(mesh, end, nullptr, radius, distance, kUnlimited);
    ASSERT_TRUE(listed.has_value());
    if (drop > radius - distance) {
      EXPECT_GT(closing, 0);
    } else {
      EXPECT_EQ(closing, 0);
      EXPECT_EQ(listed->size(), 0u);  // nothing moved by the slack: the tree drops all
    }
  }
}

TEST(RelativeMotionTree, ARigidMotionLeavesNothingAndCostsOneVisit) {
  RolledSheet rolled_sheet;
  const auto& [square, mesh, reference, tree] = rolled_sheet;
  // A turn by 40° and a translation far larger than the sheet, at once and as a path.
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(40.0 * std::numbers::pi / 180.0,
                                                 Eigen::Vector3d(1.0, 2.0, 3.0).normalized())
                                   .toRotationMatrix();
  Eigen::VectorXd moved = reference;
  for (int v = 0; v < square.vertex_count(); ++v)
    moved.segment<3>(3 * v) = turn * reference.segment<3>(3 * v) + Eigen::Vector3d(3.0, -2.0, 5.0);
  const auto none =
      tree.pairs_beyond(mesh, moved, nullptr, 0.2 * kTreeCellSize, 0.1 * kTreeCellSize, 1);
  ASSERT_TRUE(none.has_value());
  EXPECT_EQ(none->size(), 0u);
  const Eigen::VectorXd shift = Eigen::Vector3d(0.5, 0.0, 0.0).replicate(square.vertex_count(), 1);
  const auto along =
      tree.pairs_beyond(mesh, moved, &shift, 0.2 * kTreeCellSize, 0.1 * kTreeCellSize, 1);
  ASSERT_TRUE(along.has_value());
  EXPECT_EQ(along->size(), 0u);
}

TEST(RelativeMotionTree, ASmoothBendBeyondTheUniformBoundCostsLittle) {
  RolledSheet rolled_sheet;
  const auto& [square, mesh, reference, tree] = rolled_sheet;
  // Rolled on by 4%: the far end moves by more than the uniform bound allows (2 max |u − c|
  // above radius − distance for the best common translation c, the centre of the
  // displacements' box), neighbours nearly together.
  const double radius = 0.5 * kTreeCellSize, distance = 0.2 * kTreeCellSize;
  const Eigen::VectorXd bent = rolled(square, 1.56 * std::numbers::pi);
  Eigen::Matrix3Xd displacement(3, square.vertex_count());
  for (int v = 0; v < square.vertex_count(); ++v)
    displacement.col(v) = bent.segment<3>(3 * v) - reference.segment<3>(3 * v);
  const Eigen::Vector3d centre =
      0.5 * (displacement.rowwise().minCoeff() + displacement.rowwise().maxCoeff());
  ASSERT_GT(2.0 * (displacement.colwise() - centre).colwise().norm().maxCoeff(), radius - distance);
  const size_t primitives =
      mesh.points.size() + mesh.edges.size() + static_cast<size_t>(mesh.faces.rows());
  const auto few = tree.pairs_beyond(mesh, bent, nullptr, radius, distance, primitives);
  ASSERT_TRUE(few.has_value());
  EXPECT_EQ(few->size(), 0u);
}

TEST(RelativeMotionTree, GivesUpBeyondItsBudgetOnARoughMotion) {
  RolledSheet rolled_sheet;
  const auto& [square, mesh, reference, tree] = rolled_sheet;
  // Every vertex on its own: neighbours' relative displacement reaches the slack everywhere.
  const Eigen::VectorXd rough =
      reference + testing::random_vector(reference.size(), 0.5 * kTreeCellSize, tree_rng());
  EXPECT_FALSE(
      tree.pairs_beyond(mesh, rough, nullptr, 0.2 * kTreeCellSize, 0.1 * kTreeCellSize, 1000)
          .has_value());
  const auto all =
      tree.pairs_beyond(mesh, rough, nullptr, 0.2 * kTreeCellSize, 0.1 * kTreeCellSize, kUnlimited);
  ASSERT_TRUE(all.has_value());
  EXPECT_GT(all->size(), 0u);
  // The same question twice, the same answer in the same order.
  const auto again =
      tree.pairs_beyond(mesh, rough, nullptr, 0.2 * kTreeCellSize, 0.1 * kTreeCellSize, kUnlimited);
  ASSERT_EQ(again->point_triangle.size(), all->point_triangle.size());
  for (size_t i = 0; i < all->point_triangle.size(); ++i) {
    EXPECT_EQ(again->point_triangle[i].vertex, all->point_triangle[i].vertex);
    EXPECT_EQ(again->point_triangle[i].face, all->point_triangle[i].face);
  }
  EXPECT_EQ(edge_edge_set(*again), edge_edge_set(*all));
}

struct RollDrive {
  std::vector<Eigen::VectorXd> states;
  std::vector<double> steps;
  int searches = 0;
  bool ever_active = false;
};

/// The sheet rolled past a half turn (no plane sees it as a height field), rolled on a
/// little while it turns as a whole by 2° per step, in steps bounded by max_step with an
/// update after each (as Newton iterations do). Nothing comes near, but the turn moves the
/// far side by more than the lists' margin every few steps.
RollDrive roll_on(const Sheet& sheet, const TriangleMesh& square, bool certificates) {
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kAuto, 0.0});
  contact.set_far_certificate(certificates);
  constexpr int kSteps = 40;
  auto state = [&](int k) {
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(2.0 * k * std::numbers::pi / 180.0,
                                                   Eigen::Vector3d(1.0, 1.0, 0.0).normalized())
                                     .toRotationMatrix();
    Eigen::VectorXd y = rolled(square, (1.2 + 0.1 * k / kSteps) * std::numbers::pi);
    for (int v = 0; v < square.vertex_count(); ++v)
      y.segment<3>(3 * v) = turn * y.segment<3>(3 * v);
    return y;
  };
  RollDrive out;
  Eigen::VectorXd x = state(0);
  contact.update(x);
  for (int k = 1; k <= kSteps; ++k) {
    const Eigen::VectorXd dx = state(k) - x;
    const double t = contact.max_step(x, dx);
    out.steps.push_back(t);
    x += t * dx;
    out.states.push_back(x);
    out.ever_active = contact.update(x) || out.ever_active;
  }
  out.searches = contact.broad_phase().searches();
  return out;
}

TEST(RelativeMotionTree, SparesTheSearchesOfASmoothRollAndChangesNoStep) {
  const TriangleMesh square =
      testing::square_mesh(kTreeCells, TriangulationPattern::kUniform, kTreeSheetSize);
  const Sheet sheet = testing::make_sheet(square);
  const RollDrive kept = roll_on(sheet, square, true);
  const RollDrive reference = roll_on(sheet, square, false);
  EXPECT_FALSE(kept.ever_active);
  EXPECT_FALSE(reference.ever_active);
  testing::expect_same_path(kept, reference);
  // The reference searched at every other step; the tree kept the first lists.
  EXPECT_GT(reference.searches, 10);
  EXPECT_LE(kept.searches, 2);
}

TEST(RelativeMotionTree, IsUnavailableWhenAnEdgeLiesOnNoFace) {
  const TriangleMesh square =
      testing::square_mesh(2, TriangulationPattern::kUniform, kTreeSheetSize);
  ContactMesh mesh = contact_mesh(square);
  mesh.edges.push_back({0, square.vertex_count() - 1});
  const RelativeMotionTree tree(mesh, flatten(square.vertices));
  EXPECT_FALSE(tree.available());
  EXPECT_FALSE(
      tree.pairs_beyond(mesh, flatten(square.vertices), nullptr, 1.0, 0.5, kUnlimited).has_value());
}

}  // namespace
}  // namespace modalfold
