#pragma once
/// Lower bounds on the distance between two contact primitives by one separating axis: the
/// line through their centres. Projected on the unit vector n from the centre of a to the
/// centre of b, every point of a lies at or below max_i n·a_i and every point of b at or
/// above min_j n·b_j, so the primitives are at least the difference apart. For the pairs a
/// broad phase reports on a sheet, neighbours side by side in the surface, this is far
/// tighter than bounding spheres: two parallel edges one row apart are their row spacing
/// apart along n, where their spheres overlap (docs/contact.md compares the two filters).
///
/// On a straight path x + t dx with n kept fixed, max_i n·(a_i + t da_i) is convex and
/// min_j n·(b_j + t db_j) concave in t, so their difference is smallest at t = 0 or t = 1:
/// two evaluations bound the whole path.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

namespace modalfold {

/// Relative slack on the projections, far above the rounding of a dot product (a few ulps),
/// so that no pair within a threshold is ever reported beyond it.
inline constexpr double kSeparatingAxisSlack = 1e-9;

namespace separating_axis_detail {

template <int N>
Eigen::Vector3d centre(const Eigen::VectorXd& x, const std::array<int, N>& vertices) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int v : vertices) c += x.segment<3>(3 * v);
  return c / N;
}

/// min_j n·b_j − max_i n·a_i at the state x + t dx (dx == nullptr: at x), less the slack.
template <int NA, int NB>
double projected_gap(const Eigen::Vector3d& n, const Eigen::VectorXd& x, const Eigen::VectorXd* dx,
                     double t, const std::array<int, NA>& a, const std::array<int, NB>& b) {
  auto project = [&](int v) {
    const double p = n.dot(x.segment<3>(3 * v));
    return dx == nullptr ? p : p + t * n.dot(dx->segment<3>(3 * v));
  };
  double top = -INFINITY, bottom = INFINITY, scale = 0.0;
  for (int v : a) {
    const double p = project(v);
    top = std::max(top, p);
    scale = std::max(scale, std::abs(p));
  }
  for (int v : b) {
    const double p = project(v);
    bottom = std::min(bottom, p);
    scale = std::max(scale, std::abs(p));
  }
  return bottom - top - kSeparatingAxisSlack * scale;
}

}  // namespace separating_axis_detail

/// A lower bound on the distance between primitives a and b (vertex indices into x, 3 per
/// vertex) at x, given their centres there (the vertex means, which callers holding bounding
/// spheres already have); zero or negative when the axis does not separate them.
template <int NA, int NB>
double centre_axis_separation(const Eigen::VectorXd& x, const std::array<int, NA>& a,
                              const std::array<int, NB>& b, const Eigen::Vector3d& centre_a,
                              const Eigen::Vector3d& centre_b) {
  const Eigen::Vector3d axis = centre_b - centre_a;
  const double length = axis.norm();
  if (!(length > 0.0)) return 0.0;
  return separating_axis_detail::projected_gap<NA, NB>(axis / length, x, nullptr, 0.0, a, b);
}
template <int NA, int NB>
double centre_axis_separation(const Eigen::VectorXd& x, const std::array<int, NA>& a,
                              const std::array<int, NB>& b) {
  using separating_axis_detail::centre;
  return centre_axis_separation<NA, NB>(x, a, b, centre<NA>(x, a), centre<NB>(x, b));
}

/// A lower bound on their distance at every state of the path x + t dx, t in [0, 1] (the
/// axis through the centres at x, given or computed).
template <int NA, int NB>
double centre_axis_path_separation(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                                   const std::array<int, NA>& a, const std::array<int, NB>& b,
                                   const Eigen::Vector3d& centre_a,
                                   const Eigen::Vector3d& centre_b) {
  using separating_axis_detail::projected_gap;
  const Eigen::Vector3d axis = centre_b - centre_a;
  const double length = axis.norm();
  if (!(length > 0.0)) return 0.0;
  const Eigen::Vector3d n = axis / length;
  return std::min(projected_gap<NA, NB>(n, x, &dx, 0.0, a, b),
                  projected_gap<NA, NB>(n, x, &dx, 1.0, a, b));
}
template <int NA, int NB>
double centre_axis_path_separation(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                                   const std::array<int, NA>& a, const std::array<int, NB>& b) {
  using separating_axis_detail::centre;
  return centre_axis_path_separation<NA, NB>(x, dx, a, b, centre<NA>(x, a), centre<NB>(x, b));
}

}  // namespace modalfold
