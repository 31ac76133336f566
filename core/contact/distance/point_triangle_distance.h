#pragma once
/// Squared unsigned distance between a point and a triangle, with the closest-feature case
/// (a vertex, an edge or the face) chosen from where p projects; gradient and Hessian in the
/// DOF order [p t0 t1 t2] (12). Units: m² (gradient m, Hessian 1).
///
/// Regions: with p − t0 = β (t1 − t0) + γ (t2 − t0) + (normal part), β, γ >= 0 and
/// β + γ <= 1 is the face region (distance to the plane). Otherwise the closest point of the
/// (convex) triangle lies on its boundary, and the nearest of the three segments decides
/// (point_edge_distance_type: interior of an edge, or a vertex). The squared distance is C¹
/// across region boundaries (it is the squared distance to a convex set); the Hessian is
/// that of the region that holds. A degenerate (sliver) triangle uses its edges only.

#include <Eigen/Core>

#include "core/energy/stencil_types.h"

namespace modalfold {

/// Edges are E0 = (t0, t1), E1 = (t1, t2), E2 = (t2, t0).
enum class PointTriangleDistanceType { kP_T0, kP_T1, kP_T2, kP_E0, kP_E1, kP_E2, kP_T };

PointTriangleDistanceType point_triangle_distance_type(const Eigen::Vector3d& p,
                                                       const Eigen::Vector3d& t0,
                                                       const Eigen::Vector3d& t1,
                                                       const Eigen::Vector3d& t2);

/// Squared distance of p from the plane through t0, t1, t2: ((p − t0)·n)² / |n|²,
/// n = (t1 − t0) × (t2 − t0). Precondition: non-degenerate triangle.
double point_plane_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                            const Eigen::Vector3d& t1, const Eigen::Vector3d& t2);
Vector12d point_plane_distance_gradient(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                        const Eigen::Vector3d& t1, const Eigen::Vector3d& t2);
Matrix12d point_plane_distance_hessian(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                       const Eigen::Vector3d& t1, const Eigen::Vector3d& t2);

/// Squared distance of p from the triangle (closest-feature case as above).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                               const Eigen::Vector3d& t1, const Eigen::Vector3d& t2);
Vector12d point_triangle_distance_gradient(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                           const Eigen::Vector3d& t1, const Eigen::Vector3d& t2);
Matrix12d point_triangle_distance_hessian(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                          const Eigen::Vector3d& t1, const Eigen::Vector3d& t2);

/// The same with the case given (e.g. one chosen earlier); the case's formula is used even
/// where another case holds.
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                               const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                               PointTriangleDistanceType type);
Vector12d point_triangle_distance_gradient(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                           const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                                           PointTriangleDistanceType type);
Matrix12d point_triangle_distance_hessian(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                          const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                                          PointTriangleDistanceType type);

}  // namespace modalfold
