#pragma once
/// Continuous collision detection by additive CCD (own implementation of the scheme of Li,
/// Kaufman and Jiang 2021, "Codimensional incremental potential contact", Alg. 1): for
/// primitives moving linearly, x(t) = x + t dx, advance t in conservative sub-steps
///
///   t ← t + c · (d(t) − ξ) / L,    c = 1 − s on the first sub-step, kCcdStepFraction after,
///
/// where L bounds how fast the distance can shrink (largest displacement of one primitive
/// plus that of the other, after removing the mean displacement, which moves both alike).
/// No sub-step can close the current gap d − ξ, so every t returned is collision-free along
/// the whole path [0, t], up to round-off in one distance evaluation. The iteration stops
/// (returning the last safe t) once the gap has shrunk below s times its initial value: the
/// time of impact is then near, and the returned t keeps at least that much separation.
/// Floating point: only distances are evaluated (no polynomial roots), and the factor
/// kCcdStepFraction < 1 absorbs their relative round-off, which is what makes the scheme
/// robust; cost grows for sliding motions with tiny gaps, so the sub-steps are capped
/// (kCcdMaxIterations) and the safe t reached so far is returned.
///
/// DOF order: point–triangle [p t0 t1 t2], edge–edge [ea0 ea1 eb0 eb1], displacements alike.

#include <Eigen/Core>
#include <array>

namespace modalfold {

/// s: the time of impact returned keeps at least this fraction of the initial gap.
inline constexpr double kCcdSeparation = 0.1;
/// c after the first sub-step.
inline constexpr double kCcdStepFraction = 0.9;
inline constexpr int kCcdMaxIterations = 100000;

/// Earliest t in [0, t_max] the method can certify as the last safe time before the
/// distance drops to xi (>= 0); t_max when the distance stays above xi up to t_max (or the
/// primitives move rigidly together), 0 if it is at most xi already.
double point_triangle_ccd(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                          const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                          const Eigen::Vector3d& dp, const Eigen::Vector3d& dt0,
                          const Eigen::Vector3d& dt1, const Eigen::Vector3d& dt2, double xi = 0.0,
                          double t_max = 1.0);
double edge_edge_ccd(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                     const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                     const Eigen::Vector3d& dea0, const Eigen::Vector3d& dea1,
                     const Eigen::Vector3d& deb0, const Eigen::Vector3d& deb1, double xi = 0.0,
                     double t_max = 1.0);

}  // namespace modalfold
