/// Coarse starts (core/folding/coarse_start.h): a fold of a free regular grid starts each
/// sub-step's solve from the same fold on the grid of half the cells.

#include "core/folding/coarse_start.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>

#include "core/folding/extrapolation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

/// The smallest sheet with a coarse start: its 20×20 nested grid is kMinCoarseCells across.
constexpr int kCoarseStartCells = 2 * kMinCoarseCells;
/// The first step of a fold to 90 linearised degrees in ten steps.
constexpr double kTenthOfNinetyDeg = 9.0;
/// Mode 7 is the 40×40 sheet's cheapest first step to time; mode 6 rolls into contact.
constexpr int kTwistMode = 7;
constexpr int kRollMode = 6;
/// A measured angle the twist reaches before its branch ends [deg].
constexpr double kTwistBeforeSnapDeg = 8.0;

struct CoarseStarts : ::testing::Test {
  static void SetUpTestSuite() {
    sheet = new Sheet(testing::make_sheet(testing::square_mesh(kCoarseStartCells)));
    modes = new LinearModes(testing::modes_of(*sheet, 12));
  }
  static void TearDownTestSuite() {
    delete modes;
    delete sheet;
  }
  static ExtrapolationResult fold(const ExtrapolationRequest& request) {
    auto result = extrapolate(*sheet, *modes, request);
    EXPECT_TRUE(result.ok()) << result.status().to_string();
    if (!result.ok()) return {};
    EXPECT_TRUE(result->completed) << result->failure.to_string();
    for (const StepRecord& step : result->steps) {
      EXPECT_TRUE(step.converged);
      EXPECT_TRUE(step.stable);
    }
    return *result;
  }
  static ExtrapolationRequest first_step(int mode, bool coarse_start) {
    ExtrapolationRequest request;
    request.modes = {{mode, 1.0}};
    request.max_linearised_fold_angle_deg = kTenthOfNinetyDeg;
    request.steps = 1;
    request.coarse_start = coarse_start;
    return request;
  }
  static inline Sheet* sheet = nullptr;
  static inline LinearModes* modes = nullptr;
};

TEST_F(CoarseStarts, TheFirstStepOffTheFlatSheetTakesAFractionOfTheIterationsToTheSameMinimum) {
  for (int mode : {kTwistMode, kRollMode}) {
    const ExtrapolationResult alone = fold(first_step(mode, false));
    const ExtrapolationResult coarse = fold(first_step(mode, true));
    ASSERT_EQ(alone.steps.size(), 1u);
    ASSERT_EQ(coarse.steps.size(), 1u);
    const StepRecord& a = alone.steps[0];
    const StepRecord& c = coarse.steps[0];
    EXPECT_EQ(a.coarse_newton_iterations, 0);
    EXPECT_GT(c.coarse_newton_iterations, 0);
    EXPECT_EQ(coarse.total_coarse_newton_iterations, c.coarse_newton_iterations);
    // Measured: 33 → 5 (mode 7), 59 → 8 (mode 6), the same minima to 10 digits.
    EXPECT_LT(3 * c.newton_iterations, a.newton_iterations) << mode;
    EXPECT_NEAR(c.energy.total(), a.energy.total(), 1e-9 * a.energy.total()) << mode;
    EXPECT_NEAR(c.max_fold_angle_deg, a.max_fold_angle_deg, 1e-5) << mode;
    EXPECT_EQ(c.coefficient, a.coefficient);
  }
}

TEST_F(CoarseStarts, AMeasuredAngleSearchReturnsTheCoarseFoldWithItsTrials) {
  // The secant search undoes trials past its aim: the coarse fold goes back with it. (Mode 7
  // snaps through past 8.7 degrees, with or without coarse starts.)
  ExtrapolationRequest request;
  request.modes = {{kTwistMode, 1.0}};
  request.max_fold_angle_deg = kTwistBeforeSnapDeg;
  request.steps = 2;
  const ExtrapolationResult coarse = fold(request);
  ASSERT_EQ(coarse.steps.size(), 2u);
  EXPECT_GT(coarse.total_coarse_newton_iterations, 0);
  for (const StepRecord& step : coarse.steps) {
    EXPECT_NEAR(step.max_fold_angle_deg, step.aimed_fold_angle_deg,
                request.fold_angle_tolerance_deg);
  }
  request.coarse_start = false;
  const ExtrapolationResult alone = fold(request);
  ASSERT_EQ(alone.steps.size(), 2u);
  EXPECT_NEAR(coarse.steps.back().energy.total(), alone.steps.back().energy.total(),
              1e-6 * alone.steps.back().energy.total());
}

