#include "core/contact/broad_phase/broad_phase.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <set>

#include "contact_test_util.h"
#include "core/contact/distance/edge_edge_distance.h"
#include "core/contact/distance/point_triangle_distance.h"
#include "support/contact_meshes.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

std::mt19937& broad_phase_rng() {
  static std::mt19937 generator(5150u);
  return generator;
}

using testing::contact_mesh;

/// A crumpled sheet: a square mesh squeezed to a fifth of its width with random noise, so
/// that many non-adjacent primitives are close.
Eigen::VectorXd crumpled(const TriangleMesh& mesh, double noise) {
  Eigen::VectorXd x = flatten(mesh.vertices);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    x[3 * v] *= 0.2;
    x[3 * v + 2] = 0.02 * std::sin(40.0 * x[3 * v + 1]);
  }
  return x + testing::random_vector(x.size(), noise, broad_phase_rng());
}

bool shares_vertex(const std::array<int, 2>& a, const std::array<int, 2>& b) {
  return a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1];
}

/// Every non-adjacent pair within `distance` at x, by brute force.
void brute_pairs(const ContactMesh& mesh, const Eigen::VectorXd& x, double distance,
                 std::set<std::pair<int, int>>& pt, std::set<std::pair<int, int>>& ee) {
  auto p = [&](int v) -> Eigen::Vector3d { return x.segment<3>(3 * v); };
  for (int v = 0; v < mesh.vertex_count; ++v)
    for (int f = 0; f < mesh.faces.rows(); ++f) {
      if (mesh.faces(f, 0) == v || mesh.faces(f, 1) == v || mesh.faces(f, 2) == v) continue;
      if (point_triangle_distance(p(v), p(mesh.faces(f, 0)), p(mesh.faces(f, 1)),
                                  p(mesh.faces(f, 2))) <= distance * distance) {
        pt.insert({v, f});
      }
    }
  for (size_t a = 0; a < mesh.edges.size(); ++a)
    for (size_t b = a + 1; b < mesh.edges.size(); ++b) {
      if (shares_vertex(mesh.edges[a], mesh.edges[b])) continue;
      const auto& ea = mesh.edges[a];
      const auto& eb = mesh.edges[b];
      if (edge_edge_distance(p(ea[0]), p(ea[1]), p(eb[0]), p(eb[1])) <= distance * distance) {
        ee.insert({static_cast<int>(a), static_cast<int>(b)});
      }
    }
}

void expect_covers(const ContactCandidates& candidates, const std::set<std::pair<int, int>>& pt,
                   const std::set<std::pair<int, int>>& ee) {
  std::set<std::pair<int, int>> have_pt, have_ee;
  for (const auto& c : candidates.point_triangle)
    EXPECT_TRUE(have_pt.insert({c.vertex, c.face}).second);
  for (const auto& c : candidates.edge_edge) {
    EXPECT_LT(c.edge0, c.edge1);
    EXPECT_TRUE(have_ee.insert({c.edge0, c.edge1}).second);
  }
  for (const auto& q : pt)
    EXPECT_TRUE(have_pt.count(q)) << "point " << q.first << " face " << q.second;
  for (const auto& q : ee) EXPECT_TRUE(have_ee.count(q)) << "edges " << q.first << " " << q.second;
}

TEST(BroadPhase, BoxCandidatesContainEveryCloseNonAdjacentPairOnce) {
  const TriangleMesh mesh = testing::square_mesh(8);
  const ContactMesh cm = contact_mesh(mesh);
  const Eigen::VectorXd x = crumpled(mesh, 2e-3);
  const double distance = 0.01;
  std::set<std::pair<int, int>> pt, ee;
  brute_pairs(cm, x, distance, pt, ee);
  ASSERT_GT(pt.size() + ee.size(), 50u);  // the scene is really crowded
  const ContactCandidates candidates = box_candidates(cm, x, distance);
  expect_covers(candidates, pt, ee);
  for (const auto& c : candidates.edge_edge)
    EXPECT_FALSE(shares_vertex(cm.edges[c.edge0], cm.edges[c.edge1]));
  for (const auto& c : candidates.point_triangle) {
    for (int k = 0; k < 3; ++k) EXPECT_NE(cm.faces(c.face, k), c.vertex);
  }
}

