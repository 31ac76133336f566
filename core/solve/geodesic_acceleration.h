#pragma once
/// The second-order correction of a Newton step along a curved valley ("geodesic
/// acceleration", as in Levenberg–Marquardt with geodesic acceleration). With the Newton step
/// p = −H⁻¹g, the curve x(α) = x + α p + ½ α² a with a = −H⁻¹ D²g(x)[p, p] zeroes the
/// gradient's expansion to second order at α = 1. Where large rotations make the membrane
/// strain quadratic in the displacement, the straight step leaves the valley of unstretched
/// membranes and backtracking cuts it short; the curve bends with the valley instead.
/// D²g[p, p] comes from two extra gradients by a central difference, a from one back-solve
/// with the step's factorization.

#include <Eigen/Core>
#include <functional>

namespace modalfold {

/// The acceleration a for the step p at a state with gradient g, where `gradient_at` is the
/// gradient at the state plus an offset (a non-finite entry: it cannot be evaluated there;
/// two calls, D²g[p, p] by a central difference) and `solve` applies the step's factored
/// (possibly shifted) Hessian's inverse. Empty when the correction cannot be trusted:
/// non-finite, or longer than 2‖p‖ (the expansion then no longer describes the step, and
/// the plain step is the safer one).
Eigen::VectorXd geodesic_acceleration(
    const Eigen::VectorXd& g, const Eigen::VectorXd& p,
    const std::function<Eigen::VectorXd(const Eigen::VectorXd& offset)>& gradient_at,
    const std::function<Eigen::VectorXd(const Eigen::VectorXd& rhs)>& solve);

/// The offset of the curve's point at α from its start: α p + ½ α² a (α p when a is empty).
Eigen::VectorXd curvilinear_offset(const Eigen::VectorXd& p, const Eigen::VectorXd& a,
                                   double alpha);

}  // namespace modalfold
