#pragma once
/// Design objectives of the inverse-design problem (docs/model.md#inverse-design, supplement Sec.
/// 2, Eq. 4): functions of the placed positions y (3n, y[3 v + a]) only, each returning its value
/// and, through an optional out-pointer, its gradient dT/dy (3n). Values are unweighted [m^2];
/// design_objective() sums the weighted terms the options ask for.
///
///   sphere (kSmooth):  T = sum_i max(0, d_i^2)^2 / r_p^2,  d_i^2 = |y_i - x_s|^2 - r_p^2
///   sphere (kPaper):   T = sum_i max(0, d_i^2)          (C^0 at the sphere; see SpherePenalty)
///   box:               T = sum_i |y_i - clamp(y_i, min_p, max_p)|^2   (squared distance outside)
///   target mesh:       T = sum_i |y_i - target_i|^2
/// r_p = (1 - margin) r and [min_p, max_p] (the box shrunk by margin * half-size) are the
/// penalised targets; the inside tests use the true ones.

#include <Eigen/Core>

#include "core/design/design_job.h"

namespace modalfold {

double sphere_objective(const SphereObjective& sphere, const Eigen::VectorXd& y,
                        Eigen::VectorXd* gradient = nullptr);
double box_objective(const BoxObjective& box, const Eigen::VectorXd& y,
                     Eigen::VectorXd* gradient = nullptr);
double target_mesh_objective(const TargetMeshObjective& target, const Eigen::VectorXd& y,
                             Eigen::VectorXd* gradient = nullptr);

/// sum_k weight_k T_k(y) over the objectives present in `options`; gradient likewise.
double design_objective(const DesignOptions& options, const Eigen::VectorXd& y,
                        Eigen::VectorXd* gradient = nullptr);

/// Fraction of vertices that satisfy every objective present: inside the sphere (|y_i - x_s|
/// <= r), inside the closed box, and within `target_tolerance` [m] of the target mesh.
double inside_fraction(const DesignOptions& options, const Eigen::VectorXd& y,
                       double target_tolerance);

}  // namespace modalfold
