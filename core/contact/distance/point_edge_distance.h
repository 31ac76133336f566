#pragma once
/// Squared distances between a point and a point, a line, and a segment, with gradients and
/// Hessians in the stencil's DOF order (vertex by vertex, [x y z] each: p0 p1, or p e0 e1).
/// Squared, so that they are polynomial/rational and smooth where a closest-feature case
/// holds; the unsigned distance is the square root. Units: m² (gradient m, Hessian 1).

#include <Eigen/Core>

#include "core/energy/stencil_types.h"

namespace modalfold {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// |p0 − p1|²; DOFs [p0 p1].
double point_point_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1);
Vector6d point_point_distance_gradient(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1);
Matrix6d point_point_distance_hessian(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1);

/// Squared distance of p from the infinite line through e0, e1: |(p − e0) × (e1 − e0)|² / |e1 −
/// e0|². DOFs [p e0 e1]. Precondition: e0 ≠ e1.
double point_line_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                           const Eigen::Vector3d& e1);
Vector9d point_line_distance_gradient(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                                      const Eigen::Vector3d& e1);
Matrix9d point_line_distance_hessian(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                                     const Eigen::Vector3d& e1);

/// Closest feature of the segment [e0, e1] to p: an endpoint, or the interior. With
/// t = (p − e0)·(e1 − e0) / |e1 − e0|²: t <= 0 → e0, t >= 1 → e1, else the interior. A
/// zero-length segment is the point e0.
enum class PointEdgeDistanceType { kP_E0, kP_E1, kP_E };
PointEdgeDistanceType point_edge_distance_type(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                                               const Eigen::Vector3d& e1);

/// Squared distance from p to the segment [e0, e1], using the closest-feature case of
/// point_edge_distance_type. C¹ in all DOFs (the cases agree to first order at their
/// boundaries); the Hessian is that of the case that holds. DOFs [p e0 e1].
double point_edge_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                           const Eigen::Vector3d& e1);
Vector9d point_edge_distance_gradient(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                                      const Eigen::Vector3d& e1);
Matrix9d point_edge_distance_hessian(const Eigen::Vector3d& p, const Eigen::Vector3d& e0,
                                     const Eigen::Vector3d& e1);

}  // namespace modalfold
