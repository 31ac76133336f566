#pragma once
/// Helpers shared by the contact tests: brute-force closest points by pattern search on the
/// primitives' parameter domains, and finite-difference checks through the shared checker.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>

#include "support/finite_difference.h"

namespace modalfold::testing {

/// Minimum of a convex function on [lo, hi] by golden-section search (to ~1e-15 in the
/// argument: the squared distances here are convex along every parameter).
inline double golden_min(const std::function<double(double)>& f, double lo, double hi) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo, b = hi;
  double c = b - r * (b - a), d = a + r * (b - a);
  double fc = f(c), fd = f(d);
  for (int k = 0; k < 200 && b - a > 1e-15; ++k) {
    if (fc < fd) {
      b = d, d = c, fd = fc;
      c = b - r * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + r * (b - a), fd = f(d);
    }
  }
  return std::min({f(lo), f(hi), fc, fd});
}

/// Squared distance from q to the segment a + s (b − a), s in [0, smax], by golden section.
inline double brute_point_segment(const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, double smax = 1.0) {
  return golden_min([&](double s) { return (q - (a + s * (b - a))).squaredNorm(); }, 0.0, smax);
}

/// Brute force over the primitives' parameters: an outer golden section on one parameter
/// of the minimum over the other (a partial minimum of a convex function is convex).
inline double brute_point_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                   const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) {
  return golden_min(
      [&](double u) {
        const Eigen::Vector3d base = t0 + u * (t1 - t0);
        return brute_point_segment(p, base, base + (t2 - t0), 1.0 - u);
      },
      0.0, 1.0);
}

inline double brute_edge_edge(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                              const Eigen::Vector3d& b0, const Eigen::Vector3d& b1) {
  return golden_min([&](double s) { return brute_point_segment(a0 + s * (a1 - a0), b0, b1); }, 0.0,
                    1.0);
}

inline std::array<Eigen::Vector3d, 4> split4(const Eigen::VectorXd& x) {
  return {x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9)};
}

/// `of_points(p0, p1, p2, p3)` as a function of the four points stacked in one 12-vector, the
/// form the finite-difference checks differentiate.
template <class Result = double, class OfPoints>
std::function<Result(const Eigen::VectorXd&)> of_stacked4(OfPoints of_points) {
  return [of_points](const Eigen::VectorXd& y) -> Result {
    const auto v = split4(y);
    return of_points(v[0], v[1], v[2], v[3]);
  };
}

/// Two runs of one drive (`states` after each step, `steps` their sizes) took the same steps
/// to the same states, bit for bit: what a search spared must change nothing.
template <class Run>
void expect_same_path(const Run& run, const Run& reference) {
  ASSERT_EQ(run.states.size(), reference.states.size());
  for (size_t k = 0; k < run.states.size(); ++k) {
    EXPECT_EQ(run.steps[k], reference.steps[k]) << "step " << k;
    EXPECT_TRUE(run.states[k] == reference.states[k]) << "step " << k;
  }
}

/// Relative error of an analytic gradient against central differences of f.
inline double gradient_error(const std::function<double(const Eigen::VectorXd&)>& f,
                             const Eigen::VectorXd& x, const Eigen::VectorXd& analytic, double h) {
  const Eigen::VectorXd fd = fd_gradient(f, x, h);
  return relative_error(analytic, fd, 1e-300 + 1e-12 * fd.norm());
}

/// Relative error of an analytic Hessian against central differences of the gradient.
inline double hessian_error(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& g,
                            const Eigen::VectorXd& x, const Eigen::MatrixXd& analytic, double h) {
  const Eigen::MatrixXd fd = fd_jacobian(g, x, h);
  return relative_error(analytic, fd, 1e-300 + 1e-12 * fd.norm());
}

}  // namespace modalfold::testing
