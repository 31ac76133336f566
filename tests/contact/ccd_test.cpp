#include "core/contact/ccd/ccd.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "contact_test_util.h"
#include "core/contact/distance/edge_edge_distance.h"
#include "core/contact/distance/point_triangle_distance.h"
#include "core/contact/distance/triangle_intersection.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::random_vector;

std::mt19937& rng() {
  static std::mt19937 generator(99173u);
  return generator;
}
double uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng());
}
Eigen::Vector3d random3(double scale) { return random_vector(3, scale, rng()); }

struct Moving {
  std::array<Eigen::Vector3d, 4> x, dx;
  Eigen::Vector3d at(int i, double t) const { return x[i] + t * dx[i]; }
};

double pt_distance_at(const Moving& m, double t) {
  return std::sqrt(point_triangle_distance(m.at(0, t), m.at(1, t), m.at(2, t), m.at(3, t)));
}
double ee_distance_at(const Moving& m, double t) {
  return std::sqrt(edge_edge_distance(m.at(0, t), m.at(1, t), m.at(2, t), m.at(3, t)));
}
double pt_ccd(const Moving& m, double xi = 0.0) {
  return point_triangle_ccd(m.x[0], m.x[1], m.x[2], m.x[3], m.dx[0], m.dx[1], m.dx[2], m.dx[3], xi);
}
double ee_ccd(const Moving& m, double xi = 0.0) {
  return edge_edge_ccd(m.x[0], m.x[1], m.x[2], m.x[3], m.dx[0], m.dx[1], m.dx[2], m.dx[3], xi);
}

/// A point that passes through a moving triangle at time `crossing`.
Moving crossing_point_triangle(double crossing) {
  Moving m;
  for (int i = 1; i < 4; ++i) {
    m.x[i] = random3(1.0);
    m.dx[i] = random3(uniform(0.0, 2.0));
  }
  double u = uniform(0.05, 0.9), v = uniform(0.05, 0.9);
  if (u + v > 0.95) u *= 0.5, v *= 0.5;
  const Eigen::Vector3d hit =
      (1 - u - v) * m.at(1, crossing) + u * m.at(2, crossing) + v * m.at(3, crossing);
  m.dx[0] = random3(3.0);
  m.x[0] = hit - crossing * m.dx[0];
  return m;
}

/// Two edges that meet at interior points at time `crossing`.
Moving crossing_edges(double crossing) {
  Moving m;
  m.x[0] = random3(1.0), m.x[1] = random3(1.0), m.x[2] = random3(1.0);
  for (int i = 0; i < 4; ++i) m.dx[i] = random3(uniform(0.0, 2.0));
  const double s = uniform(0.05, 0.95), u = uniform(0.05, 0.95);
  const Eigen::Vector3d hit = (1 - s) * m.at(0, crossing) + s * m.at(1, crossing);
  // eb(u) at the crossing equals hit: eb1(t*) = (hit − (1 − u) eb0(t*)) / u.
  const Eigen::Vector3d eb1 = (hit - (1 - u) * m.at(2, crossing)) / u;
  m.x[3] = eb1 - crossing * m.dx[3];
  return m;
}

TEST(AdditiveCcd, NeverLetsACrossingPointTriangleStepThrough) {
  for (int trial = 0; trial < 500; ++trial) {
    const double crossing = uniform(0.05, 0.95);
    const Moving m = crossing_point_triangle(crossing);
    if (pt_distance_at(m, 0.0) < 1e-3) continue;  // starts (almost) in contact
    const double toi = pt_ccd(m);
    EXPECT_LT(toi, crossing) << trial;
    EXPECT_GE(toi, 0.0);
    // Everything up to the returned time is separated.
    for (int k = 0; k <= 50; ++k) EXPECT_GT(pt_distance_at(m, toi * k / 50.0), 0.0) << trial;
  }
}

