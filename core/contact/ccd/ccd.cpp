#include "core/contact/ccd/ccd.h"

#include <algorithm>
#include <cmath>

#include "core/contact/distance/edge_edge_distance.h"
#include "core/contact/distance/point_triangle_distance.h"

namespace modalfold {
namespace {

/// Additive CCD on four moving points; the first `split` belong to one primitive.
template <typename Distance2>
double additive_ccd(std::array<Eigen::Vector3d, 4> x, std::array<Eigen::Vector3d, 4> dx, int split,
                    const Distance2& distance2, double xi, double t_max) {
  const Eigen::Vector3d mean = 0.25 * (dx[0] + dx[1] + dx[2] + dx[3]);
  double motion_a = 0.0, motion_b = 0.0;
  for (int i = 0; i < 4; ++i) {
    dx[i] -= mean;
    (i < split ? motion_a : motion_b) = std::max(i < split ? motion_a : motion_b, dx[i].norm());
  }
  const double motion = motion_a + motion_b;
  auto gap_of = [&](const std::array<Eigen::Vector3d, 4>& y) {
    const double d2 = distance2(y);
    const double d = std::sqrt(d2);
    return (d2 - xi * xi) / (d + xi);  // d − ξ, accurate for small d − ξ
  };
  if (!(motion > 0.0)) return t_max;  // rigidly moving primitives keep their distance
  const double gap0 = gap_of(x);
  if (!(gap0 > 0.0)) return 0.0;
  const double target = kCcdSeparation * gap0;
  double t = 0.0;
  double step = (1.0 - kCcdSeparation) * gap0 / motion;
  for (int iteration = 0; iteration < kCcdMaxIterations; ++iteration) {
    if (t + step > t_max) return t_max;  // the remaining path is covered by this sub-step
    for (int i = 0; i < 4; ++i) x[i] += step * dx[i];
    const double gap = gap_of(x);
    if (t > 0.0 && gap < target) return t;
    t += step;
    step = kCcdStepFraction * gap / motion;
  }
  return t;
}

}  // namespace

double point_triangle_ccd(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                          const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                          const Eigen::Vector3d& dp, const Eigen::Vector3d& dt0,
                          const Eigen::Vector3d& dt1, const Eigen::Vector3d& dt2, double xi,
                          double t_max) {
  return additive_ccd(
      {p, t0, t1, t2}, {dp, dt0, dt1, dt2}, 1,
      [](const std::array<Eigen::Vector3d, 4>& y) {
        return point_triangle_distance(y[0], y[1], y[2], y[3]);
      },
      xi, t_max);
}

double edge_edge_ccd(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                     const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                     const Eigen::Vector3d& dea0, const Eigen::Vector3d& dea1,
                     const Eigen::Vector3d& deb0, const Eigen::Vector3d& deb1, double xi,
                     double t_max) {
  return additive_ccd(
      {ea0, ea1, eb0, eb1}, {dea0, dea1, deb0, deb1}, 2,
      [](const std::array<Eigen::Vector3d, 4>& y) {
        return edge_edge_distance(y[0], y[1], y[2], y[3]);
      },
      xi, t_max);
}

}  // namespace modalfold
