#pragma once
/// Bounding spheres of contact primitives, for conservative filters that skip exact distance
/// work on pairs that are certainly farther apart than a threshold.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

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

/// A primitive moving on the straight path x + t dx, t in [0, 1]: at every t its points lie
/// within radius + t · spread of center + t · motion (each point is a convex combination of
/// the vertices, which sit within `radius` of the mean at t = 0 and whose displacements lie
/// within `spread` of the mean displacement `motion`).
struct MovingSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d motion = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double spread = 0.0;
};

template <int N>
MovingSphere moving_sphere(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                           const std::array<int, N>& vertices) {
  MovingSphere out;
  for (int v : vertices) {
    out.center += x.segment<3>(3 * v);
    out.motion += dx.segment<3>(3 * v);
  }
  out.center /= N;
  out.motion /= N;
  double r2 = 0.0, s2 = 0.0;
  for (int v : vertices) {
    r2 = std::max(r2, (x.segment<3>(3 * v) - out.center).squaredNorm());
    s2 = std::max(s2, (dx.segment<3>(3 * v) - out.motion).squaredNorm());
  }
  out.radius = std::sqrt(r2) * (1.0 + kBoundingSphereSlack);
  out.spread = std::sqrt(s2) * (1.0 + kBoundingSphereSlack);
  return out;
}

/// Whether every point of a stays farther than `gap` from every point of b at every t of the
/// path: the centres' relative path Δc + t Δw passes the origin no closer than the radii and
/// spreads (at their largest, t = 1) plus `gap`.
inline bool path_farther_than(const MovingSphere& a, const MovingSphere& b, double gap) {
  const Eigen::Vector3d start = a.center - b.center;
  const Eigen::Vector3d relative = a.motion - b.motion;
  const double relative2 = relative.squaredNorm();
  const double t = relative2 > 0.0 ? std::clamp(-start.dot(relative) / relative2, 0.0, 1.0) : 0.0;
  const double reach = a.radius + b.radius + a.spread + b.spread + gap;
  return (start + t * relative).squaredNorm() > reach * reach * (1.0 + kBoundingSphereSlack);
}

/// Moving spheres of one kind of primitive (N vertices each) for one path, each computed at
/// its first use: a swept search's pairs share their primitives many times over, and a short
/// list of pairs should not pay for the spheres of the whole mesh.
template <int N>
class MovingSphereCache {
 public:
  /// Forgets every sphere: the next uses are for a new path over `count` primitives.
  void reset(size_t count) {
    if (stamps_.size() != count) {
      spheres_.assign(count, MovingSphere{});
      stamps_.assign(count, 0);
      path_ = 0;
    }
    if (++path_ == 0) {  // the counter wrapped: stamps of old paths could match again
      std::fill(stamps_.begin(), stamps_.end(), 0);
      path_ = 1;
    }
  }
  const MovingSphere& get(int primitive, const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                          const std::array<int, N>& vertices) {
    const size_t i = static_cast<size_t>(primitive);
    if (stamps_[i] != path_) {
      spheres_[i] = moving_sphere<N>(x, dx, vertices);
      stamps_[i] = path_;
    }
    return spheres_[i];
  }

 private:
  std::vector<MovingSphere> spheres_;
  std::vector<std::uint32_t> stamps_;
  std::uint32_t path_ = 0;
};

}  // namespace modalfold
