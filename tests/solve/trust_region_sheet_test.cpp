#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/modes/strain_space_mode.h"
#include "core/solve/static_solver.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

/// A sheet folded by moving its rest angles along a strain-space mode, started from the
/// flat sheet plus the linear mode (far from equilibrium: the membrane stretched).
struct FoldProblem {
  Sheet sheet = testing::make_sheet(testing::square_mesh(8));
  Eigen::VectorXd rest, start;

  explicit FoldProblem(double fold_deg) {
    const LinearModes modes = testing::modes_of(sheet, 8);
    const Eigen::VectorXd u = modes.vectors.col(modes.rigid_mode_count);
    const double rate = hinge_angle_rate(sheet, u).cwiseAbs().maxCoeff();
    const double c = fold_deg * (std::numbers::pi / 180.0) / rate;
    rest = sheet.reference_rest_strains() + c * strain_space_mode(sheet, u);
    start = sheet.reference_positions() + c * u;
  }
};

SolveResult solve_with(const FoldProblem& problem, NewtonMethod method) {
  NewtonOptions options;
  options.max_iterations = 200;
  StaticSolver solver(problem.sheet, options, method);
  return solver.solve(problem.start, problem.rest);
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
