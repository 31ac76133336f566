#include <gtest/gtest.h>

#include <cmath>

#include "solve/fold_problem.h"

namespace modalfold {
namespace {

using testing::FoldProblem;

/// The first step of a fold: from the flat sheet, where the straight Newton step stretches
/// the membrane it rotates.
constexpr double kFirstFoldDeg = 20.0;

SolveResult solve_from_flat(const FoldProblem& problem, bool follow_rotations) {
  return testing::solve_with(problem, NewtonMethod::kLineSearch, problem.flat, follow_rotations);
}

TEST(RotationFollowingNewton, TakesTheFirstStepOffTheFlatSheetInFewerIterations) {
  const FoldProblem problem(kFirstFoldDeg);
  const SolveResult straight = solve_from_flat(problem, false);
  const SolveResult followed = solve_from_flat(problem, true);
  ASSERT_TRUE(straight.converged()) << solve_status_name(straight.status);
  ASSERT_TRUE(followed.converged()) << solve_status_name(followed.status);
  EXPECT_LT(followed.iterations, straight.iterations);
  EXPECT_TRUE(followed.stable);
  EXPECT_LE(followed.residual, NewtonOptions{}.tolerance);
  // The same minimum: a curved path changes how the solve gets there, not where it ends.
  EXPECT_NEAR(followed.energy, straight.energy, 1e-9 * std::abs(straight.energy));
}

TEST(RotationFollowingNewton, ItsSolutionIsAStrictLocalMinimum) {
  const FoldProblem problem(kFirstFoldDeg);
  const SolveResult followed = solve_from_flat(problem, true);
  ASSERT_TRUE(followed.converged());
  const SolveResult again =
      testing::solve_with(problem, NewtonMethod::kLineSearch, followed.positions, false);
  ASSERT_TRUE(again.converged());
  EXPECT_EQ(again.iterations, 0);
  EXPECT_TRUE(again.stable);
}

TEST(RotationFollowingNewton, IsDeterministic) {
  const FoldProblem problem(kFirstFoldDeg);
  const SolveResult first = solve_from_flat(problem, true);
  const SolveResult second = solve_from_flat(problem, true);
  ASSERT_TRUE(first.converged());
  EXPECT_EQ(first.iterations, second.iterations);
  EXPECT_TRUE(first.positions == second.positions);
}

}  // namespace
}  // namespace modalfold
