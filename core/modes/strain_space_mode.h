#pragma once
/// Strain-space modes (docs/model.md#strain-space-modes): a linear mode mapped to per-element
/// bending strains by the linearised strain map at rest. Hinge model: one angle rate per hinge,
/// eps_e = grad theta_e(X) . u. Shape-operator model: three numbers per triangle
/// (dS00, dS11, dS01 in the material frame), dS_t = sum_j dS_t/dx_j (X) u_j.

#include <Eigen/Core>

namespace modalfold {

class Sheet;

/// u: 3n displacement (a linear mode). Returns sheet.strain_count() values.
Eigen::VectorXd strain_space_mode(const Sheet& sheet, const Eigen::VectorXd& u);

/// Linearised dihedral angle rate of every hinge along u (both models): grad theta_e(X) . u.
/// The extrapolation schedule uses it to turn a target fold angle into a coefficient.
Eigen::VectorXd hinge_angle_rate(const Sheet& sheet, const Eigen::VectorXd& u);

/// Rest strains moved along strain-space modes must keep every linearised fold angle
/// max_e |c (grad theta_e . u)| below a full turn per hinge: beyond it rest angles wrap
/// around and the request has no physical reading (extrapolation schedules, design starts).
inline constexpr double kMaxLinearisedFoldDeg = 360.0;
/// A measured fold angle (StepRecord::max_fold_angle_deg) is below a half turn: at 180
/// degrees the faces lie on each other.
inline constexpr double kMaxMeasuredFoldDeg = 180.0;

}  // namespace modalfold
