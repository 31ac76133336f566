/// The first step off a flat sheet starts at the flat sheet, not along the tangent (the
/// linear mode, which stretches the membrane): fewer Newton iterations to the same minimum.

#include <gtest/gtest.h>

#include "core/folding/extrapolation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "core/solve/static_solver.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

/// The main job's first step: 9 linearised degrees, a tenth of its 90.
constexpr double kFirstStepDeg = 9.0;

struct FirstStep : ::testing::TestWithParam<int> {
  static void SetUpTestSuite() {
    sheet = new Sheet(testing::make_sheet(testing::example_mesh("square20x20.obj")));
    modes = new LinearModes(testing::modes_of(*sheet, 12));
  }
  static void TearDownTestSuite() {
    delete modes;
    delete sheet;
  }
  static ExtrapolationResult first_step(int mode, bool tangent_off_flat) {
    ExtrapolationRequest request;
    request.modes = {{mode, 1.0}};
    request.max_linearised_fold_angle_deg = kFirstStepDeg;
    request.steps = 1;
    request.tangent_predictor_off_flat = tangent_off_flat;
    // The straight line search, for which the flat start was measured and chosen: along
    // finite rotations (the default) the two starts cost about the same on a first step
    // (20x20 mode 6: 34 against 33), and the flat start wins over whole folds (fold_bench:
    // the main job 304 against 1348 iterations).
    request.newton.follow_rotations = false;
    auto result = extrapolate(*sheet, *modes, request);
    EXPECT_TRUE(result.ok()) << result.status().to_string();
    EXPECT_TRUE(result->completed) << result->failure.to_string();
    EXPECT_EQ(result->steps.size(), 1u);
    return std::move(result).value();
  }
  static Sheet* sheet;
  static LinearModes* modes;
};
Sheet* FirstStep::sheet = nullptr;
LinearModes* FirstStep::modes = nullptr;

TEST_P(FirstStep, FromTheFlatSheetTakesFewerIterationsToAMinimumNoHigher) {
  const ExtrapolationResult flat = first_step(GetParam(), false);
  const ExtrapolationResult tangent = first_step(GetParam(), true);
  ASSERT_EQ(flat.steps.size(), 1u);
  ASSERT_EQ(tangent.steps.size(), 1u);
  const StepRecord& a = flat.steps[0];
  const StepRecord& b = tangent.steps[0];
  EXPECT_TRUE(a.stable);
  EXPECT_LT(a.newton_iterations, b.newton_iterations);
  EXPECT_LE(a.energy.total(), b.energy.total() * (1.0 + 1e-9));
}

TEST_P(FirstStep, ReturnsAStrictLocalMinimumAtTheResidualTolerance) {
  const ExtrapolationResult flat = first_step(GetParam(), false);
  ASSERT_EQ(flat.steps.size(), 1u);
  const StepRecord& step = flat.steps[0];
  EXPECT_LE(step.residual, NewtonOptions{}.tolerance);
  // Checked afresh by another solver: at the returned state Newton has nothing to do and
  // the exact reduced Hessian factors unshifted.
  const Eigen::VectorXd rest =
      sheet->reference_rest_strains() + step.coefficient * flat.rest_strain_direction;
  StaticSolver solver(*sheet, NewtonOptions{});
  const SolveResult check = solver.solve(step.positions, rest);
  ASSERT_TRUE(check.converged()) << solve_status_name(check.status);
  EXPECT_EQ(check.iterations, 0);
  EXPECT_TRUE(check.stable);
}

TEST_P(FirstStep, IsDeterministic) {
  const ExtrapolationResult first = first_step(GetParam(), false);
  const ExtrapolationResult second = first_step(GetParam(), false);
  ASSERT_EQ(first.steps.size(), 1u);
  ASSERT_EQ(second.steps.size(), 1u);
  EXPECT_EQ(first.steps[0].newton_iterations, second.steps[0].newton_iterations);
  EXPECT_TRUE(first.steps[0].positions == second.steps[0].positions);
}

INSTANTIATE_TEST_SUITE_P(MainJobModes, FirstStep, ::testing::Values(6, 7));

}  // namespace
}  // namespace modalfold