/// The crowded scene of the kept-list tests: the 8x8 square crumpled, its contact mesh, and
/// a broad phase's reach and margin.
struct CrumpledScene {
  TriangleMesh mesh = testing::square_mesh(8);
  ContactMesh cm = contact_mesh(mesh);
  Eigen::VectorXd x = crumpled(mesh, 2e-3);
  double reach = 0.004;
  double margin = 0.004;

  /// A broad phase over the scene with its lists built at x.
  ContactBroadPhase built_broad_phase() const {
    ContactBroadPhase broad(cm, reach, margin);
    broad.update(x);
    return broad;
  }
};

TEST(BroadPhase, KeptListsCoverSmallMotionsAndRebuildAfterLargeOnes) {
  const CrumpledScene scene;
  const ContactMesh& cm = scene.cm;
  const double reach = scene.reach, margin = scene.margin;
  ContactBroadPhase broad(cm, reach, margin);
  const Eigen::VectorXd& x = scene.x;
  EXPECT_TRUE(broad.update(x));
  // Each vertex moves less than margin / 2: no rebuild, still every pair within reach.
  Eigen::VectorXd y = x;
  for (int v = 0; v < cm.vertex_count; ++v) {
    y.segment<3>(3 * v) +=
        testing::random_vector(3, 1.0, broad_phase_rng()).normalized() * 0.45 * margin;
  }
  EXPECT_FALSE(broad.update(y));
  EXPECT_TRUE(broad.covers(y, reach));
  std::set<std::pair<int, int>> pt, ee;
  brute_pairs(cm, y, reach, pt, ee);
  ASSERT_FALSE(pt.empty());
  expect_covers(broad.candidates(), pt, ee);
  // A larger motion rebuilds.
  y.array() += 0.0;
  y.segment<3>(0) += Eigen::Vector3d(0.01, 0, 0);
  EXPECT_TRUE(broad.update(y));
  EXPECT_EQ(broad.builds(), 2);
}

TEST(BroadPhase, KeptListsAreExactlyThePairsWithinTheRadiusAndGiveTheClearance) {
  // keep_within skips the exact distance of pairs whose bounding spheres are too far apart:
  // the kept lists must still be exactly brute force's, and the clearance its minimum.
  const CrumpledScene scene;
  const ContactMesh& cm = scene.cm;
  const Eigen::VectorXd& x = scene.x;
  ContactBroadPhase broad(cm, scene.reach, scene.margin);
  ASSERT_TRUE(broad.update(x));
  const double radius = scene.reach + scene.margin;
  std::set<std::pair<int, int>> pt, ee;
  brute_pairs(cm, x, radius, pt, ee);
  ASSERT_GT(pt.size() + ee.size(), 20u);
  std::set<std::pair<int, int>> have_pt, have_ee;
  for (const auto& c : broad.candidates().point_triangle) have_pt.insert({c.vertex, c.face});
  for (const auto& c : broad.candidates().edge_edge) have_ee.insert({c.edge0, c.edge1});
  EXPECT_EQ(have_pt, pt);
  EXPECT_EQ(have_ee, ee);
  auto p = [&](int v) -> Eigen::Vector3d { return x.segment<3>(3 * v); };
  double closest2 = radius * radius;
  for (const auto& [v, f] : pt) {
    closest2 = std::min(closest2, point_triangle_distance(p(v), p(cm.faces(f, 0)),
                                                          p(cm.faces(f, 1)), p(cm.faces(f, 2))));
  }
  for (const auto& [a, b] : ee) {
    closest2 = std::min(closest2, edge_edge_distance(p(cm.edges[a][0]), p(cm.edges[a][1]),
                                                     p(cm.edges[b][0]), p(cm.edges[b][1])));
  }
  EXPECT_DOUBLE_EQ(broad.clearance(), std::sqrt(closest2));
}

