#include "core/contact/separating_axis.h"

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
  static std::mt19937 generator(7712u);
  return generator;
}
double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng()); }
Eigen::Vector3d random3(double scale) {
  return Eigen::Vector3d(uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale));
}

/// Four vertices (a point and a triangle, or two edges): some flat in one plane side by side,
/// as neighbours in a sheet are, some in general position; each with its own displacement.
struct Pair {
  Eigen::VectorXd x = Eigen::VectorXd(12), dx = Eigen::VectorXd(12);
  Eigen::Vector3d at(int i, double t) const { return x.segment<3>(3 * i) + t * dx.segment<3>(3 * i); }
};
Pair random_pair(bool flat) {
  Pair p;
  const Eigen::Vector3d offset = uniform(0.0, 2.0) * random3(1.0).normalized();
  const Eigen::Vector3d drift = random3(1.0);
  const double noise = uniform(0.0, 0.5);
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector3d v = random3(0.5) + (i >= 2 ? offset : Eigen::Vector3d::Zero());
    if (flat) v.z() = 0.0;
    p.x.segment<3>(3 * i) = v;
    p.dx.segment<3>(3 * i) = drift + noise * random3(1.0);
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

}  // namespace
}  // namespace modalfold