TEST(AdditiveCcd, NeverLetsCrossingEdgesStepThrough) {
  for (int trial = 0; trial < 500; ++trial) {
    const double crossing = uniform(0.05, 0.95);
    const Moving m = crossing_edges(crossing);
    if (ee_distance_at(m, 0.0) < 1e-3) continue;
    const double toi = ee_ccd(m);
    EXPECT_LT(toi, crossing) << trial;
    for (int k = 0; k <= 50; ++k) EXPECT_GT(ee_distance_at(m, toi * k / 50.0), 0.0) << trial;
  }
}

TEST(AdditiveCcd, LetsSeparatedMotionsTakeTheFullStep) {
  int full = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // Rigid common motion plus a small relative one: the pair cannot close its gap.
    Moving m;
    const Eigen::Vector3d common = random3(5.0);
    for (int i = 0; i < 4; ++i) m.x[i] = random3(1.0), m.dx[i] = common + random3(0.05);
    const bool edges = trial % 2 == 1;
    auto distance_at = [&](double t) {
      return edges ? ee_distance_at(m, t) : pt_distance_at(m, t);
    };
    double min_distance = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 400; ++k) min_distance = std::min(min_distance, distance_at(k / 400.0));
    if (min_distance < 2.0 * kCcdSeparation * distance_at(0.0) + 0.2) continue;
    EXPECT_EQ(edges ? ee_ccd(m) : pt_ccd(m), 1.0) << trial;
    ++full;
  }
  EXPECT_GT(full, 100);
  // Still or rigidly moving: always the full step.
  Moving still;
  still.x = {Eigen::Vector3d(0, 0, 1e-9), Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
             Eigen::Vector3d(0, 1, 0)};
  still.dx = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
              Eigen::Vector3d::Zero()};
  EXPECT_EQ(pt_ccd(still), 1.0);
  for (auto& d : still.dx) d = Eigen::Vector3d(3, -1, 2);
  EXPECT_EQ(pt_ccd(still), 1.0);
}

TEST(AdditiveCcd, StopsAboveTheMinimumSeparationAndHandlesTinyGaps) {
  // Head-on: a point falling onto a triangle from height 1 with speed 2 reaches it at t = 0.5.
  Moving m;
  m.x = {Eigen::Vector3d(0.2, 0.2, 1), Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
         Eigen::Vector3d(0, 1, 0)};
  m.dx = {Eigen::Vector3d(0, 0, -2), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
          Eigen::Vector3d::Zero()};
  const double toi = pt_ccd(m);
  EXPECT_LT(toi, 0.5);
  EXPECT_GT(toi, 0.5 * (1.0 - 2.0 * kCcdSeparation));
  // Against a minimum distance ξ = 0.2: never closer than ξ.
  const double toi_xi = pt_ccd(m, 0.2);
  EXPECT_LT(toi_xi, 0.4);
  EXPECT_GE(pt_distance_at(m, toi_xi), 0.2);
  // Gaps of 1e-12 relative: still positive and conservative.
  for (double gap : {1e-6, 1e-9, 1e-12}) {
    m.x[0] = Eigen::Vector3d(0.2, 0.2, gap);
    m.dx[0] = Eigen::Vector3d(0.3, 0.1, -2.0 * gap);
    const double t = pt_ccd(m);
    EXPECT_LT(t, 0.5) << gap;
    EXPECT_GT(pt_distance_at(m, t), 0.0) << gap;
  }
  // Already in contact: no step at all.
  m.x[0] = Eigen::Vector3d(0.2, 0.2, 0.0);
  EXPECT_EQ(pt_ccd(m), 0.0);
}

// --- triangle intersection ------------------------------------------------------------------

/// Independent oracle: segment–triangle by solving p + t (q − p) = a + u (b − a) + v (c − a),
/// valid away from degenerate configurations (the callers keep margins).
bool parametric_segment_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                 const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& c, double& margin) {
  Eigen::Matrix3d A;
  A << q - p, a - b, a - c;
  const Eigen::Vector3d sol = A.partialPivLu().solve(a - p);
  const double t = sol[0], u = sol[1], v = sol[2];
  margin = std::min({std::abs(t), std::abs(1 - t), std::abs(u), std::abs(v), std::abs(1 - u - v)});
  return t >= 0 && t <= 1 && u >= 0 && v >= 0 && u + v <= 1;
}

