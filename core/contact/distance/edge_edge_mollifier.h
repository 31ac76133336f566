#pragma once
/// The edge–edge mollifier of incremental potential contact (Li et al. 2020, Sec. 4.2):
/// edge–edge barrier terms are multiplied by m(x), x = |ea × eb|², which falls smoothly to 0
/// as the edges become parallel, so that the distance's non-smoothness at parallel (where its
/// closest-feature case jumps) never reaches the energy:
///
///   m(x) = (x / ε)(2 − x / ε)  for x < ε,   1 otherwise;   C¹ at x = ε (m'(ε) = 0).
///
/// ε = kMollifierFraction · |ea_rest|² |eb_rest|²: relative to the rest edge lengths, so that
/// the threshold is a fixed angle (sin² θ = 1e-3, θ ≈ 1.8°) at rest and the mollifier does
/// not depend on units. DOF order [ea0 ea1 eb0 eb1].

#include <Eigen/Core>

#include "core/energy/stencil_types.h"

namespace modalfold {

inline constexpr double kMollifierFraction = 1e-3;

/// ε from the rest positions of the four vertices [m⁴].
double edge_edge_mollifier_threshold(const Eigen::Vector3d& ea0_rest,
                                     const Eigen::Vector3d& ea1_rest,
                                     const Eigen::Vector3d& eb0_rest,
                                     const Eigen::Vector3d& eb1_rest);

/// x = |(ea1 − ea0) × (eb1 − eb0)|² [m⁴] with gradient and Hessian.
double edge_edge_cross_squarednorm(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                   const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1);
Vector12d edge_edge_cross_squarednorm_gradient(const Eigen::Vector3d& ea0,
                                               const Eigen::Vector3d& ea1,
                                               const Eigen::Vector3d& eb0,
                                               const Eigen::Vector3d& eb1);
Matrix12d edge_edge_cross_squarednorm_hessian(const Eigen::Vector3d& ea0,
                                              const Eigen::Vector3d& ea1,
                                              const Eigen::Vector3d& eb0,
                                              const Eigen::Vector3d& eb1);

/// m(x; ε) and its first and second derivatives in x.
double mollifier(double x, double eps_x);
double mollifier_first_derivative(double x, double eps_x);
double mollifier_second_derivative(double x, double eps_x);

/// m(x(ea, eb); ε) as a function of the 12 DOFs.
double edge_edge_mollifier(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                           const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1, double eps_x);
Vector12d edge_edge_mollifier_gradient(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                       const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                                       double eps_x);
Matrix12d edge_edge_mollifier_hessian(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                      const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                                      double eps_x);

}  // namespace modalfold
