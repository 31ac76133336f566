/// Conservative pair filters of the contact term: moving bounding spheres (bounding_sphere.h)
/// and the axis through the centres (separating_axis.h), against exact distances.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

#include "core/contact/ccd/bounding_sphere.h"
#include "core/contact/ccd/separating_axis.h"
#include "core/contact/distance/edge_edge_distance.h"
#include "core/contact/distance/point_triangle_distance.h"

namespace modalfold {
namespace {

constexpr int kTrials = 4000;
/// Path states sampled per trial for the brute-force distance along the path.
constexpr int kPathSamples = 64;

std::mt19937& filter_rng() {
  static std::mt19937 generator(7712u);
  return generator;
}
double filter_uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(filter_rng());
}
Eigen::Vector3d filter_random3(double scale) {
  return Eigen::Vector3d(filter_uniform(-scale, scale), filter_uniform(-scale, scale),
                         filter_uniform(-scale, scale));
}

/// Four vertices (a point and a triangle, or two edges): some flat in one plane side by side,
/// as neighbours in a sheet are, some in general position; each with its own displacement.
struct Pair {
  Eigen::VectorXd x = Eigen::VectorXd(12), dx = Eigen::VectorXd(12);
  Eigen::Vector3d at(int i, double t) const {
    return x.segment<3>(3 * i) + t * dx.segment<3>(3 * i);
  }
};
Pair random_pair(bool flat) {
  Pair p;
  const Eigen::Vector3d offset = filter_uniform(0.0, 2.0) * filter_random3(1.0).normalized();
  const Eigen::Vector3d drift = filter_random3(1.0);
  const double noise = filter_uniform(0.0, 0.5);
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector3d v = filter_random3(0.5) + (i >= 2 ? offset : Eigen::Vector3d::Zero());
    if (flat) v.z() = 0.0;
    p.x.segment<3>(3 * i) = v;
    p.dx.segment<3>(3 * i) = drift + noise * filter_random3(1.0);
  }
  return p;
}

double exact_distance(const Pair& p, bool edges, double t) {
  return std::sqrt(edges ? edge_edge_distance(p.at(0, t), p.at(1, t), p.at(2, t), p.at(3, t))
                         : point_triangle_distance(p.at(0, t), p.at(1, t), p.at(2, t), p.at(3, t)));
}

double bound_at_rest(const Pair& p, bool edges) {
  return edges ? centre_axis_separation<2, 2>(p.x, {0, 1}, {2, 3})
               : centre_axis_separation<1, 3>(p.x, {0}, {1, 2, 3});
}

double bound_on_path(const Pair& p, bool edges) {
  return edges ? centre_axis_path_separation<2, 2>(p.x, p.dx, {0, 1}, {2, 3})
               : centre_axis_path_separation<1, 3>(p.x, p.dx, {0}, {1, 2, 3});
}

TEST(SeparatingAxis, BoundsTheDistanceFromBelowForBothPairKinds) {
  int positive = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const bool edges = trial % 2 == 1;
    const Pair p = random_pair(trial % 4 < 2);
    const double bound = bound_at_rest(p, edges);
    EXPECT_LE(bound, exact_distance(p, edges, 0.0)) << "trial " << trial;
    positive += bound > 0.0;
  }
  EXPECT_GT(positive, kTrials / 4);  // the axis separates many pairs, not none
}

TEST(SeparatingAxis, PathBoundHoldsAtEverySampledStateOfThePath) {
  int positive = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const bool edges = trial % 2 == 1;
    const Pair p = random_pair(trial % 4 < 2);
    const double bound = bound_on_path(p, edges);
    for (int k = 0; k <= kPathSamples; ++k) {
      const double t = static_cast<double>(k) / kPathSamples;
      EXPECT_LE(bound, exact_distance(p, edges, t)) << "trial " << trial << " t " << t;
    }
    positive += bound > 0.0;
  }
  EXPECT_GT(positive, kTrials / 10);
}

TEST(SeparatingAxis, ParallelEdgesSideBySideAreTheirSpacingApart) {
  // Two unit edges along x, 0.3 apart in y: their bounding spheres (radius 0.5 each) overlap,
  // the axis through the centres gives the spacing itself.
  Eigen::VectorXd x(12);
  x << 0, 0, 0, 1, 0, 0, 0, 0.3, 0, 1, 0.3, 0;
  const double edges = centre_axis_separation<2, 2>(x, {0, 1}, {2, 3});
  EXPECT_NEAR(edges, 0.3, 1e-9);
  // A point beside a triangle's edge, in its plane: the gap to that edge.
  Eigen::VectorXd y(12);
  y << 0.5, -0.4, 0, 0, 0, 0, 1, 0, 0, 0.5, 1, 0;
  const double point = centre_axis_separation<1, 3>(y, {0}, {1, 2, 3});
  EXPECT_GT(point, 0.3);
  EXPECT_LE(point, 0.4);
}