TEST(TriangleIntersection, AgreesWithAParametricOracleOnRandomPairs) {
  int hits = 0, checked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::array<Eigen::Vector3d, 6> v;
    for (auto& p : v) p = random3(1.0);
    bool oracle = false;
    double min_margin = 1.0;
    for (int i = 0; i < 3; ++i) {
      double margin = 0.0;
      oracle =
          parametric_segment_triangle(v[i], v[(i + 1) % 3], v[3], v[4], v[5], margin) || oracle;
      min_margin = std::min(min_margin, margin);
      oracle =
          parametric_segment_triangle(v[3 + i], v[3 + (i + 1) % 3], v[0], v[1], v[2], margin) ||
          oracle;
      min_margin = std::min(min_margin, margin);
    }
    if (min_margin < 1e-6) continue;
    ++checked;
    hits += oracle ? 1 : 0;
    EXPECT_EQ(triangles_intersect(v[0], v[1], v[2], v[3], v[4], v[5]), oracle) << trial;
  }
  EXPECT_GT(checked, 2500);
  EXPECT_GT(hits, 200);
}

TEST(TriangleIntersection, KnownAndDegenerateCases) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  // Piercing, separate, touching at a vertex, coplanar overlap, coplanar apart.
  EXPECT_TRUE(triangles_intersect(a, b, c, {0.2, 0.2, -1}, {0.2, 0.2, 1}, {0.3, 0.5, 1}));
  EXPECT_FALSE(triangles_intersect(a, b, c, {0.2, 0.2, 1e-9}, {0.2, 0.2, 1}, {0.3, 0.5, 1}));
  EXPECT_TRUE(triangles_intersect(a, b, c, {0.2, 0.2, 0}, {0.2, 0.2, 1}, {0.3, 0.5, 1}));
  EXPECT_TRUE(triangles_intersect(a, b, c, {0.2, 0.2, 0}, {2, 0.2, 0}, {0.2, 2, 0}));
  EXPECT_FALSE(triangles_intersect(a, b, c, {1, 1, 0}, {2, 1, 0}, {1, 2, 0}));
  EXPECT_TRUE(triangles_intersect(a, b, c, {-1, -1, 0}, {3, -1, 0}, {-1, 3, 0}));  // containment
  // Near-coplanar at 1e-12 gap above: separated.
  EXPECT_FALSE(
      triangles_intersect(a, b, c, {0.1, 0.1, 1e-12}, {0.5, 0.1, 1e-12}, {0.1, 0.5, 1e-12}));
  EXPECT_EQ(orient3d(a, b, c, {0.3, 0.3, 1e-300}), 1);
  EXPECT_EQ(orient3d(a, b, c, {0.3, 0.3, 0.0}), 0);
}

TEST(TriangleIntersection, MeshSelfIntersectionSkipsAdjacentFacesAndFindsCrossings) {
  TriangleMesh mesh;
  mesh.vertices.resize(7, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0,  // a quad (two faces sharing an edge)
      0.3, 0.3, -1, 0.3, 0.3, 1, 0.4, 0.6, 1;           // a separate triangle through it
  mesh.faces.resize(3, 3);
  mesh.faces << 0, 1, 2, 1, 3, 2, 4, 5, 6;
  Eigen::VectorXd x = flatten(mesh.vertices);
  EXPECT_TRUE(mesh_self_intersects(mesh, x));
  x.segment<3>(12) << 0.3, 0.3, 0.1;  // lift the piercing triangle off the quad
  EXPECT_FALSE(mesh_self_intersects(mesh, x));
  // A flat sheet never self-intersects, though neighbouring faces touch along edges.
  const TriangleMesh sheet = testing::square_mesh(6);
  EXPECT_FALSE(mesh_self_intersects(sheet, flatten(sheet.vertices)));
}

}  // namespace
}  // namespace modalfold
