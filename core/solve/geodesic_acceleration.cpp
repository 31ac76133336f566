#include "core/solve/geodesic_acceleration.h"

namespace modalfold {
namespace {

/// The central difference's step, as a fraction of p: D²g[p, p] ≈ [g(x + h p) − 2 g(x) +
/// g(x − h p)] / h². Exact where g is cubic along p (the membrane's strain quadratic in the
/// displacement, its force cubic); a one-sided difference against H p would carry the cubic
/// term's h/3 · D³g[p, p, p], which on a stiff membrane swamps the correction.
/// Measured on fold_bench (first steps off the flat 40x40 sheet, modes 6-12): h = 0.02, 0.1
/// and 0.5 within 2% of one another.
constexpr double kDifferenceStep = 0.1;
/// Bound on ‖a‖ / ‖p‖ for the correction to be taken: beyond it the curve's quadratic term
/// outgrows its linear one at α = 1 and the expansion no longer describes the step. Measured
/// on the first steps off the flat 40x40 sheet, modes 6-12 (Newton iterations summed):
/// 0.5: 446, 1: 420, 2: 408, unbounded: 852 (plain line search: 450).
constexpr double kMaxAccelerationRatio = 2.0;

}  // namespace

Eigen::VectorXd geodesic_acceleration(
    const Eigen::VectorXd& g, const Eigen::VectorXd& p,
    const std::function<Eigen::VectorXd(const Eigen::VectorXd& offset)>& gradient_at,
    const std::function<Eigen::VectorXd(const Eigen::VectorXd& rhs)>& solve) {
  const double h = kDifferenceStep;
  const Eigen::VectorXd forward = gradient_at(h * p);
  if (!forward.allFinite()) return {};
  const Eigen::VectorXd backward = gradient_at(-h * p);
  if (!backward.allFinite()) return {};
  const Eigen::VectorXd second = (forward - 2.0 * g + backward) / (h * h);
  Eigen::VectorXd a = -solve(second);
  if (!a.allFinite() || !(a.norm() <= kMaxAccelerationRatio * p.norm())) return {};
  return a;
}

Eigen::VectorXd curvilinear_offset(const Eigen::VectorXd& p, const Eigen::VectorXd& a,
                                   double alpha) {
  if (a.size() == 0) return alpha * p;
  return alpha * p + (0.5 * alpha * alpha) * a;
}

}  // namespace modalfold
