/// Request plans: what a wire request becomes in core, presets included.

#include "server/request_plans.h"

#include <gtest/gtest.h>

#include "core/model/sheet.h"
#include "scene/scene_convert.h"
#include "scene/solver_settings.h"
#include "tests/server/test_server.h"

namespace modalfold::server {
namespace {

v1::ExtrapolateRequest fold_mode_six() {
  v1::ExtrapolateRequest request;
  request.set_session_id("s");
  v1::ModeWeight* mode = request.add_modes();
  mode->set_mode(6);
  mode->set_weight(1.0);
  request.mutable_schedule()->set_max_linearised_fold_angle_deg(30.0);
  return request;
}

/// The sheet the service builds from `scene`.
StatusOr<Sheet> sheet_of(const v1::Scene& scene) {
  auto converted = scene::to_sheet_spec(scene, "");
  if (!converted.ok()) return converted.status();
  return Sheet::create(converted->spec);
}

TEST(RequestPlans, EveryPresetKnobReachesTheExtrapolation) {
  v1::Scene scene = testing::small_scene(4);
  auto sheet = sheet_of(scene);
  ASSERT_TRUE(sheet.ok()) << sheet.status().to_string();
  for (v1::Quality quality : {v1::QUALITY_DRAFT, v1::QUALITY_BALANCED, v1::QUALITY_PRECISE}) {
    v1::ExtrapolateRequest request = fold_mode_six();
    request.mutable_solver()->set_quality(quality);
    auto plan = plan_extrapolation(request, scene, *sheet);
    ASSERT_TRUE(plan.ok()) << plan.status().to_string();
    const scene::QualitySettings expected = scene::resolve_quality(request.solver());
    const ExtrapolationRequest& core = plan->request;
    EXPECT_EQ(core.newton.tolerance, expected.newton.tolerance) << quality;
    EXPECT_EQ(core.newton.max_iterations, expected.newton.max_iterations) << quality;
    EXPECT_EQ(core.newton.max_line_search_steps, expected.newton.max_line_search_steps) << quality;
    EXPECT_EQ(core.min_step_fraction, expected.min_step_fraction) << quality;
    EXPECT_EQ(core.steps, expected.extrapolation_steps) << quality;
    EXPECT_DOUBLE_EQ(core.contact.activation_distance,
                     expected.contact_activation_fraction * sheet->mean_edge_length())
        << quality;
  }
}

TEST(RequestPlans, EachScheduleEndReachesCoreUnderItsOwnName) {
  v1::Scene scene = testing::small_scene(4);
  auto sheet = sheet_of(scene);
  ASSERT_TRUE(sheet.ok()) << sheet.status().to_string();

  auto linearised = plan_extrapolation(fold_mode_six(), scene, *sheet);
  ASSERT_TRUE(linearised.ok()) << linearised.status().to_string();
  EXPECT_EQ(linearised->request.max_linearised_fold_angle_deg, 30.0);
  EXPECT_FALSE(linearised->request.max_fold_angle_deg.has_value());
  EXPECT_EQ(linearised->request.fold_angle_tolerance_deg, 0.5) << "0 = the default";

  v1::ExtrapolateRequest request = fold_mode_six();
  request.mutable_schedule()->set_max_fold_angle_deg(45.0);
  request.mutable_schedule()->set_fold_angle_tolerance_deg(0.2);
  auto measured = plan_extrapolation(request, scene, *sheet);
  ASSERT_TRUE(measured.ok()) << measured.status().to_string();
  EXPECT_EQ(measured->request.max_fold_angle_deg, 45.0);
  EXPECT_FALSE(measured->request.max_linearised_fold_angle_deg.has_value());
  EXPECT_EQ(measured->request.fold_angle_tolerance_deg, 0.2);

  request.clear_schedule();
  auto unset = plan_extrapolation(request, scene, *sheet);
  ASSERT_TRUE(unset.ok()) << unset.status().to_string();
  EXPECT_EQ(unset->request.max_fold_angle_deg, 90.0) << "no end: a measured 90, as run's default";
}

TEST(RequestPlans, TheRequestsOwnStepsAndTheScenesContactDistanceWin) {
  v1::Scene scene = testing::small_scene(4);
  scene.mutable_contact()->set_activation_distance(2e-3);
  auto sheet = sheet_of(scene);
  ASSERT_TRUE(sheet.ok()) << sheet.status().to_string();
  v1::ExtrapolateRequest request = fold_mode_six();
  request.mutable_schedule()->set_steps(3);
  request.mutable_solver()->set_quality(v1::QUALITY_PRECISE);
  auto plan = plan_extrapolation(request, scene, *sheet);
  ASSERT_TRUE(plan.ok()) << plan.status().to_string();
  EXPECT_EQ(plan->request.steps, 3);
  EXPECT_EQ(plan->request.contact.activation_distance, 2e-3);
}

}  // namespace
}  // namespace modalfold::server