TEST_F(CoarseStarts, ProgressSaysWhichGridEachIterationIsOnAndAStopOnACoarseGridStopsTheFold) {
  const ExtrapolationRequest request = first_step(kTwistMode, true);
  std::map<int, int> iterations_on;  // coarse level -> Newton iterations reported
  ExtrapolationCallbacks callbacks;
  callbacks.on_iteration = [&](const NewtonIterationInfo& info) {
    if (info.iteration > 0) ++iterations_on[info.coarse_level];  // 0 starts a solve
    return true;
  };
  const auto result = extrapolate(*sheet, *modes, request, callbacks);
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  ASSERT_TRUE(result->completed);
  // One nested grid below the 40×40 sheet: every iteration is on one of the two, as counted.
  EXPECT_EQ(iterations_on.size(), 2u);
  EXPECT_EQ(iterations_on[0], result->total_newton_iterations);
  EXPECT_EQ(iterations_on[1], result->total_coarse_newton_iterations);
  EXPECT_GT(iterations_on[1], 0);

  // A caller that stops (and stays stopped, as a cancelled stream does) at a coarse grid's
  // first iteration stops the fold before any iteration on the sheet's own grid.
  int fine_iterations = 0;
  bool stopping = false;
  callbacks.on_iteration = [&](const NewtonIterationInfo& info) {
    fine_iterations += info.coarse_level == 0 && info.iteration > 0 ? 1 : 0;
    stopping = stopping || (info.coarse_level > 0 && info.iteration > 0);
    return !stopping;
  };
  const auto stopped = extrapolate(*sheet, *modes, request, callbacks);
  EXPECT_EQ(stopped.status().code(), StatusCode::kCancelled) << stopped.status().to_string();
  EXPECT_EQ(fine_iterations, 0);
}

TEST_F(CoarseStarts, ACoarseGridOverItsMemoryShareIsGivenUpAndTheFoldGoesOnAlone) {
  // What the fold alone holds at most in what only its states decide (solve_memory.h: held
  // against the limit while contact is active, as in the roll's first step), from a grant
  // that records every need and allows it.
  ExtrapolationRequest request = first_step(kRollMode, false);
  std::int64_t peak = 0;
  request.newton.memory_limit_bytes = 1;
  request.newton.memory_grant = [&](std::int64_t needed) {
    peak = std::max(peak, needed);
    return Status{};
  };
  const ExtrapolationResult alone = fold(request);
  ASSERT_GT(peak, 0);
  // Twice that is room for the fold, and its nested grid's share of it (a sixteenth) is less
  // than the nested grid's own factor (about a quarter of the fine one's).
  request.coarse_start = true;
  request.newton.memory_limit_bytes = 2 * peak;
  request.newton.memory_grant = {};
  const ExtrapolationResult given_up = fold(request);
  // The coarse fold runs until contact comes on there and needs more than its share (measured:
  // 26 iterations); the fine fold then solves from its own start, exactly as alone (from the
  // coarse start it takes a fraction of those iterations: TheFirstStepOffTheFlatSheet…).
  ASSERT_EQ(given_up.steps.size(), 1u);
  EXPECT_GT(given_up.total_coarse_newton_iterations, 0);
  EXPECT_EQ(given_up.total_newton_iterations, alone.total_newton_iterations);
  EXPECT_EQ(given_up.steps[0].energy.total(), alone.steps[0].energy.total());
}

TEST(CoarseStartLevels, OnlyFreeRegularGridsWithNestedGridsOfAtLeastTheSmallestSize) {
  const auto levels = [](int cells, TriangulationPattern pattern) {
    return coarse_start_levels(testing::make_sheet(testing::square_mesh(cells, pattern)));
  };
  EXPECT_EQ(levels(kCoarseStartCells, TriangulationPattern::kUniform), 1);
  EXPECT_EQ(levels(2 * kCoarseStartCells, TriangulationPattern::kUniform), 2);
  EXPECT_EQ(levels(kCoarseStartCells - 2, TriangulationPattern::kUniform), 0);
  EXPECT_EQ(levels(kCoarseStartCells, TriangulationPattern::kAlternating), 0);
  SheetSpec pinned;
  pinned.mesh = testing::square_mesh(kCoarseStartCells);
  pinned.material = testing::paper_material();
  pinned.boundary.pins.push_back(VertexPin{0});
  auto sheet = Sheet::create(std::move(pinned));
  ASSERT_TRUE(sheet.ok());
  EXPECT_EQ(coarse_start_levels(*sheet), 0);
  ExtrapolationRequest request;
  EXPECT_FALSE(coarse_start_grid(*sheet, request).has_value());
}

TEST_F(CoarseStarts, NoneWhereTheRequestAsksForNone) {
  ExtrapolationRequest request = first_step(kTwistMode, true);
  EXPECT_TRUE(coarse_start_grid(*sheet, request).has_value());
  request.coarse_start = false;
  EXPECT_FALSE(coarse_start_grid(*sheet, request).has_value());
  request.coarse_start = true;
  request.method = ExtrapolationMethod::kCompliant;
  EXPECT_FALSE(coarse_start_grid(*sheet, request).has_value());
}

}  // namespace
}  // namespace modalfold
