#include "core/folding/extrapolation_schedule.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/folding/step_metrics.h"
#include "core/folding/strain_space_continuation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "core/modes/strain_space_mode.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::make_sheet;
using testing::modes_of;

ExtrapolationRequest linearised(std::vector<ModeWeight> modes, double degrees, int steps) {
  ExtrapolationRequest request;
  request.modes = std::move(modes);
  request.max_linearised_fold_angle_deg = degrees;
  request.steps = steps;
  return request;
}

TEST(ExtrapolationSchedule, AModeListedTwiceIsRefusedWithItsFieldPath) {
  const Sheet sheet = make_sheet(testing::square_mesh(4));
  const LinearModes modes = modes_of(sheet, 10);
  const ExtrapolationRequest twice = linearised({{7, 1.0}, {8, 1.0}, {7, 2.0}}, 30.0, 2);
  const Status refused = validate_extrapolation(sheet, modes, twice);
  ASSERT_EQ(refused.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(refused.message(), "modes[2].mode: 7 listed twice (also modes[0])");
  // extrapolate() refuses it the same way, before any solve.
  const auto run = extrapolate(sheet, modes, twice);
  ASSERT_EQ(run.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(run.status().message(), refused.message());
  // The same modes listed once each pass.
  EXPECT_TRUE(validate_extrapolation(sheet, modes, linearised({{7, 1.0}, {8, 1.0}}, 30.0, 2)).ok());
}

TEST(ExtrapolationSchedule, TheRequestsOwnRulesNameTheirFieldAfterThePrefix) {
  ExtrapolationRequest request = linearised({{7, 1.0}, {7, 2.0}}, 30.0, 2);
  EXPECT_EQ(validate_extrapolation_request(request, "run.").message(),
            "run.modes[1].mode: 7 listed twice (also modes[0])");
  request.modes = {{7, std::nan("")}};
  EXPECT_EQ(validate_extrapolation_request(request).message(),
            "modes[0].weight: must be finite, got nan");
  request.modes = {{7, 0.0}};
  EXPECT_EQ(validate_extrapolation_request(request).message(), "modes[0].weight: must be non-zero");
  request.modes = {{7, 1.0}};
  request.max_linearised_fold_angle_deg = 400.0;
  EXPECT_EQ(validate_extrapolation_request(request).message(),
            "schedule.max_linearised_fold_angle_deg: must be in (0, 360), got 400");
  // A mode index is not the request's own rule: it needs the computed modes.
  request.max_linearised_fold_angle_deg = 30.0;
  request.modes = {{500, 1.0}};
  EXPECT_TRUE(validate_extrapolation_request(request).ok());
}

TEST(ExtrapolationSchedule, ASnapStepFractionOutsideZeroToOneIsRefusedByName) {
  const Sheet sheet = make_sheet(testing::square_mesh(4));
  const LinearModes modes = modes_of(sheet, 10);
  for (double fraction : {0.0, -0.25, 1.5, std::nan("")}) {
    ExtrapolationRequest request = linearised({{7, 1.0}}, 30.0, 2);
    request.snap_step_fraction = fraction;
    const Status refused = validate_extrapolation(sheet, modes, request);
    ASSERT_EQ(refused.code(), StatusCode::kInvalidArgument) << fraction;
    EXPECT_EQ(refused.message().rfind("snap_step_fraction: must be in (0, 1]", 0), 0u)
        << refused.message();
  }
  ExtrapolationRequest whole = linearised({{7, 1.0}}, 30.0, 2);
  whole.snap_step_fraction = 1.0;
  EXPECT_TRUE(validate_extrapolation(sheet, modes, whole).ok());
}

TEST(ExtrapolationSchedule, TheBlendIsTheWeightedSumOfItsModes) {
  const Sheet sheet = make_sheet(testing::square_mesh(4));
  const LinearModes modes = modes_of(sheet, 10);
  const Eigen::VectorXd u = blend_modes(modes, {{7, 2.0}, {9, -0.5}});
  const Eigen::VectorXd expected = 2.0 * modes.vectors.col(7) - 0.5 * modes.vectors.col(9);
  EXPECT_LT((u - expected).norm(), 1e-15 * expected.norm());
}

TEST(ExtrapolationSchedule, OneDegreeOfLinearisedFoldIsTheCoefficientPerDegree) {
  const Sheet sheet = make_sheet(testing::square_mesh(4));
  const LinearModes modes = modes_of(sheet, 10);
  const Eigen::VectorXd u = modes.vectors.col(7);
  const auto per_degree = blend_coefficient_per_degree(sheet, u);
  ASSERT_TRUE(per_degree.ok()) << per_degree.status().to_string();
  const double largest_rate = hinge_angle_rate(sheet, *per_degree * u).cwiseAbs().maxCoeff();
  EXPECT_NEAR(largest_rate, std::numbers::pi / 180.0, 1e-12);
  // A sheet without hinges has nothing to fold.
  const Sheet triangle = make_sheet(testing::single_triangle(0.1));
  const auto none =
      blend_coefficient_per_degree(triangle, Eigen::VectorXd::Ones(triangle.dof_count()));
  ASSERT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(none.status().message().find("no hinge"), std::string::npos);
}

TEST(ExtrapolationSchedule, ExtentAndCoefficientBound) {
  const double per_degree = 0.01;
  const ExtrapolationRequest request = linearised({{7, 1.0}}, 30.0, 3);
  const ScheduleExtent extent = schedule_extent(request, per_degree);
  EXPECT_DOUBLE_EQ(extent.end, 0.3);
  EXPECT_DOUBLE_EQ(extent.nominal, 0.1);
  EXPECT_LT(extent.limit, kMaxLinearisedFoldDeg * per_degree);
  EXPECT_EQ(std::nextafter(extent.limit, 10.0), kMaxLinearisedFoldDeg * per_degree);

  ExtrapolationRequest beyond = request;
  beyond.max_linearised_fold_angle_deg.reset();
  beyond.max_coefficient = -4.0;  // 400 degrees
  EXPECT_EQ(schedule_extent(beyond, per_degree).end, -4.0);
  EXPECT_EQ(check_coefficient_bound(beyond, per_degree).code(), StatusCode::kInvalidArgument);
  beyond.method = ExtrapolationMethod::kLinear;  // no rest angles to wrap around
  EXPECT_TRUE(check_coefficient_bound(beyond, per_degree).ok());
}

TEST(ExtrapolationSchedule, AngleStepsSpreadTheRestOfTheWayEvenly) {
  ExtrapolationRequest request;
  request.max_fold_angle_deg = 90.0;
  request.steps = 3;
  request.fold_angle_tolerance_deg = 0.5;
  const AngleStep first = angle_step(request, 1, 0.0);
  EXPECT_DOUBLE_EQ(first.aim, 30.0);
  EXPECT_FALSE(first.last);
  EXPECT_DOUBLE_EQ(first.tolerance, 3.0);  // a tenth of the angle step, above the tolerance
  // A step that landed short spreads the remainder over the steps left.
  EXPECT_DOUBLE_EQ(angle_step(request, 2, 20.0).aim, 55.0);
  const AngleStep last = angle_step(request, 3, 60.0);
  EXPECT_DOUBLE_EQ(last.aim, 90.0);
  EXPECT_TRUE(last.last);
  EXPECT_DOUBLE_EQ(last.tolerance, 0.5);
}

TEST(ExtrapolationSchedule, TheContinuationsStepsReproduceTheRun) {
  const Sheet sheet = make_sheet(testing::square_mesh(8));
  const LinearModes modes = modes_of(sheet, 10);
  const ExtrapolationRequest request = linearised({{8, 1.0}}, 40.0, 2);
  const auto run = extrapolate(sheet, modes, request);
  ASSERT_TRUE(run.ok() && run->completed);

  const Eigen::VectorXd u = blend_modes(modes, request.modes);
  ExtrapolationResult result;
  result.rest_strain_direction = strain_space_mode(sheet, u);
  result.coefficient_per_degree = *blend_coefficient_per_degree(sheet, u);
  const ExtrapolationCallbacks callbacks;
  const ScheduleContext context{
      sheet, modes, request, callbacks, u, schedule_extent(request, result.coefficient_per_degree),
      result};
  StrainSpaceContinuation continuation(context);
  const auto started = continuation.start();
  ASSERT_TRUE(started.ok() && *started);
  StepRecord record;
  record.step = 1;
  SolveResult solved;
  bool escaped = false;
  ASSERT_TRUE(continuation.advance_to(context.extent.nominal, record, solved, escaped))
      << continuation.failure();
  EXPECT_DOUBLE_EQ(continuation.coefficient(), run->steps[0].coefficient);
  EXPECT_TRUE(solved.converged());
  // The same solves in the same order: the same state, bit for bit.
  EXPECT_EQ(centred(continuation.positions()), run->steps[0].positions);
  EXPECT_EQ(record.newton_iterations, run->steps[0].newton_iterations);
}

}  // namespace
}  // namespace modalfold
