// A max_fold_angle_deg schedule ends where the measured fold angle is the angle asked
// (issue #25), with its steps spread evenly in measured angle; the linearised schedule keeps
// its own field.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/folding/extrapolation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::make_sheet;
using testing::modes_of;
using testing::paper_material;
using testing::square_mesh;

constexpr int kCells = 10;      ///< 10 x 10 quads: each fold runs in about a second
constexpr int kModeCount = 10;  ///< rigid modes included
/// Every step within this fraction of an angle step of k DEG / steps: the search's
/// intermediate tolerance (a tenth of a step) plus the slack of redistributing the rest.
constexpr double kSpreadFraction = 0.25;

ExtrapolationRequest measured_request(int mode, double degrees, int steps) {
  ExtrapolationRequest request;
  request.modes = {{mode, 1.0}};
  request.max_fold_angle_deg = degrees;
  request.steps = steps;
  request.keep_positions = false;
  return request;
}

/// The fold `request` asks of the kCells square (default material and bending model).
StatusOr<ExtrapolationResult> fold_square(const ExtrapolationRequest& request) {
  const Sheet sheet = make_sheet(square_mesh(kCells));
  return extrapolate(sheet, modes_of(sheet, kModeCount), request);
}

/// The last step lands within the tolerance of the angle asked, the others near k DEG / steps.
void expect_reached(const ExtrapolationResult& result, const ExtrapolationRequest& request,
                    const std::string& what) {
  ASSERT_TRUE(result.completed) << what << ": " << result.failure.to_string();
  ASSERT_EQ(static_cast<int>(result.steps.size()), request.steps) << what;
  const double end = *request.max_fold_angle_deg;
  EXPECT_NEAR(result.steps.back().max_fold_angle_deg, end, request.fold_angle_tolerance_deg)
      << what;
  EXPECT_DOUBLE_EQ(result.steps.back().aimed_fold_angle_deg, end) << what;
  const double step_angle = end / request.steps;
  double previous_c = 0.0;
  for (const StepRecord& step : result.steps) {
    EXPECT_NEAR(step.max_fold_angle_deg, step.step * step_angle, kSpreadFraction * step_angle)
        << what << ", step " << step.step;
    EXPECT_GT(step.coefficient, previous_c) << what << ", step " << step.step;
    previous_c = step.coefficient;
  }
}

struct Case {
  BendingModel bending;
  int mode;
  double degrees;
};

class MeasuredFoldAngle : public ::testing::TestWithParam<Case> {};

TEST_P(MeasuredFoldAngle, LastStepReachesTheAngleAskedWithStepsEvenInAngle) {
  const Case c = GetParam();
  const Sheet sheet = make_sheet(square_mesh(kCells), paper_material(), c.bending);
  const LinearModes modes = modes_of(sheet, kModeCount);
  const ExtrapolationRequest request = measured_request(c.mode, c.degrees, 4);
  const auto result = extrapolate(sheet, modes, request);
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  expect_reached(*result, request, "mode " + std::to_string(c.mode));
}

INSTANTIATE_TEST_SUITE_P(BothBendingModels, MeasuredFoldAngle,
                         // Below each mode's plateau on this coarse sheet (about 40 to 50 degrees,
                         // after which a hinge snaps flat: see the unreachable test).
                         ::testing::Values(Case{BendingModel::kHinge, 6, 30.0},
                                           Case{BendingModel::kHinge, 7, 40.0},
                                           Case{BendingModel::kHinge, 9, 45.0},
                                           Case{BendingModel::kShapeOperator, 6, 25.0},
                                           Case{BendingModel::kShapeOperator, 7, 45.0},
                                           Case{BendingModel::kShapeOperator, 8, 40.0},
                                           Case{BendingModel::kShapeOperator, 9, 45.0}));

TEST(MeasuredFoldAngleSchedule, TighterToleranceIsMet) {
  ExtrapolationRequest request = measured_request(9, 45.0, 3);
  request.fold_angle_tolerance_deg = 0.05;
  const auto result = fold_square(request);
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  expect_reached(*result, request, "tolerance 0.05");
}

