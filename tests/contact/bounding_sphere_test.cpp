#include "core/contact/bounding_sphere.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

#include "core/contact/edge_edge_distance.h"
#include "core/contact/point_triangle_distance.h"

namespace modalfold {
namespace {

constexpr int kTrials = 4000;
/// Path states sampled per trial for the brute-force distance along the path.
constexpr int kPathSamples = 64;

std::mt19937& rng() {
  static std::mt19937 generator(20261214u);
  return generator;
}
double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng()); }
Eigen::Vector3d random3(double scale) {
  return Eigen::Vector3d(uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale));
}

/// Four vertices (a point and a triangle, or two edges) near each other, each with its own
/// displacement: a shared drift, a rotation-like shear and noise, at scales from touching to
/// well apart.
struct Pair {
  Eigen::VectorXd x = Eigen::VectorXd(12), dx = Eigen::VectorXd(12);
  Eigen::Vector3d at(int i, double t) const { return x.segment<3>(3 * i) + t * dx.segment<3>(3 * i); }
};
Pair random_pair() {
  Pair p;
  const double separation = uniform(0.0, 3.0);
  const Eigen::Vector3d offset = separation * random3(1.0).normalized();
  const Eigen::Vector3d drift = random3(2.0);
  const double noise = uniform(0.0, 1.0);
  for (int i = 0; i < 4; ++i) {
    p.x.segment<3>(3 * i) = random3(0.5) + (i >= 2 ? offset : Eigen::Vector3d::Zero());
    p.dx.segment<3>(3 * i) = drift + noise * random3(1.0);
  }
  return p;
}

TEST(MovingSphere, HoldsEveryPointOfThePrimitiveAlongThePath) {
  for (int trial = 0; trial < kTrials; ++trial) {
    const Pair p = random_pair();
    const MovingSphere s = moving_sphere<3>(p.x, p.dx, {0, 1, 2});
    for (int k = 0; k <= kPathSamples; ++k) {
      const double t = static_cast<double>(k) / kPathSamples;
      double w0 = uniform(0.0, 1.0), w1 = uniform(0.0, 1.0 - w0);
      const Eigen::Vector3d point = w0 * p.at(0, t) + w1 * p.at(1, t) + (1.0 - w0 - w1) * p.at(2, t);
      EXPECT_LE((point - (s.center + t * s.motion)).norm(), s.radius + t * s.spread);
    }
  }
}

/// Whenever the filter says a pair stays farther apart than a gap, the exact distance at every
/// sampled path state is larger; and the filter does clear most well-separated pairs (it is
/// not vacuously false).
TEST(MovingSphere, PathFartherThanIsConservativeForBothPairKinds) {
  int cleared = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Pair p = random_pair();
    const double gap = uniform(0.0, 0.5);
    const bool edges = trial % 2 == 1;
    const bool far =
        edges ? path_farther_than(moving_sphere<2>(p.x, p.dx, {0, 1}),
                                  moving_sphere<2>(p.x, p.dx, {2, 3}), gap)
              : path_farther_than(moving_sphere<1>(p.x, p.dx, {0}),
                                  moving_sphere<3>(p.x, p.dx, {1, 2, 3}), gap);
    double closest2 = 1e300;
    for (int k = 0; k <= kPathSamples; ++k) {
      const double t = static_cast<double>(k) / kPathSamples;
      closest2 = std::min(closest2, edges ? edge_edge_distance(p.at(0, t), p.at(1, t), p.at(2, t), p.at(3, t))
                                          : point_triangle_distance(p.at(0, t), p.at(1, t), p.at(2, t), p.at(3, t)));
    }
    if (far) {
      ++cleared;
      EXPECT_GT(std::sqrt(closest2), gap) << "trial " << trial;
    }
  }
  EXPECT_GT(cleared, kTrials / 10);
}

TEST(MovingSphere, RigidlyMovingPairsKeepTheirSphereDistance) {
  // A common displacement moves both centres alike: the filter sees the distance at rest.
  Pair p = random_pair();
  const Eigen::Vector3d drift(5.0, -3.0, 2.0);
  for (int i = 0; i < 4; ++i) p.dx.segment<3>(3 * i) = drift;
  const MovingSphere a = moving_sphere<2>(p.x, p.dx, {0, 1});
  const MovingSphere b = moving_sphere<2>(p.x, p.dx, {2, 3});
  EXPECT_EQ(a.spread, 0.0);
  const double sphere_gap = (a.center - b.center).norm() - a.radius - b.radius;
  if (sphere_gap > 0.0) {
    EXPECT_TRUE(path_farther_than(a, b, 0.99 * sphere_gap));
    EXPECT_FALSE(path_farther_than(a, b, 1.01 * sphere_gap));
  }
}

TEST(MovingSphereCache, ComputesEachSphereOncePerPathAndAgainForTheNext) {
  Pair p = random_pair();
  MovingSphereCache<2> cache;
  cache.reset(2);
  const MovingSphere first = cache.get(0, p.x, p.dx, {0, 1});
  const Eigen::VectorXd moved_x = p.x.array() + 1.0;
  // Same path: the cached sphere, whatever is passed.
  EXPECT_EQ(cache.get(0, moved_x, p.dx, {0, 1}).center, first.center);
  cache.reset(2);
  // A new path: computed afresh.
  EXPECT_EQ(cache.get(0, moved_x, p.dx, {0, 1}).center, moving_sphere<2>(moved_x, p.dx, {0, 1}).center);
  // Resized for another mesh.
  cache.reset(3);
  EXPECT_EQ(cache.get(2, p.x, p.dx, {2, 3}).center, moving_sphere<2>(p.x, p.dx, {2, 3}).center);
}

}  // namespace
}  // namespace modalfold
