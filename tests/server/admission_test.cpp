/// Admission's caps: threads clamped, counts over a cap refused naming the flag, scenes
/// refused before they are built.

#include "server/admission.h"

#include <gtest/gtest.h>

#include "core/model/sheet.h"
#include "scene/scene_convert.h"
#include "tests/server/test_server.h"

namespace modalfold::server {
namespace {

constexpr std::int64_t kGiB = std::int64_t{1} << 30;

struct Fixture {
  v1::Scene scene = testing::small_scene(8);
  Sheet sheet = [this] {
    auto converted = scene::to_sheet_spec(scene, "");
    EXPECT_TRUE(converted.ok());
    auto built = Sheet::create(converted->spec);
    EXPECT_TRUE(built.ok());
    return std::move(built).value();
  }();
};

AdmissionLimits small_limits() {
  AdmissionLimits limits;
  limits.max_threads_per_job = 2;
  limits.max_modes = 30;
  limits.max_steps = 50;
  limits.max_newton_iterations = 200;
  limits.max_design_iterations = 300;
  limits.max_faces = 1000;
  return limits;
}

void expect_over_cap(const Status& status, const std::string& field, const std::string& flag) {
  EXPECT_EQ(status.code(), StatusCode::kResourceExhausted) << status.to_string();
  EXPECT_EQ(status.message().rfind(field + ":", 0), 0u) << status.message();
  EXPECT_NE(status.message().find(flag), std::string::npos) << status.message();
}

TEST(Admission, ClampsThreadsAndRefusesModesOverTheCap) {
  Fixture f;
  MemoryBudget budget(kGiB);
  const Admission admission(small_limits(), budget);
  v1::ComputeModesRequest request;
  request.set_count(20);
  request.mutable_solver()->set_threads(16);
  auto plan = plan_compute_modes(request, f.scene, mode_limit(f.sheet));
  ASSERT_TRUE(plan.ok());
  auto applied = admission.cap(*plan);
  ASSERT_TRUE(applied.ok());
  EXPECT_EQ(plan->options.threads, 2);
  EXPECT_EQ(applied->threads_requested, 16);
  EXPECT_TRUE(applied->threads_clamped());

  request.set_count(31);
  plan = plan_compute_modes(request, f.scene, mode_limit(f.sheet));
  ASSERT_TRUE(plan.ok());
  expect_over_cap(admission.cap(*plan).status(), "count", "--max-modes");
}

TEST(Admission, ExtrapolationCaps) {
  Fixture f;
  MemoryBudget budget(kGiB);
  const Admission admission(small_limits(), budget);
  const auto capped = [&](const v1::ExtrapolateRequest& request) {
    auto plan = plan_extrapolation(request, f.scene, f.sheet);
    EXPECT_TRUE(plan.ok()) << plan.status().to_string();
    return admission.cap(*plan).status();
  };
  EXPECT_TRUE(capped(testing::extrapolate_request("s", 6, 30, 50)).ok());
  expect_over_cap(capped(testing::extrapolate_request("s", 6, 30, 51)), "schedule.steps",
                  "--max-steps");
  expect_over_cap(capped(testing::extrapolate_request("s", 30, 30, 5)), "modes", "--max-modes");
  auto iterations = testing::extrapolate_request("s", 6, 30, 5);
  iterations.mutable_solver()->set_newton_max_iterations(201);
  expect_over_cap(capped(iterations), "solver.newton_max_iterations", "--max-newton-iterations");
}

TEST(Admission, DesignCaps) {
  Fixture f;
  MemoryBudget budget(kGiB);
  const Admission admission(small_limits(), budget);
  v1::DesignSpec spec;
  spec.add_modes(6);
  v1::SphereTarget* sphere = spec.mutable_objective()->mutable_sphere();
  for (int a = 0; a < 3; ++a) sphere->add_center(0.0);
  sphere->set_radius(0.1);
  spec.set_max_iterations(300);
  spec.mutable_solver()->set_threads(3);
  auto plan = plan_design(spec, f.scene, f.sheet);
  ASSERT_TRUE(plan.ok());
  auto applied = admission.cap(*plan);
  ASSERT_TRUE(applied.ok());
  EXPECT_EQ(plan->options.newton.threads, 2);
  EXPECT_EQ(plan->mode_options.threads, 2);
  spec.set_max_iterations(301);
  plan = plan_design(spec, f.scene, f.sheet);
  ASSERT_TRUE(plan.ok());
  expect_over_cap(admission.cap(*plan).status(), "spec.max_iterations", "--max-design-iterations");
}

TEST(Admission, ScenesAreCheckedBeforeTheyAreBuilt) {
  MemoryBudget budget(kGiB);
  const Admission admission(small_limits(), budget);
  EXPECT_TRUE(admission.check_scene(testing::small_scene(20)).ok());        // 800 faces
  const Status too_many = admission.check_scene(testing::small_scene(23));  // 1058 faces
  EXPECT_EQ(too_many.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(too_many.message(), "mesh: 1058 faces exceed the limit of 1000 (--max-faces)");
  v1::Scene cross = testing::small_scene(16);  // 4 faces per cell: 1024
  cross.mutable_mesh()->mutable_rectangle()->set_pattern("cross");
  EXPECT_EQ(admission.check_scene(cross).code(), StatusCode::kInvalidArgument);

  AdmissionLimits roomy;
  roomy.max_faces = 1'000'000'000;
  MemoryBudget small(64 << 20);
  const Admission tight(roomy, small);
  const Status status = tight.check_scene(testing::small_scene(1000));
  EXPECT_EQ(status.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(status.message().find("--max-memory"), std::string::npos) << status.message();
}

TEST(Admission, DefaultThreadCapIsTheMachinesThreads) {
  MemoryBudget budget(kGiB);
  const Admission admission(AdmissionLimits{}, budget);
  EXPECT_EQ(admission.limits().max_threads_per_job,
            std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
}

}  // namespace
}  // namespace modalfold::server