TEST(MeasuredFoldAngleSchedule, LinearBaselineReachesTheMeasuredAngleToo) {
  ExtrapolationRequest request = measured_request(7, 60.0, 3);
  request.method = ExtrapolationMethod::kLinear;
  const auto result = fold_square(request);
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  expect_reached(*result, request, "linear");
}

TEST(MeasuredFoldAngleSchedule, LinearisedScheduleKeepsItsMeaning) {
  // Linearised: coefficients evenly spread, c_k = k DEG / steps * coefficient_per_degree;
  // the measured angle is whatever the fold gives (not the angle asked).
  ExtrapolationRequest request;
  request.modes = {{7, 1.0}};
  request.max_linearised_fold_angle_deg = 90.0;
  request.steps = 3;
  const auto result = fold_square(request);
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  ASSERT_TRUE(result->completed) << result->failure.to_string();
  for (const StepRecord& step : result->steps) {
    EXPECT_NEAR(step.coefficient, step.step * 30.0 * result->coefficient_per_degree,
                1e-12 * step.coefficient);
    EXPECT_EQ(step.aimed_fold_angle_deg, 0.0);
  }
}

TEST(MeasuredFoldAngleSchedule, AngleBeyondASnapThroughStopsSayingTheAngleReached) {
  // Mode 7 of the 10 x 10 sheet (hinge model) levels off near 47 degrees, then a hinge snaps
  // to 178 (the linearised schedule shows the jump at c ~ 3.3): 90 measured is not on it.
  const auto result = fold_square(measured_request(7, 90.0, 4));
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  EXPECT_FALSE(result->completed);
  EXPECT_EQ(result->failure.code(), StatusCode::kNumericalFailure);
  const std::string& message = result->failure.message();
  EXPECT_NE(message.find("the fold reached "), std::string::npos) << message;
  EXPECT_NE(message.find("degrees of the 90.0 asked"), std::string::npos) << message;
  EXPECT_NE(message.find("snaps through"), std::string::npos) << message;
  ASSERT_FALSE(result->steps.empty());
  EXPECT_LT(result->steps.back().max_fold_angle_deg, 60.0);
}

TEST(MeasuredFoldAngleSchedule, UnreachableAngleStopsSayingTheAngleReached) {
  // A Newton budget too small for any fold: the schedule cannot reach the angle and says so.
  ExtrapolationRequest request = measured_request(6, 90.0, 2);
  request.adaptive = false;
  request.newton.max_iterations = 1;
  const auto result = fold_square(request);
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  EXPECT_FALSE(result->completed);
  EXPECT_EQ(result->failure.code(), StatusCode::kNumericalFailure);
  EXPECT_NE(result->failure.message().find("the fold reached 0.0 degrees of the 90.0 asked"),
            std::string::npos)
      << result->failure.message();
}

TEST(MeasuredFoldAngleSchedule, BadRequestsNameTheField) {
  const Sheet sheet = make_sheet(square_mesh(4));
  const LinearModes modes = modes_of(sheet, kModeCount);
  for (double degrees : {180.0, 200.0, 0.0, -10.0, std::nan("")}) {
    const auto result = extrapolate(sheet, modes, measured_request(6, degrees, 2));
    ASSERT_FALSE(result.ok()) << degrees;
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(result.status().message().find("schedule.max_fold_angle_deg: must be in (0, 180)"),
              std::string::npos)
        << result.status().message();
  }
  ExtrapolationRequest both = measured_request(6, 30.0, 2);
  both.max_linearised_fold_angle_deg = 30.0;
  EXPECT_EQ(extrapolate(sheet, modes, both).status().code(), StatusCode::kInvalidArgument);
  ExtrapolationRequest compliant = measured_request(6, 30.0, 2);
  compliant.method = ExtrapolationMethod::kCompliant;
  EXPECT_NE(extrapolate(sheet, modes, compliant).status().message().find("compliant"),
            std::string::npos);
  ExtrapolationRequest tolerance = measured_request(6, 30.0, 2);
  tolerance.fold_angle_tolerance_deg = 0.0;
  EXPECT_NE(
      extrapolate(sheet, modes, tolerance).status().message().find("fold_angle_tolerance_deg"),
      std::string::npos);
}

}  // namespace
}  // namespace modalfold
