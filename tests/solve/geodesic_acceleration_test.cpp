#include "core/solve/geodesic_acceleration.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/solve/line_search.h"
#include "core/solve/newton_loop.h"

namespace modalfold {
namespace {

/// E = ½(1 − x)² + ½ k (y − c x²)²: a stiff term ("membrane") that vanishes along the curved
/// valley y = c x², a soft one ("bending") that pulls along it to the minimum (1, c). Its
/// gradient is cubic, as a membrane's is in the displacement.
struct CurvedValley {
  double stiffness = 1e4;
  double bend = 0.25;

  double energy(const Eigen::Vector2d& v) const {
    const double stretch = v.y() - bend * v.x() * v.x();
    return 0.5 * (1.0 - v.x()) * (1.0 - v.x()) + 0.5 * stiffness * stretch * stretch;
  }
  Eigen::Vector2d gradient(const Eigen::Vector2d& v) const {
    const double stretch = v.y() - bend * v.x() * v.x();
    return {-(1.0 - v.x()) - 2.0 * bend * stiffness * v.x() * stretch, stiffness * stretch};
  }
  Eigen::Matrix2d hessian(const Eigen::Vector2d& v) const {
    const double stretch = v.y() - bend * v.x() * v.x();
    const double cross = -2.0 * bend * stiffness * v.x();
    Eigen::Matrix2d h;
    h << 1.0 - 2.0 * bend * stiffness * stretch + cross * cross / stiffness, cross, cross,
        stiffness;
    return h;
  }
};

/// The acceleration of the step p from `at`, with the factor of the step's Hessian.
Eigen::VectorXd valley_acceleration(const CurvedValley& valley, const Eigen::Vector2d& at,
                                    const Eigen::VectorXd& g, const Eigen::VectorXd& p,
                                    const Eigen::LLT<Eigen::Matrix2d>& factor) {
  return geodesic_acceleration(
      g, p,
      [&](const Eigen::VectorXd& offset) -> Eigen::VectorXd {
        return valley.gradient(at + offset);
      },
      [&](const Eigen::VectorXd& rhs) -> Eigen::VectorXd { return factor.solve(rhs); });
}

/// Newton on the valley with Armijo backtracking, along the straight step or the curve.
class ValleyNewton final : public NewtonProblem {
 public:
  ValleyNewton(const CurvedValley& valley, bool accelerate)
      : valley_(valley), accelerate_(accelerate) {}

  NewtonMeasures evaluate(const Eigen::VectorXd& x) override {
    g_ = valley_.gradient(x);
    h_ = valley_.hessian(x);
    return {valley_.energy(x), g_.cwiseAbs().maxCoeff(), g_.norm()};
  }
  bool settle() override { return h_.llt().info() == Eigen::Success; }
  NewtonStep step(const Eigen::VectorXd& x, double energy) override {
    // A shift where the Hessian is indefinite (above the valley's floor), as the solvers do.
    double shift = 0.0;
    Eigen::LLT<Eigen::Matrix2d> factor(h_);
    while (factor.info() != Eigen::Success) {
      shift = shift == 0.0 ? 1e-8 * h_.diagonal().cwiseAbs().mean() : 10.0 * shift;
      factor.compute(h_ + shift * Eigen::Matrix2d::Identity());
    }
    const Eigen::VectorXd p = -factor.solve(g_);
    Eigen::VectorXd a;
    if (accelerate_) {
      a = valley_acceleration(valley_, x, g_, p, factor);
    }
    const LineSearchOutcome line =
        armijo_backtracking(NewtonOptions{}, energy, g_.dot(p), 1.0, [&](double alpha) {
          candidate_ = x + curvilinear_offset(p, a, alpha);
          return valley_.energy(candidate_);
        });
    NewtonStep out;
    out.accepted = line.accepted;
    out.stalled = !line.accepted;
    out.step_length = line.alpha;
    out.shift = shift;
    return out;
  }
  const Eigen::VectorXd& candidate() const override { return candidate_; }

 private:
  const CurvedValley& valley_;
  bool accelerate_;
  Eigen::Vector2d g_;
  Eigen::Matrix2d h_;
  Eigen::VectorXd candidate_;
};

constexpr double kTolerance = 1e-10;

SolveResult solve_valley(const CurvedValley& valley, bool accelerate, Eigen::Vector2d start) {
  ValleyNewton problem(valley, accelerate);
  return run_newton(problem, start, kTolerance, 500, {});
}

TEST(GeodesicAcceleration, IsTheValleysCurvatureAtItsFloor) {
  // At the origin the Newton step is p = (1, 0) along the valley's tangent; the curve that
  // keeps y = c x² has a = (0, 2c), and the central difference is exact for a cubic gradient.
  const CurvedValley valley;
  const Eigen::Vector2d origin(0.0, 0.0);
  const Eigen::VectorXd g = valley.gradient(origin);
  const Eigen::LLT<Eigen::Matrix2d> factor(valley.hessian(origin));
  const Eigen::VectorXd p = -factor.solve(g);
  const Eigen::VectorXd a = valley_acceleration(valley, origin, g, p, factor);
  ASSERT_EQ(a.size(), 2);
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(a.x(), 0.0, 1e-9);
  EXPECT_NEAR(a.y(), 2.0 * valley.bend, 1e-9);
  // The curve's end is the minimum itself.
  const Eigen::VectorXd end = origin + curvilinear_offset(p, a, 1.0);
  EXPECT_NEAR(end.x(), 1.0, 1e-9);
  EXPECT_NEAR(end.y(), valley.bend, 1e-9);
}

TEST(GeodesicAcceleration, IsRefusedWhenItIsNoLongerACorrection) {
  // A valley bent so hard that a is four times as long as p: the expansion is not to be
  // trusted.
  CurvedValley valley;
  valley.bend = 2.0;
  const Eigen::Vector2d origin(0.0, 0.0);
  const Eigen::VectorXd g = valley.gradient(origin);
  const Eigen::LLT<Eigen::Matrix2d> factor(valley.hessian(origin));
  const Eigen::VectorXd a = valley_acceleration(valley, origin, g, -factor.solve(g), factor);
  EXPECT_EQ(a.size(), 0);
  // So is one whose gradient cannot be evaluated off the state.
  const Eigen::VectorXd none = geodesic_acceleration(
      g, -factor.solve(g),
      [&](const Eigen::VectorXd& offset) -> Eigen::VectorXd {
        return Eigen::VectorXd::Constant(offset.size(), std::nan(""));
      },
      [&](const Eigen::VectorXd& rhs) -> Eigen::VectorXd { return factor.solve(rhs); });
  EXPECT_EQ(none.size(), 0);
}

TEST(GeodesicAcceleration, CurvedStepsReachTheValleysMinimumInFewerIterations) {
  const CurvedValley valley;
  for (const Eigen::Vector2d& start :
       {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(-1.5, 0.3), Eigen::Vector2d(2.5, 1.0)}) {
    const SolveResult straight = solve_valley(valley, false, start);
    const SolveResult curved = solve_valley(valley, true, start);
    ASSERT_TRUE(straight.converged()) << solve_status_name(straight.status);
    ASSERT_TRUE(curved.converged()) << solve_status_name(curved.status);
    EXPECT_TRUE(curved.stable);
    EXPECT_LT(curved.iterations, straight.iterations) << start.transpose();
    EXPECT_NEAR(curved.positions[0], 1.0, 1e-8);
    EXPECT_NEAR(curved.positions[1], valley.bend, 1e-8);
    EXPECT_NEAR(curved.energy, straight.energy, 1e-14);
  }
}

}  // namespace
}  // namespace modalfold
