#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <set>

#include "contact_test_util.h"
#include "core/contact/distance/edge_edge_distance.h"
#include "core/contact/distance/point_edge_distance.h"
#include "core/contact/distance/point_triangle_distance.h"

namespace modalfold {
namespace {

using testing::brute_edge_edge;
using testing::brute_point_triangle;
using testing::gradient_error;
using testing::hessian_error;
using testing::of_stacked4;
using testing::random_vector;
using testing::split4;

constexpr double kFdStep = 1e-6;
constexpr double kFdTolerance = 1e-6;
/// The pattern search finds each minimum to ~1e-15 in the parameters: its squared distance
/// agrees with the exact one to round-off, relative to 1 + the distance.
constexpr double kBruteTolerance = 1e-10;

void expect_matches_brute(double exact, double brute, int trial) {
  EXPECT_NEAR(exact, brute, kBruteTolerance * (1.0 + brute)) << trial;
}

std::mt19937& distance_rng() {
  static std::mt19937 generator(7031u);
  return generator;
}

double distance_uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(distance_rng());
}

/// A random triangle of unit scale and a point around it, so that every region occurs.
Eigen::VectorXd random_point_triangle() {
  Eigen::VectorXd x(12);
  x.segment<9>(3) = random_vector(9, 1.0, distance_rng());
  const Eigen::Vector3d t0 = x.segment<3>(3), e0 = x.segment<3>(6) - t0, e1 = x.segment<3>(9) - t0;
  const Eigen::Vector3d n = e0.cross(e1).normalized();
  x.segment<3>(0) = t0 + distance_uniform(-1.0, 2.0) * e0 + distance_uniform(-1.0, 2.0) * e1 +
                    distance_uniform(-1.0, 1.0) * n;
  return x;
}

/// Two random segments; with probability 1/4 nearly parallel (angle 10^-k), and 1/8 exactly.
Eigen::VectorXd random_edge_pair() {
  Eigen::VectorXd x = random_vector(12, 1.0, distance_rng());
  const double kind = distance_uniform(0.0, 1.0);
  if (kind < 0.375) {
    const Eigen::Vector3d a = x.segment<3>(3) - x.segment<3>(0);
    Eigen::Vector3d tilt = random_vector(3, 1.0, distance_rng());
    tilt -= tilt.dot(a) / a.squaredNorm() * a;
    const double angle = kind < 0.125 ? 0.0 : std::pow(10.0, -distance_uniform(1.0, 8.0));
    const Eigen::Vector3d b =
        distance_uniform(0.3, 1.5) * (a + angle * a.norm() * tilt.normalized());
    x.segment<3>(6) = x.segment<3>(0) + distance_uniform(-1.0, 1.0) * a +
                      0.3 * random_vector(3, 1.0, distance_rng());
    x.segment<3>(9) = x.segment<3>(6) + (distance_uniform(0.0, 1.0) < 0.5 ? b : -b);
  }
  return x;
}

TEST(PointTriangleDistance, MatchesBruteForceInEveryRegion) {
  std::set<PointTriangleDistanceType> seen;
  for (int trial = 0; trial < 400; ++trial) {
    const auto [p, t0, t1, t2] = split4(random_point_triangle());
    const double exact = point_triangle_distance(p, t0, t1, t2);
    const double brute = brute_point_triangle(p, t0, t1, t2);
    expect_matches_brute(exact, brute, trial);
    EXPECT_LE(exact, brute + 1e-14) << trial;
    seen.insert(point_triangle_distance_type(p, t0, t1, t2));
  }
  EXPECT_EQ(seen.size(), 7u);
}

TEST(PointTriangleDistance, DerivativesMatchFiniteDifferencesInEveryRegion) {
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd x = random_point_triangle();
    const auto [p, t0, t1, t2] = split4(x);
    const PointTriangleDistanceType type = point_triangle_distance_type(p, t0, t1, t2);
    const auto f =
        of_stacked4([&](const auto&... v) { return point_triangle_distance(v..., type); });
    const auto g = of_stacked4<Eigen::VectorXd>(
        [&](const auto&... v) { return point_triangle_distance_gradient(v..., type); });
    EXPECT_LE(gradient_error(f, x, g(x), kFdStep), kFdTolerance) << trial << " type " << int(type);
    EXPECT_LE(hessian_error(g, x, point_triangle_distance_hessian(p, t0, t1, t2, type), kFdStep),
              kFdTolerance)
        << trial << " type " << int(type);
    EXPECT_EQ(point_triangle_distance(p, t0, t1, t2), point_triangle_distance(p, t0, t1, t2, type));
  }
}

