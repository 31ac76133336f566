#include <gtest/gtest.h>

#include <cmath>

#include "solve/fold_problem.h"

namespace modalfold {
namespace {

using testing::FoldProblem;

/// The line search along the straight step, as the trust region was measured against (along
/// finite rotations it reaches the same energy in another image of the fold under the
/// square's symmetry).
SolveResult solve_with(const FoldProblem& problem, NewtonMethod method) {
  return testing::solve_with(problem, method, problem.start, false);
}

TEST(TrustRegionNewton, ReachesTheLineSearchMinimumOnASmallSheet) {
  const FoldProblem problem(20.0);
  const SolveResult line_search = solve_with(problem, NewtonMethod::kLineSearch);
  const SolveResult trust_region = solve_with(problem, NewtonMethod::kTrustRegion);
  ASSERT_TRUE(line_search.converged()) << solve_status_name(line_search.status);
  ASSERT_TRUE(trust_region.converged()) << solve_status_name(trust_region.status);
  EXPECT_TRUE(trust_region.stable);
  EXPECT_EQ(trust_region.stable, line_search.stable);
  EXPECT_LE(trust_region.residual, NewtonOptions{}.tolerance);
  EXPECT_NEAR(trust_region.energy, line_search.energy, 1e-9 * std::abs(line_search.energy));
  const double scale = problem.sheet.mean_edge_length();
  EXPECT_LT((trust_region.positions - line_search.positions).cwiseAbs().maxCoeff(), 1e-6 * scale);
}

TEST(TrustRegionNewton, IsDeterministic) {
  const FoldProblem problem(20.0);
  const SolveResult first = solve_with(problem, NewtonMethod::kTrustRegion);
  const SolveResult second = solve_with(problem, NewtonMethod::kTrustRegion);
  ASSERT_TRUE(first.converged());
  EXPECT_EQ(first.iterations, second.iterations);
  EXPECT_TRUE(first.positions == second.positions);
}

}  // namespace
}  // namespace modalfold
