#include "core/contact/distance/triangle_intersection.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/contact/broad_phase/broad_phase.h"

namespace modalfold {
namespace {

/// Relative error factor of the same determinant in long double (64-bit mantissa).
constexpr long double kLongOrientErrorFactor = 1e-17L;

template <typename T>
void orient3d_terms(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    const Eigen::Vector3d& d, T& det, T& permanent) {
  const T bx = T(b.x()) - T(a.x()), by = T(b.y()) - T(a.y()), bz = T(b.z()) - T(a.z());
  const T cx = T(c.x()) - T(a.x()), cy = T(c.y()) - T(a.y()), cz = T(c.z()) - T(a.z());
  const T dx = T(d.x()) - T(a.x()), dy = T(d.y()) - T(a.y()), dz = T(d.z()) - T(a.z());
  const T m1 = cy * dz - cz * dy, m2 = cz * dx - cx * dz, m3 = cx * dy - cy * dx;
  det = bx * m1 + by * m2 + bz * m3;
  using std::abs;
  permanent = abs(bx) * (abs(cy * dz) + abs(cz * dy)) + abs(by) * (abs(cz * dx) + abs(cx * dz)) +
              abs(bz) * (abs(cx * dy) + abs(cy * dx));
}

int sign_of(long double v) { return v > 0 ? 1 : (v < 0 ? -1 : 0); }

/// orient2d on the coordinates (u, v) = (axis0, axis1) of projected points.
int orient2d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, int u,
             int v) {
  const double det = (b[u] - a[u]) * (c[v] - a[v]) - (b[v] - a[v]) * (c[u] - a[u]);
  const double permanent =
      std::abs((b[u] - a[u]) * (c[v] - a[v])) + std::abs((b[v] - a[v]) * (c[u] - a[u]));
  if (std::abs(det) > kOrientErrorFactor * permanent) return det > 0 ? 1 : -1;
  const long double bu = (long double)b[u] - a[u], bv = (long double)b[v] - a[v];
  const long double cu = (long double)c[u] - a[u], cv = (long double)c[v] - a[v];
  const long double det_l = bu * cv - bv * cu;
  const long double perm_l = std::abs(bu * cv) + std::abs(bv * cu);
  if (std::abs(det_l) > kLongOrientErrorFactor * perm_l) return sign_of(det_l);
  return 0;
}

bool segments_intersect_2d(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                           const Eigen::Vector3d& a, const Eigen::Vector3d& b, int u, int v) {
  const int o1 = orient2d(p, q, a, u, v), o2 = orient2d(p, q, b, u, v);
  const int o3 = orient2d(a, b, p, u, v), o4 = orient2d(a, b, q, u, v);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  auto on_segment = [&](const Eigen::Vector3d& s0, const Eigen::Vector3d& s1,
                        const Eigen::Vector3d& r) {
    return std::min(s0[u], s1[u]) <= r[u] && r[u] <= std::max(s0[u], s1[u]) &&
           std::min(s0[v], s1[v]) <= r[v] && r[v] <= std::max(s0[v], s1[v]);
  };
  return (o1 == 0 && on_segment(p, q, a)) || (o2 == 0 && on_segment(p, q, b)) ||
         (o3 == 0 && on_segment(a, b, p)) || (o4 == 0 && on_segment(a, b, q));
}

bool point_in_triangle_2d(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b, const Eigen::Vector3d& c, int u, int v) {
  const int o1 = orient2d(a, b, p, u, v), o2 = orient2d(b, c, p, u, v),
            o3 = orient2d(c, a, p, u, v);
  const bool has_negative = o1 < 0 || o2 < 0 || o3 < 0;
  const bool has_positive = o1 > 0 || o2 > 0 || o3 > 0;
  return !(has_negative && has_positive);
}

/// The two axes to project a plane with normal n onto (dropping its dominant component).
std::pair<int, int> projection_axes(const Eigen::Vector3d& n) {
  const Eigen::Vector3d m = n.cwiseAbs();
  if (m.x() >= m.y() && m.x() >= m.z()) return {1, 2};
  if (m.y() >= m.z()) return {2, 0};
  return {0, 1};
}

bool coplanar_triangles_intersect(const std::array<const Eigen::Vector3d*, 3>& a,
                                  const std::array<const Eigen::Vector3d*, 3>& b) {
  Eigen::Vector3d n = (*a[1] - *a[0]).cross(*a[2] - *a[0]);
  if (n.squaredNorm() == 0.0) n = (*b[1] - *b[0]).cross(*b[2] - *b[0]);
  const auto [u, v] = projection_axes(n);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (segments_intersect_2d(*a[i], *a[(i + 1) % 3], *b[j], *b[(j + 1) % 3], u, v)) return true;
  return point_in_triangle_2d(*a[0], *b[0], *b[1], *b[2], u, v) ||
         point_in_triangle_2d(*b[0], *a[0], *a[1], *a[2], u, v);
}

}  // namespace