TEST(PointTriangleDistance, GradientIsContinuousAlongSweepsThroughAllRegions) {
  // A point sweeping on a line that passes over the face, an edge region and a vertex region.
  const Eigen::Vector3d t0(0, 0, 0), t1(1, 0, 0), t2(0.2, 0.9, 0);
  std::set<PointTriangleDistanceType> seen;
  for (const Eigen::Vector3d& dir : {Eigen::Vector3d(1, 0.3, 0.05), Eigen::Vector3d(-0.4, 1, -0.02),
                                     Eigen::Vector3d(1, 1, 0.1)}) {
    const Eigen::Vector3d start = Eigen::Vector3d(-0.6, -0.4, 0.3) - 0.2 * dir;
    Eigen::VectorXd previous_gradient;
    const int samples = 2000;
    for (int k = 0; k <= samples; ++k) {
      const Eigen::Vector3d p = start + (2.0 * k / samples) * dir;
      seen.insert(point_triangle_distance_type(p, t0, t1, t2));
      Eigen::VectorXd x(12);
      x << p, t0, t1, t2;
      const Eigen::VectorXd g = point_triangle_distance_gradient(p, t0, t1, t2);
      const auto f = of_stacked4([](const auto&... v) { return point_triangle_distance(v...); });
      if (k % 50 == 0) {
        EXPECT_LE(gradient_error(f, x, g, kFdStep), 1e-5) << k;
      }
      if (previous_gradient.size() > 0) {
        // C¹: consecutive samples 1e-3 apart differ by O(1e-3) at most, no jumps.
        EXPECT_LE((g - previous_gradient).norm(), 1e-2) << k;
      }
      previous_gradient = g;
    }
  }
  EXPECT_GE(seen.size(), 5u);
}

TEST(PointTriangleDistance, NearDegenerateConfigurations) {
  // Point almost on the plane, on the face and just outside an edge.
  const Eigen::Vector3d t0(0, 0, 0), t1(1, 0, 0), t2(0, 1, 0);
  for (double height : {1e-3, 1e-6, 1e-9}) {
    const Eigen::Vector3d inside(0.3, 0.3, height), outside(0.5, -1e-7, height);
    EXPECT_NEAR(point_triangle_distance(inside, t0, t1, t2), height * height,
                1e-12 * height * height);
    EXPECT_NEAR(point_triangle_distance(outside, t0, t1, t2), height * height + 1e-14,
                1e-12 * (height * height + 1e-14));
  }
  // A sliver triangle (angle ~1e-9) is measured through its edges.
  const Eigen::Vector3d s0(0, 0, 0), s1(1, 0, 0), s2(0.5, 1e-9, 0);
  const Eigen::Vector3d p(0.5, 0.3, 0.2);
  EXPECT_NEAR(point_triangle_distance(p, s0, s1, s2), brute_point_triangle(p, s0, s1, s2), 1e-10);
  // Scale and rigid-motion invariance.
  const Eigen::Matrix3d R = testing::random_rotation(distance_rng());
  const Eigen::Vector3d shift(3, -2, 7);
  for (int trial = 0; trial < 50; ++trial) {
    const auto [q, a, b, c] = split4(random_point_triangle());
    const double d = point_triangle_distance(q, a, b, c);
    EXPECT_NEAR(point_triangle_distance(R * q + shift, R * a + shift, R * b + shift, R * c + shift),
                d, 1e-12 * (1 + d));
    EXPECT_NEAR(point_triangle_distance(1e-6 * q, 1e-6 * a, 1e-6 * b, 1e-6 * c), 1e-12 * d,
                1e-22 * (1 + d));
  }
}

TEST(PointEdgeDistance, MatchesBruteForceAndFiniteDifferences) {
  std::set<PointEdgeDistanceType> seen;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd x = random_vector(9, 1.0, distance_rng());
    const Eigen::Vector3d p = x.segment<3>(0), e0 = x.segment<3>(3), e1 = x.segment<3>(6);
    const double brute = testing::brute_point_segment(p, e0, e1);
    expect_matches_brute(point_edge_distance(p, e0, e1), brute, trial);
    seen.insert(point_edge_distance_type(p, e0, e1));
    auto f = [&](const Eigen::VectorXd& y) {
      return point_edge_distance(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6));
    };
    auto g = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
      return point_edge_distance_gradient(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6));
    };
    EXPECT_LE(gradient_error(f, x, g(x), kFdStep), kFdTolerance);
    EXPECT_LE(hessian_error(g, x, point_edge_distance_hessian(p, e0, e1), kFdStep), kFdTolerance);
  }
  EXPECT_EQ(seen.size(), 3u);
  // Point–point derivatives.
  const Eigen::VectorXd y = random_vector(6, 1.0, distance_rng());
  auto f = [](const Eigen::VectorXd& z) { return point_point_distance(z.head<3>(), z.tail<3>()); };
  auto g = [](const Eigen::VectorXd& z) -> Eigen::VectorXd {
    return point_point_distance_gradient(z.head<3>(), z.tail<3>());
  };
  EXPECT_LE(gradient_error(f, y, g(y), kFdStep), kFdTolerance);
  EXPECT_LE(hessian_error(g, y, point_point_distance_hessian(y.head<3>(), y.tail<3>()), kFdStep),
            kFdTolerance);
}

