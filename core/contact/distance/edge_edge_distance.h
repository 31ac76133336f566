#pragma once
/// Squared unsigned distance between two segments ea = [ea0, ea1] and eb = [eb0, eb1], with
/// the closest-feature case chosen from the segments' closest points; gradient and Hessian in
/// the DOF order [ea0 ea1 eb0 eb1] (12). Units: m² (gradient m, Hessian 1).
///
/// Cases: both closest points interior (kEA_EB: distance between the two lines,
/// ((eb0 − ea0)·n)²/|n|², n = (ea1 − ea0) × (eb1 − eb0)); otherwise the nearest of the four
/// endpoint–segment problems decides (an endpoint against an interior, or two endpoints).
/// (Nearly) parallel segments, |n|² <= kParallelTolerance |ea|² |eb|², always take the
/// endpoint cases: their closest points are not unique (or not well conditioned) and an
/// endpoint achieves the minimum. The distance is then continuous but not smooth in the
/// angle, which is why the barrier multiplies edge–edge terms by the mollifier of
/// edge_edge_mollifier.h, zero at parallel.

#include <Eigen/Core>

#include "core/energy/stencil_types.h"

namespace modalfold {

/// sin² of the angle between the segments below which they count as parallel.
inline constexpr double kParallelTolerance = 1e-12;

/// EA0_EB1: endpoint ea0 and endpoint eb1; EA_EB0: interior of ea and endpoint eb0; and so on.
enum class EdgeEdgeDistanceType {
  kEA0_EB0,
  kEA0_EB1,
  kEA1_EB0,
  kEA1_EB1,
  kEA_EB0,
  kEA_EB1,
  kEA0_EB,
  kEA1_EB,
  kEA_EB,
};

EdgeEdgeDistanceType edge_edge_distance_type(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                             const Eigen::Vector3d& eb0,
                                             const Eigen::Vector3d& eb1);

/// Squared distance between the two infinite lines. Precondition: not parallel.
double line_line_distance(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                          const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1);
Vector12d line_line_distance_gradient(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                      const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1);
Matrix12d line_line_distance_hessian(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                     const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1);

/// Squared distance between the segments (case as above).
double edge_edge_distance(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                          const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1);
Vector12d edge_edge_distance_gradient(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                      const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1);
Matrix12d edge_edge_distance_hessian(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                     const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1);

/// The same with the case given; its formula is used even where another case holds.
double edge_edge_distance(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                          const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                          EdgeEdgeDistanceType type);
Vector12d edge_edge_distance_gradient(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                      const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                                      EdgeEdgeDistanceType type);
Matrix12d edge_edge_distance_hessian(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                     const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                                     EdgeEdgeDistanceType type);

}  // namespace modalfold