int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d) {
  double det = 0.0, permanent = 0.0;
  orient3d_terms<double>(a, b, c, d, det, permanent);
  if (std::abs(det) > kOrientErrorFactor * permanent) return det > 0 ? 1 : -1;
  long double det_l = 0.0L, permanent_l = 0.0L;
  orient3d_terms<long double>(a, b, c, d, det_l, permanent_l);
  if (std::abs(det_l) > kLongOrientErrorFactor * permanent_l) return sign_of(det_l);
  return 0;
}

bool segment_triangle_intersect(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c) {
  const int sp = orient3d(a, b, c, p), sq = orient3d(a, b, c, q);
  if (sp * sq > 0) return false;
  if (sp == 0 && sq == 0) {
    // Coplanar: the segment meets the triangle iff it crosses an edge or lies inside.
    const auto [u, v] = projection_axes((b - a).cross(c - a));
    return segments_intersect_2d(p, q, a, b, u, v) || segments_intersect_2d(p, q, b, c, u, v) ||
           segments_intersect_2d(p, q, c, a, u, v) || point_in_triangle_2d(p, a, b, c, u, v);
  }
  // The segment crosses (or touches) the plane: it meets the triangle iff the line pq passes
  // on the same side of the three edges.
  const int s1 = orient3d(p, q, a, b), s2 = orient3d(p, q, b, c), s3 = orient3d(p, q, c, a);
  const bool has_negative = s1 < 0 || s2 < 0 || s3 < 0;
  const bool has_positive = s1 > 0 || s2 > 0 || s3 > 0;
  return !(has_negative && has_positive);
}

bool triangles_intersect(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                         const Eigen::Vector3d& a2, const Eigen::Vector3d& b0,
                         const Eigen::Vector3d& b1, const Eigen::Vector3d& b2) {
  const std::array<const Eigen::Vector3d*, 3> a = {&a0, &a1, &a2}, b = {&b0, &b1, &b2};
  const int o0 = orient3d(a0, a1, a2, b0), o1 = orient3d(a0, a1, a2, b1),
            o2 = orient3d(a0, a1, a2, b2);
  if ((o0 > 0 && o1 > 0 && o2 > 0) || (o0 < 0 && o1 < 0 && o2 < 0)) return false;
  if (o0 == 0 && o1 == 0 && o2 == 0) return coplanar_triangles_intersect(a, b);
  for (int i = 0; i < 3; ++i) {
    if (segment_triangle_intersect(*a[i], *a[(i + 1) % 3], b0, b1, b2)) return true;
    if (segment_triangle_intersect(*b[i], *b[(i + 1) % 3], a0, a1, a2)) return true;
  }
  return false;
}

bool mesh_self_intersects(const TriangleMesh& mesh, const Eigen::VectorXd& x) {
  const int faces = mesh.face_count();
  std::vector<Aabb> boxes(faces);
  for (int f = 0; f < faces; ++f) {
    Aabb box{x.segment<3>(3 * mesh.faces(f, 0)), x.segment<3>(3 * mesh.faces(f, 0))};
    for (int k = 1; k < 3; ++k) {
      box.min = box.min.cwiseMin(x.segment<3>(3 * mesh.faces(f, k)));
      box.max = box.max.cwiseMax(x.segment<3>(3 * mesh.faces(f, k)));
    }
    boxes[f] = box;
  }
  for (const auto& [f, g] : overlapping_boxes(boxes)) {
    bool adjacent = false;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) adjacent = adjacent || mesh.faces(f, i) == mesh.faces(g, j);
    if (adjacent) continue;
    auto p = [&](int face, int k) -> Eigen::Vector3d {
      return x.segment<3>(3 * mesh.faces(face, k));
    };
    if (triangles_intersect(p(f, 0), p(f, 1), p(f, 2), p(g, 0), p(g, 1), p(g, 2))) return true;
  }
  return false;
}

}  // namespace modalfold