TEST(EdgeEdgeDistance, MatchesBruteForceInEveryCaseIncludingParallel) {
  std::set<EdgeEdgeDistanceType> seen;
  for (int trial = 0; trial < 600; ++trial) {
    const auto [a0, a1, b0, b1] = split4(random_edge_pair());
    expect_matches_brute(edge_edge_distance(a0, a1, b0, b1), brute_edge_edge(a0, a1, b0, b1),
                         trial);
    seen.insert(edge_edge_distance_type(a0, a1, b0, b1));
  }
  EXPECT_EQ(seen.size(), 9u);
  // Exactly parallel, overlapping: the gap between the lines.
  const Eigen::Vector3d a0(0, 0, 0), a1(1, 0, 0), b0(0.3, 0.2, 0.1), b1(1.7, 0.2, 0.1);
  EXPECT_NEAR(edge_edge_distance(a0, a1, b0, b1), 0.05, 1e-15);
  // Crossing at a point: zero.
  EXPECT_NEAR(edge_edge_distance(a0, a1, Eigen::Vector3d(0.5, -1, 0), Eigen::Vector3d(0.5, 1, 0)),
              0.0, 1e-30);
}

TEST(EdgeEdgeDistance, DerivativesMatchFiniteDifferencesInEveryCase) {
  int checked = 0;
  for (int trial = 0; trial < 400 && checked < 200; ++trial) {
    const Eigen::VectorXd x = random_edge_pair();
    const auto [a0, a1, b0, b1] = split4(x);
    // Finite differences need the formula to be well conditioned at the step: skip angles
    // below 1e-3 here (the mollified barrier test covers them).
    const double sin2 = (a1 - a0).cross(b1 - b0).squaredNorm() /
                        ((a1 - a0).squaredNorm() * (b1 - b0).squaredNorm());
    const EdgeEdgeDistanceType type = edge_edge_distance_type(a0, a1, b0, b1);
    if (type == EdgeEdgeDistanceType::kEA_EB && sin2 < 1e-6) continue;
    ++checked;
    const auto f = of_stacked4([&](const auto&... v) { return edge_edge_distance(v..., type); });
    const auto g = of_stacked4<Eigen::VectorXd>(
        [&](const auto&... v) { return edge_edge_distance_gradient(v..., type); });
    EXPECT_LE(gradient_error(f, x, g(x), kFdStep), kFdTolerance) << trial << " type " << int(type);
    EXPECT_LE(hessian_error(g, x, edge_edge_distance_hessian(a0, a1, b0, b1, type), 1e-7),
              kFdTolerance)
        << trial << " type " << int(type) << " sin2 " << sin2;
  }
  EXPECT_GE(checked, 150);
}

TEST(EdgeEdgeDistance, ContinuousThroughTheParallelSwitch) {
  // Rotating eb about the common normal through parallel: the distance (from the line–line
  // case to the endpoint cases and back) changes continuously.
  const Eigen::Vector3d a0(0, 0, 0), a1(1, 0, 0);
  double previous = -1.0;
  for (int k = -200; k <= 200; ++k) {
    const double angle = 1e-9 * k;
    const Eigen::Vector3d dir(std::cos(angle), std::sin(angle), 0.0);
    const Eigen::Vector3d b0 = Eigen::Vector3d(0.5, 0.0, 0.1) - 0.4 * dir,
                          b1 = Eigen::Vector3d(0.5, 0.0, 0.1) + 0.4 * dir;
    const double d = edge_edge_distance(a0, a1, b0, b1);
    EXPECT_NEAR(d, 0.01, 1e-12);
    if (previous >= 0.0) {
      EXPECT_NEAR(d, previous, 1e-13);
    }
    previous = d;
  }
}

}  // namespace
}  // namespace modalfold