TEST(SeparatingAxis, PathBoundIsTheSmallerEnd) {
  // Edges approaching each other head on: the bound at the path's end is the spacing left.
  Eigen::VectorXd x(12), dx = Eigen::VectorXd::Zero(12);
  x << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0;
  dx[7] = dx[10] = -0.6;
  const double approaching = centre_axis_path_separation<2, 2>(x, dx, {0, 1}, {2, 3});
  EXPECT_NEAR(approaching, 0.4, 1e-9);
  // Coincident centres give no axis and no bound.
  Eigen::VectorXd same(12);
  same << 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0;
  const double none = centre_axis_separation<2, 2>(same, {0, 1}, {2, 3});
  EXPECT_EQ(none, 0.0);
}

TEST(MovingSphere, HoldsEveryPointOfThePrimitiveAlongThePath) {
  for (int trial = 0; trial < kTrials; ++trial) {
    const Pair p = random_pair(false);
    const MovingSphere s = moving_sphere<3>(p.x, p.dx, {0, 1, 2});
    for (int k = 0; k <= kPathSamples; ++k) {
      const double t = static_cast<double>(k) / kPathSamples;
      double w0 = filter_uniform(0.0, 1.0), w1 = filter_uniform(0.0, 1.0 - w0);
      const Eigen::Vector3d point =
          w0 * p.at(0, t) + w1 * p.at(1, t) + (1.0 - w0 - w1) * p.at(2, t);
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
    const Pair p = random_pair(false);
    const double gap = filter_uniform(0.0, 0.5);
    const bool edges = trial % 2 == 1;
    const bool far = edges ? path_farther_than(moving_sphere<2>(p.x, p.dx, {0, 1}),
                                               moving_sphere<2>(p.x, p.dx, {2, 3}), gap)
                           : path_farther_than(moving_sphere<1>(p.x, p.dx, {0}),
                                               moving_sphere<3>(p.x, p.dx, {1, 2, 3}), gap);
    double closest2 = 1e300;
    for (int k = 0; k <= kPathSamples; ++k) {
      const double t = static_cast<double>(k) / kPathSamples;
      closest2 =
          std::min(closest2,
                   edges ? edge_edge_distance(p.at(0, t), p.at(1, t), p.at(2, t), p.at(3, t))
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
  // Two unit edges 3 apart, carried along by one displacement: the filter sees the gap at
  // rest between their spheres (3 − 0.5 − 0.5 = 2), however far they travel.
  Pair p;
  p.x << 0, 0, 0, 1, 0, 0, 0, 3, 0, 1, 3, 0;
  for (int i = 0; i < 4; ++i) p.dx.segment<3>(3 * i) = Eigen::Vector3d(5.0, -3.0, 2.0);
  const MovingSphere a = moving_sphere<2>(p.x, p.dx, {0, 1});
  const MovingSphere b = moving_sphere<2>(p.x, p.dx, {2, 3});
  EXPECT_EQ(a.spread, 0.0);
  EXPECT_TRUE(path_farther_than(a, b, 1.99));
  EXPECT_FALSE(path_farther_than(a, b, 2.01));
}

TEST(MovingSphereCache, ComputesEachSphereOncePerPathAndAgainForTheNext) {
  Pair p = random_pair(false);
  MovingSphereCache<2> cache;
  cache.reset(2);
  const MovingSphere first = cache.get(0, p.x, p.dx, {0, 1});
  const Eigen::VectorXd moved_x = p.x.array() + 1.0;
  // Same path: the cached sphere, whatever is passed.
  EXPECT_EQ(cache.get(0, moved_x, p.dx, {0, 1}).center, first.center);
  cache.reset(2);
  // A new path: computed afresh.
  EXPECT_EQ(cache.get(0, moved_x, p.dx, {0, 1}).center,
            moving_sphere<2>(moved_x, p.dx, {0, 1}).center);
  // Resized for another mesh.
  cache.reset(3);
  EXPECT_EQ(cache.get(2, p.x, p.dx, {2, 3}).center, moving_sphere<2>(p.x, p.dx, {2, 3}).center);
}

}  // namespace
}  // namespace modalfold