TEST(BroadPhase, SweptCandidatesContainEveryPairThatComesCloseOnThePath) {
  const CrumpledScene scene;
  const ContactMesh& cm = scene.cm;
  const Eigen::VectorXd& x = scene.x;
  ContactBroadPhase broad = scene.built_broad_phase();
  for (double size : {1e-4, 3e-2}) {  // reuses the kept lists, then needs a swept search
    const Eigen::VectorXd dx = testing::random_vector(x.size(), size, broad_phase_rng());
    const double xi = 0.004;
    ContactCandidates storage;
    const ContactCandidates& swept = broad.swept_candidates(x, dx, xi, xi, storage);
    EXPECT_EQ(&swept == &broad.candidates(), size < 1e-3);
    std::set<std::pair<int, int>> pt, ee;
    for (int k = 0; k <= 20; ++k) brute_pairs(cm, x + (k / 20.0) * dx, xi, pt, ee);
    ASSERT_FALSE(pt.empty() && ee.empty());
    expect_covers(swept, pt, ee);
  }
}

TEST(BroadPhase, LongCoherentStepsAreComparedByTheirRelativeMotion) {
  // A crowded sheet carried 20 edge lengths by a rigid rotation and translation with small
  // relative noise: the tree search still finds every pair that comes close on the path, and
  // far fewer candidates than boxes swept in absolute terms would give.
  const CrumpledScene scene;
  const ContactMesh& cm = scene.cm;
  const Eigen::VectorXd& x = scene.x;
  ContactBroadPhase broad = scene.built_broad_phase();
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::VectorXd dx(x.size());
  for (int v = 0; v < cm.vertex_count; ++v) {
    dx.segment<3>(3 * v) =
        (R - Eigen::Matrix3d::Identity()) * x.segment<3>(3 * v) + Eigen::Vector3d(0.3, -0.2, 0.1);
  }
  dx += testing::random_vector(x.size(), 1e-3, broad_phase_rng());
  const double xi = 0.004;
  ContactCandidates storage;
  const ContactCandidates& swept = broad.swept_candidates(x, dx, xi, xi, storage);
  std::set<std::pair<int, int>> pt, ee;
  for (int k = 0; k <= 40; ++k) brute_pairs(cm, x + (k / 40.0) * dx, xi, pt, ee);
  ASSERT_FALSE(pt.empty() && ee.empty());
  expect_covers(swept, pt, ee);
  const ContactCandidates absolute = swept_box_candidates(cm, x, dx, xi);
  EXPECT_LT(2 * swept.size(), absolute.size());
}

TEST(BroadPhase, OverlappingBoxesMatchBruteForce) {
  std::vector<Aabb> a(300), b(200);
  auto random_box = [&](double size) {
    const Eigen::Vector3d c = testing::random_vector(3, 1.0, broad_phase_rng());
    const Eigen::Vector3d e = (testing::random_vector(3, size, broad_phase_rng())).cwiseAbs();
    return Aabb{c - e, c + e};
  };
  for (auto& box : a) box = random_box(0.1);
  for (auto& box : b) box = random_box(0.3);
  std::set<std::pair<int, int>> brute;
  for (int i = 0; i < 300; ++i)
    for (int j = 0; j < 200; ++j)
      if (a[i].overlaps(b[j])) brute.insert({i, j});
  const auto pairs = overlapping_boxes(a, b);
  EXPECT_TRUE((std::set<std::pair<int, int>>(pairs.begin(), pairs.end()) == brute));
  EXPECT_EQ(pairs.size(), brute.size());
  std::set<std::pair<int, int>> self_brute;
  for (int i = 0; i < 300; ++i)
    for (int j = i + 1; j < 300; ++j)
      if (a[i].overlaps(a[j])) self_brute.insert({i, j});
  const auto self = overlapping_boxes(a);
  EXPECT_TRUE((std::set<std::pair<int, int>>(self.begin(), self.end()) == self_brute));
  EXPECT_EQ(self.size(), self_brute.size());
}

TEST(BroadPhase, FlatSheetHasNoCandidatesWithinTheContactReach) {
  // With reach + margin = 0.4 h, a flat regular sheet has no pair that close: the kept lists
  // are empty and cost nothing per update.
  const TriangleMesh mesh = testing::square_mesh(40);
  const ContactMesh cm = contact_mesh(mesh);
  const double h = 0.2 / 40;
  ContactBroadPhase broad(cm, 0.2 * h, 0.2 * h);
  broad.update(flatten(mesh.vertices));
  EXPECT_EQ(broad.candidates().size(), 0u);
}

}  // namespace
}  // namespace modalfold
