#pragma once
/// Bounding spheres of contact primitives, for conservative filters that skip exact distance
/// work on pairs that are certainly farther apart than a threshold.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

namespace modalfold {

/// Relative growth of every bounding radius, so that rounding in the centre and the norms can
/// never make a filter drop a pair that is within its threshold.
inline constexpr double kBoundingSphereSlack = 1e-9;

struct BoundingSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// A sphere holding the primitive `vertices` of x (3 per vertex): centred at their mean,
/// through the farthest one.
template <int N>
BoundingSphere bounding_sphere(const Eigen::VectorXd& x, const std::array<int, N>& vertices) {
  BoundingSphere out;
  for (int v : vertices) out.center += x.segment<3>(3 * v);
  out.center /= N;
  double r2 = 0.0;
  for (int v : vertices) r2 = std::max(r2, (x.segment<3>(3 * v) - out.center).squaredNorm());
  out.radius = std::sqrt(r2) * (1.0 + kBoundingSphereSlack);
  return out;
}

/// Whether every point of a is farther than `gap` from every point of b.
inline bool farther_than(const BoundingSphere& a, const BoundingSphere& b, double gap) {
  const double reach = a.radius + b.radius + gap;
  return (a.center - b.center).squaredNorm() > reach * reach;
}

}  // namespace modalfold
