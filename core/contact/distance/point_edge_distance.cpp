#include "core/contact/distance/point_edge_distance.h"

#include "core/contact/distance/distance_algebra.h"

namespace modalfold {
namespace {

using contact_detail::BlockMap;
using contact_detail::Jet;

/// r = p − e0, e = e1 − e0 over [p e0 e1].
constexpr BlockMap<2, 3> kPointLineMap = {{{1, -1, 0}, {0, -1, 1}}};

Jet<6> point_point_jet(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, int order) {
  const Eigen::Vector3d d = p0 - p1;
  Jet<6> jet;
  jet.value = d.squaredNorm();
  if (order >= 1) jet.gradient << 2.0 * d, -2.0 * d;
  if (order >= 2) {
    const Eigen::Matrix3d I2 = 2.0 * Eigen::Matrix3d::Identity();
    jet.hessian << I2, -I2, -I2, I2;
  }
  return jet;
}

Jet<9> point_line_jet(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                      const Eigen::Vector3d& e1, int order) {
  return contact_detail::pull_back<2, 3>(contact_detail::line_distance_jet(p - e0, e1 - e0, order),
                                         kPointLineMap, order);
}

Jet<9> point_edge_jet(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                      const Eigen::Vector3d& e1, int order) {
  switch (point_edge_distance_type(p, e0, e1)) {
    case PointEdgeDistanceType::kP_E0:
      return contact_detail::embed<2, 3>(point_point_jet(p, e0, order), {0, 1}, order);
    case PointEdgeDistanceType::kP_E1:
      return contact_detail::embed<2, 3>(point_point_jet(p, e1, order), {0, 2}, order);
    case PointEdgeDistanceType::kP_E:
      break;
  }
  return point_line_jet(p, e0, e1, order);
}

}  // namespace

double point_point_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  return (p0 - p1).squaredNorm();
}
Vector6d point_point_distance_gradient(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  return point_point_jet(p0, p1, 1).gradient;
}
Matrix6d point_point_distance_hessian(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  return point_point_jet(p0, p1, 2).hessian;
}

double point_line_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                           const Eigen::Vector3d& e1) {
  // The cross-product form is exactly non-negative (the |r|² − (r·e)²/|e|² form can cancel).
  const Eigen::Vector3d e = e1 - e0;
  return (p - e0).cross(e).squaredNorm() / e.squaredNorm();
}
Vector9d point_line_distance_gradient(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                                      const Eigen::Vector3d& e1) {
  return point_line_jet(p, e0, e1, 1).gradient;
}
Matrix9d point_line_distance_hessian(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                                     const Eigen::Vector3d& e1) {
  return point_line_jet(p, e0, e1, 2).hessian;
}

PointEdgeDistanceType point_edge_distance_type(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                                               const Eigen::Vector3d& e1) {
  const Eigen::Vector3d e = e1 - e0;
  const double w = e.squaredNorm();
  const double along = (p - e0).dot(e);
  if (!(w > 0.0) || along <= 0.0) return PointEdgeDistanceType::kP_E0;
  if (along >= w) return PointEdgeDistanceType::kP_E1;
  return PointEdgeDistanceType::kP_E;
}

double point_edge_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                           const Eigen::Vector3d& e1) {
  switch (point_edge_distance_type(p, e0, e1)) {
    case PointEdgeDistanceType::kP_E0:
      return point_point_distance(p, e0);
    case PointEdgeDistanceType::kP_E1:
      return point_point_distance(p, e1);
    case PointEdgeDistanceType::kP_E:
      break;
  }
  return point_line_distance(p, e0, e1);
}
Vector9d point_edge_distance_gradient(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                                      const Eigen::Vector3d& e1) {
  return point_edge_jet(p, e0, e1, 1).gradient;
}
Matrix9d point_edge_distance_hessian(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                                     const Eigen::Vector3d& e1) {
  return point_edge_jet(p, e0, e1, 2).hessian;
}

}  // namespace modalfold
