#include "core/contact/distance/point_triangle_distance.h"

#include <Eigen/Geometry>
#include <limits>

#include "core/contact/distance/distance_algebra.h"
#include "core/contact/distance/point_edge_distance.h"

namespace modalfold {
namespace {

using contact_detail::BlockMap;
using contact_detail::Jet;

/// A triangle counts as degenerate when |n|² <= kSliverTolerance · |e0|² |e1|², i.e. the sine
/// of its angle at t0 is below 1e-8: the plane's normal would be noise, the edges are not.
constexpr double kSliverTolerance = 1e-16;

/// r = p − t0, e1 = t1 − t0, e2 = t2 − t0 over [p t0 t1 t2].
constexpr BlockMap<3, 4> kPointPlaneMap = {{{1, -1, 0, 0}, {0, -1, 1, 0}, {0, -1, 0, 1}}};

Jet<12> point_plane_jet(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                        const Eigen::Vector3d& t1, const Eigen::Vector3d& t2, int order) {
  return contact_detail::pull_back<3, 4>(
      contact_detail::plane_distance_jet(p - t0, t1 - t0, t2 - t0, order), kPointPlaneMap, order);
}

Jet<12> point_point_jet_in_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, int slot,
                                    int order) {
  Jet<6> jet;
  jet.value = point_point_distance(p, q);
  if (order >= 1) jet.gradient = point_point_distance_gradient(p, q);
  if (order >= 2) jet.hessian = point_point_distance_hessian(p, q);
  return contact_detail::embed<2, 4>(jet, {0, slot}, order);
}

Jet<12> point_line_jet_in_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, int slot_a, int slot_b, int order) {
  Jet<9> jet;
  jet.value = point_line_distance(p, a, b);
  if (order >= 1) jet.gradient = point_line_distance_gradient(p, a, b);
  if (order >= 2) jet.hessian = point_line_distance_hessian(p, a, b);
  return contact_detail::embed<3, 4>(jet, {0, slot_a, slot_b}, order);
}

Jet<12> point_triangle_jet(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                           const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                           PointTriangleDistanceType type, int order) {
  switch (type) {
    case PointTriangleDistanceType::kP_T0:
      return point_point_jet_in_triangle(p, t0, 1, order);
    case PointTriangleDistanceType::kP_T1:
      return point_point_jet_in_triangle(p, t1, 2, order);
    case PointTriangleDistanceType::kP_T2:
      return point_point_jet_in_triangle(p, t2, 3, order);
    case PointTriangleDistanceType::kP_E0:
      return point_line_jet_in_triangle(p, t0, t1, 1, 2, order);
    case PointTriangleDistanceType::kP_E1:
      return point_line_jet_in_triangle(p, t1, t2, 2, 3, order);
    case PointTriangleDistanceType::kP_E2:
      return point_line_jet_in_triangle(p, t2, t0, 3, 1, order);
    case PointTriangleDistanceType::kP_T:
      break;
  }
  return point_plane_jet(p, t0, t1, t2, order);
}

}  // namespace

PointTriangleDistanceType point_triangle_distance_type(const Eigen::Vector3d& p,
                                                       const Eigen::Vector3d& t0,
                                                       const Eigen::Vector3d& t1,
                                                       const Eigen::Vector3d& t2) {
  const Eigen::Vector3d e0 = t1 - t0, e1 = t2 - t0, r = p - t0;
  const double a = e0.squaredNorm(), b = e0.dot(e1), c = e1.squaredNorm();
  const double det = e0.cross(e1).squaredNorm();  // a c − b², without the cancellation
  if (det > kSliverTolerance * a * c) {
    const double d = e0.dot(r), e = e1.dot(r);
    // Barycentric coordinates of the projection, scaled by det > 0.
    const double beta = c * d - b * e, gamma = a * e - b * d;
    if (beta >= 0.0 && gamma >= 0.0 && beta + gamma <= det) return PointTriangleDistanceType::kP_T;
  }
  // Outside the face region: the nearest of the three segments.
  static constexpr PointTriangleDistanceType kEdge[3] = {PointTriangleDistanceType::kP_E0,
                                                         PointTriangleDistanceType::kP_E1,
                                                         PointTriangleDistanceType::kP_E2};
  static constexpr PointTriangleDistanceType kVertex[3] = {PointTriangleDistanceType::kP_T0,
                                                           PointTriangleDistanceType::kP_T1,
                                                           PointTriangleDistanceType::kP_T2};
  const Eigen::Vector3d* corner[3] = {&t0, &t1, &t2};
  double best = std::numeric_limits<double>::infinity();
  PointTriangleDistanceType best_type = PointTriangleDistanceType::kP_T0;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const PointEdgeDistanceType type = point_edge_distance_type(p, *corner[i], *corner[j]);
    double distance = 0.0;
    PointTriangleDistanceType candidate = kEdge[i];
    switch (type) {
      case PointEdgeDistanceType::kP_E0:
        distance = point_point_distance(p, *corner[i]);
        candidate = kVertex[i];
        break;
      case PointEdgeDistanceType::kP_E1:
        distance = point_point_distance(p, *corner[j]);
        candidate = kVertex[j];
        break;
      case PointEdgeDistanceType::kP_E:
        distance = point_line_distance(p, *corner[i], *corner[j]);
        break;
    }
    if (distance < best) {
      best = distance;
      best_type = candidate;
    }
  }
  return best_type;
}

double point_plane_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                            const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) {
  const Eigen::Vector3d n = (t1 - t0).cross(t2 - t0);
  const double s = (p - t0).dot(n);
  return s * s / n.squaredNorm();
}
Vector12d point_plane_distance_gradient(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                        const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) {
  return point_plane_jet(p, t0, t1, t2, 1).gradient;
}
Matrix12d point_plane_distance_hessian(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                       const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) {
  return point_plane_jet(p, t0, t1, t2, 2).hessian;
}

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                               const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                               PointTriangleDistanceType type) {
  switch (type) {
    case PointTriangleDistanceType::kP_T0:
      return point_point_distance(p, t0);
    case PointTriangleDistanceType::kP_T1:
      return point_point_distance(p, t1);
    case PointTriangleDistanceType::kP_T2:
      return point_point_distance(p, t2);
    case PointTriangleDistanceType::kP_E0:
      return point_line_distance(p, t0, t1);
    case PointTriangleDistanceType::kP_E1:
      return point_line_distance(p, t1, t2);
    case PointTriangleDistanceType::kP_E2:
      return point_line_distance(p, t2, t0);
    case PointTriangleDistanceType::kP_T:
      break;
  }
  return point_plane_distance(p, t0, t1, t2);
}
Vector12d point_triangle_distance_gradient(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                           const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                                           PointTriangleDistanceType type) {
  return point_triangle_jet(p, t0, t1, t2, type, 1).gradient;
}
Matrix12d point_triangle_distance_hessian(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                          const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                                          PointTriangleDistanceType type) {
  return point_triangle_jet(p, t0, t1, t2, type, 2).hessian;
}

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                               const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) {
  return point_triangle_distance(p, t0, t1, t2, point_triangle_distance_type(p, t0, t1, t2));
}
Vector12d point_triangle_distance_gradient(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                           const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) {
  return point_triangle_distance_gradient(p, t0, t1, t2,
                                          point_triangle_distance_type(p, t0, t1, t2));
}
Matrix12d point_triangle_distance_hessian(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                          const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) {
  return point_triangle_distance_hessian(p, t0, t1, t2,
                                         point_triangle_distance_type(p, t0, t1, t2));
}

}  // namespace modalfold
