#include <gtest/gtest.h>

#include <cmath>

#include "solve/fold_problem.h"

namespace modalfold {
namespace {

using testing::FoldProblem;

/// The first step of a fold: from the flat sheet, where the straight Newton step stretches
/// the membrane it rotates.
constexpr double kFirstStepDeg = 20.0;

/// The geodesic-accelerated solve of the problem's fold from `start`.
SolveResult curved_solve(const FoldProblem& problem, const Eigen::VectorXd& start) {
  return testing::solve_with(problem, NewtonMethod::kGeodesicAcceleration, start);
}

TEST(GeodesicAccelerationNewton, TakesTheFirstStepOffTheFlatSheetInFewerIterations) {
  const FoldProblem problem(kFirstStepDeg);
  const SolveResult straight =
      testing::solve_with(problem, NewtonMethod::kLineSearch, problem.flat, false);
  const SolveResult curved = curved_solve(problem, problem.flat);
  ASSERT_TRUE(straight.converged()) << solve_status_name(straight.status);
  ASSERT_TRUE(curved.converged()) << solve_status_name(curved.status);
  EXPECT_LT(curved.iterations, straight.iterations);
  EXPECT_TRUE(curved.stable);
  EXPECT_TRUE(straight.stable);
  EXPECT_LE(curved.residual, NewtonOptions{}.tolerance);
  // The same minimum's energy: from the flat start the two methods may settle in different
  // images of the fold under the square's symmetry (measured on this sheet: 49 against 66
  // iterations, energies equal to 1e-9, states two edges apart).
  EXPECT_NEAR(curved.energy, straight.energy, 1e-9 * std::abs(straight.energy));
}

TEST(GeodesicAccelerationNewton, ItsSolutionIsAStrictLocalMinimum) {
  // A fresh solve from the returned state has nothing left to do, and the state is stable.
  const FoldProblem problem(kFirstStepDeg);
  const SolveResult curved = curved_solve(problem, problem.flat);
  ASSERT_TRUE(curved.converged());
  const SolveResult again = curved_solve(problem, curved.positions);
  ASSERT_TRUE(again.converged());
  EXPECT_EQ(again.iterations, 0);
  EXPECT_TRUE(again.stable);
  EXPECT_TRUE(again.positions == curved.positions);
}

TEST(GeodesicAccelerationNewton, IsDeterministic) {
  const FoldProblem problem(kFirstStepDeg);
  const SolveResult first = curved_solve(problem, problem.flat);
  const SolveResult second = curved_solve(problem, problem.flat);
  ASSERT_TRUE(first.converged());
  EXPECT_EQ(first.iterations, second.iterations);
  EXPECT_TRUE(first.positions == second.positions);
  EXPECT_EQ(first.energy, second.energy);
}

}  // namespace
}  // namespace modalfold
