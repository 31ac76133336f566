#include "core/contact/distance/edge_edge_distance.h"

#include <Eigen/Geometry>
#include <limits>

#include "core/contact/distance/distance_algebra.h"
#include "core/contact/distance/point_edge_distance.h"

namespace modalfold {
namespace {

using contact_detail::BlockMap;
using contact_detail::Jet;

/// r = eb0 − ea0, e1 = ea1 − ea0, e2 = eb1 − eb0 over [ea0 ea1 eb0 eb1].
constexpr BlockMap<3, 4> kLineLineMap = {{{-1, 0, 1, 0}, {-1, 1, 0, 0}, {0, 0, -1, 1}}};

Jet<12> line_line_jet(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                      const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1, int order) {
  return contact_detail::pull_back<3, 4>(
      contact_detail::plane_distance_jet(eb0 - ea0, ea1 - ea0, eb1 - eb0, order), kLineLineMap,
      order);
}

Jet<12> point_point_jet_between_edges(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                      int slot_p, int slot_q, int order) {
  Jet<6> jet;
  jet.value = point_point_distance(p, q);
  if (order >= 1) jet.gradient = point_point_distance_gradient(p, q);
  if (order >= 2) jet.hessian = point_point_distance_hessian(p, q);
  return contact_detail::embed<2, 4>(jet, {slot_p, slot_q}, order);
}

Jet<12> point_line_jet_between_edges(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b, int slot_p, int slot_a, int slot_b,
                                     int order) {
  Jet<9> jet;
  jet.value = point_line_distance(p, a, b);
  if (order >= 1) jet.gradient = point_line_distance_gradient(p, a, b);
  if (order >= 2) jet.hessian = point_line_distance_hessian(p, a, b);
  return contact_detail::embed<3, 4>(jet, {slot_p, slot_a, slot_b}, order);
}

Jet<12> edge_edge_jet(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                      const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                      EdgeEdgeDistanceType type, int order) {
  using T = EdgeEdgeDistanceType;
  switch (type) {
    case T::kEA0_EB0:
      return point_point_jet_between_edges(ea0, eb0, 0, 2, order);
    case T::kEA0_EB1:
      return point_point_jet_between_edges(ea0, eb1, 0, 3, order);
    case T::kEA1_EB0:
      return point_point_jet_between_edges(ea1, eb0, 1, 2, order);
    case T::kEA1_EB1:
      return point_point_jet_between_edges(ea1, eb1, 1, 3, order);
    case T::kEA_EB0:
      return point_line_jet_between_edges(eb0, ea0, ea1, 2, 0, 1, order);
    case T::kEA_EB1:
      return point_line_jet_between_edges(eb1, ea0, ea1, 3, 0, 1, order);
    case T::kEA0_EB:
      return point_line_jet_between_edges(ea0, eb0, eb1, 0, 2, 3, order);
    case T::kEA1_EB:
      return point_line_jet_between_edges(ea1, eb0, eb1, 1, 2, 3, order);
    case T::kEA_EB:
      break;
  }
  return line_line_jet(ea0, ea1, eb0, eb1, order);
}

}  // namespace

EdgeEdgeDistanceType edge_edge_distance_type(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                             const Eigen::Vector3d& eb0,
                                             const Eigen::Vector3d& eb1) {
  using T = EdgeEdgeDistanceType;
  const Eigen::Vector3d ea = ea1 - ea0, eb = eb1 - eb0, w0 = ea0 - eb0;
  const double a = ea.squaredNorm(), b = ea.dot(eb), c = eb.squaredNorm();
  const double det = ea.cross(eb).squaredNorm();  // a c − b², without the cancellation
  if (det > kParallelTolerance * a * c) {
    const double d = ea.dot(w0), e = eb.dot(w0);
    // Closest points of the lines at ea0 + s ea and eb0 + t eb, scaled by det > 0.
    const double s = b * e - c * d, t = a * e - b * d;
    if (s > 0.0 && s < det && t > 0.0 && t < det) return T::kEA_EB;
  }
  // On the boundary of the parameter square: the nearest endpoint–segment problem.
  struct Option {
    const Eigen::Vector3d* point;
    const Eigen::Vector3d* s0;
    const Eigen::Vector3d* s1;
    T at_s0, at_s1, interior;
  };
  const Option options[4] = {
      {&ea0, &eb0, &eb1, T::kEA0_EB0, T::kEA0_EB1, T::kEA0_EB},
      {&ea1, &eb0, &eb1, T::kEA1_EB0, T::kEA1_EB1, T::kEA1_EB},
      {&eb0, &ea0, &ea1, T::kEA0_EB0, T::kEA1_EB0, T::kEA_EB0},
      {&eb1, &ea0, &ea1, T::kEA0_EB1, T::kEA1_EB1, T::kEA_EB1},
  };
  double best = std::numeric_limits<double>::infinity();
  T best_type = T::kEA0_EB0;
  for (const Option& o : options) {
    double distance = 0.0;
    T type = o.interior;
    switch (point_edge_distance_type(*o.point, *o.s0, *o.s1)) {
      case PointEdgeDistanceType::kP_E0:
        distance = point_point_distance(*o.point, *o.s0);
        type = o.at_s0;
        break;
      case PointEdgeDistanceType::kP_E1:
        distance = point_point_distance(*o.point, *o.s1);
        type = o.at_s1;
        break;
      case PointEdgeDistanceType::kP_E:
        distance = point_line_distance(*o.point, *o.s0, *o.s1);
        break;
    }
    if (distance < best) {
      best = distance;
      best_type = type;
    }
  }
  return best_type;
}

double line_line_distance(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                          const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1) {
  const Eigen::Vector3d n = (ea1 - ea0).cross(eb1 - eb0);
  const double s = (eb0 - ea0).dot(n);
  return s * s / n.squaredNorm();
}
Vector12d line_line_distance_gradient(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                      const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1) {
  return line_line_jet(ea0, ea1, eb0, eb1, 1).gradient;
}
Matrix12d line_line_distance_hessian(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                     const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1) {
  return line_line_jet(ea0, ea1, eb0, eb1, 2).hessian;
}

double edge_edge_distance(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                          const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                          EdgeEdgeDistanceType type) {
  using T = EdgeEdgeDistanceType;
  switch (type) {
    case T::kEA0_EB0:
      return point_point_distance(ea0, eb0);
    case T::kEA0_EB1:
      return point_point_distance(ea0, eb1);
    case T::kEA1_EB0:
      return point_point_distance(ea1, eb0);
    case T::kEA1_EB1:
      return point_point_distance(ea1, eb1);
    case T::kEA_EB0:
      return point_line_distance(eb0, ea0, ea1);
    case T::kEA_EB1:
      return point_line_distance(eb1, ea0, ea1);
    case T::kEA0_EB:
      return point_line_distance(ea0, eb0, eb1);
    case T::kEA1_EB:
      return point_line_distance(ea1, eb0, eb1);
    case T::kEA_EB:
      break;
  }
  return line_line_distance(ea0, ea1, eb0, eb1);
}
Vector12d edge_edge_distance_gradient(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                      const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                                      EdgeEdgeDistanceType type) {
  return edge_edge_jet(ea0, ea1, eb0, eb1, type, 1).gradient;
}
Matrix12d edge_edge_distance_hessian(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                     const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                                     EdgeEdgeDistanceType type) {
  return edge_edge_jet(ea0, ea1, eb0, eb1, type, 2).hessian;
}

double edge_edge_distance(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                          const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1) {
  return edge_edge_distance(ea0, ea1, eb0, eb1, edge_edge_distance_type(ea0, ea1, eb0, eb1));
}
Vector12d edge_edge_distance_gradient(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                      const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1) {
  return edge_edge_distance_gradient(ea0, ea1, eb0, eb1,
                                     edge_edge_distance_type(ea0, ea1, eb0, eb1));
}
Matrix12d edge_edge_distance_hessian(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                     const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1) {
  return edge_edge_distance_hessian(ea0, ea1, eb0, eb1,
                                    edge_edge_distance_type(ea0, ea1, eb0, eb1));
}

}  // namespace modalfold
