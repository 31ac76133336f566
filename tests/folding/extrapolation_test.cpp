#include "core/folding/extrapolation.h"

#include <gtest/gtest.h>

#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::make_sheet;
using testing::paper_material;

using testing::modes_of;

ExtrapolationRequest request_for(int mode, ExtrapolationMethod method, double degrees, int steps) {
  ExtrapolationRequest request = testing::one_mode_fold(mode, degrees, steps);
  request.method = method;
  return request;
}

/// Max in-plane strain at displacement d, linearly interpolated along a path.
double strain_at_displacement(const std::vector<StepRecord>& steps, double d) {
  double prev_d = 0.0, prev_s = 0.0;
  for (const auto& s : steps) {
    if (s.displacement_norm >= d) {
      const double t = (d - prev_d) / (s.displacement_norm - prev_d);
      return prev_s + t * (s.max_in_plane_strain - prev_s);
    }
    prev_d = s.displacement_norm;
    prev_s = s.max_in_plane_strain;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

TEST(Extrapolation, StrainSpaceStretchesTenTimesLessThanLinearAtEqualDisplacement) {
  // The paper's central claim, on the 20×20 sheet, mode 10.
  const Sheet sheet = make_sheet(testing::example_mesh("square20x20.obj"));
  const LinearModes modes = modes_of(sheet, 12);
  const auto strain =
      extrapolate(sheet, modes, request_for(10, ExtrapolationMethod::kStrainSpace, 90.0, 10));
  ASSERT_TRUE(strain.ok()) << strain.status().to_string();
  ASSERT_TRUE(strain->completed) << strain->failure.to_string();
  for (const auto& s : strain->steps) {
    EXPECT_TRUE(s.converged);
    EXPECT_LE(s.residual, 1e-8);
  }
  ExtrapolationRequest linear = request_for(10, ExtrapolationMethod::kLinear, 90.0, 40);
  linear.max_linearised_fold_angle_deg.reset();
  linear.max_coefficient =
      4.0 * strain->steps.back().coefficient;  // reach well past the same displacement
  const auto lin = extrapolate(sheet, modes, linear);
  ASSERT_TRUE(lin.ok());
  for (double fraction : {0.25, 0.5, 1.0}) {
    const double d = fraction * strain->steps.back().displacement_norm;
    const double s_strain = strain_at_displacement(strain->steps, d);
    const double s_linear = strain_at_displacement(lin->steps, d);
    ASSERT_TRUE(std::isfinite(s_strain) && std::isfinite(s_linear)) << fraction;
    EXPECT_GE(s_linear, 10.0 * s_strain) << "displacement " << d;
  }
}

TEST(Extrapolation, ThinnerSheetsStretchLessAndConvergeAtTenMicrons) {
  double previous = std::numeric_limits<double>::infinity();
  for (double thickness : {1e-3, 1e-4, 1e-5}) {
    const Sheet sheet = make_sheet(testing::square_mesh(12), paper_material(thickness));
    const LinearModes modes = modes_of(sheet, 12);
    const auto result =
        extrapolate(sheet, modes, request_for(7, ExtrapolationMethod::kStrainSpace, 60.0, 6));
    ASSERT_TRUE(result.ok()) << result.status().to_string();
    ASSERT_TRUE(result->completed) << thickness << ": " << result->failure.to_string();
    for (const auto& s : result->steps) EXPECT_TRUE(s.converged) << thickness;
    const double strain = result->steps.back().max_in_plane_strain;
    EXPECT_LT(strain, previous) << thickness;
    previous = strain;
  }
}

TEST(Extrapolation, SameShapeInMillimetresAndWithStifferModulus) {
  const TriangleMesh mesh = testing::square_mesh(8);
  TriangleMesh mm = mesh;
  mm.vertices *= 1000.0;
  const Sheet metres = make_sheet(mesh, IsotropicMaterial{4e6, 0.2, 1e-3, 500});
  const Sheet millimetres = make_sheet(mm, IsotropicMaterial{4e6, 0.2, 1.0, 500});
  const Sheet stiff = make_sheet(mesh, IsotropicMaterial{4e12, 0.2, 1e-3, 500});
  std::vector<Eigen::VectorXd> shapes;
  std::vector<double> scales = {1.0, 1e-3, 1.0};
  for (const Sheet* sheet : {&metres, &millimetres, &stiff}) {
    const LinearModes modes = modes_of(*sheet, 10);
    const auto result =
        extrapolate(*sheet, modes, request_for(7, ExtrapolationMethod::kStrainSpace, 45.0, 4));
    ASSERT_TRUE(result.ok() && result->completed);
    shapes.push_back(result->steps.back().positions * scales[shapes.size()]);
  }
  EXPECT_LT((shapes[1] - shapes[0]).norm(), 1e-6 * shapes[0].norm());
  EXPECT_LT((shapes[2] - shapes[0]).norm(), 1e-6 * shapes[0].norm());
}

TEST(Extrapolation, DeterministicAndCancellable) {
  const Sheet sheet = make_sheet(testing::square_mesh(8));
  const LinearModes modes = modes_of(sheet, 10);
  const auto request = request_for(8, ExtrapolationMethod::kStrainSpace, 60.0, 4);
  const auto a = extrapolate(sheet, modes, request);
  const auto b = extrapolate(sheet, modes, request);
  ASSERT_TRUE(a.ok() && b.ok());
  for (size_t k = 0; k < a->steps.size(); ++k)
    EXPECT_EQ(a->steps[k].positions, b->steps[k].positions);
  int iterations = 0;
  ExtrapolationCallbacks callbacks;
  callbacks.on_iteration = [&](const NewtonIterationInfo&) { return ++iterations < 3; };
  const auto cancelled_run = extrapolate(sheet, modes, request, callbacks);
  ASSERT_FALSE(cancelled_run.ok());
  EXPECT_EQ(cancelled_run.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(iterations, 3);  // stopped at the iteration that asked
}

TEST(Extrapolation, CompliantBaselineHoldsItsConstraintAndBlendsWork) {
  const Sheet sheet = make_sheet(testing::square_mesh(8));
  const LinearModes modes = modes_of(sheet, 10);
  auto request = request_for(7, ExtrapolationMethod::kCompliant, 30.0, 3);
  const auto compliant = extrapolate(sheet, modes, request);
  ASSERT_TRUE(compliant.ok()) << compliant.status().to_string();
  ASSERT_TRUE(compliant->completed) << compliant->failure.to_string();
  Eigen::VectorXd a = sheet.lumped_mass().cwiseProduct(modes.vectors.col(7));
  a /= a.dot(modes.vectors.col(7));
  for (const auto& s : compliant->steps) {
    const Eigen::VectorXd x = s.positions;  // centred; the constraint is on a rigid-free mode
    EXPECT_NEAR(a.dot(x - testing::centred_reference(sheet)), s.coefficient,
                1e-9 * std::abs(s.coefficient));
  }
  request = request_for(7, ExtrapolationMethod::kStrainSpace, 30.0, 3);
  request.modes.push_back({8, 0.5});
  const auto blend = extrapolate(sheet, modes, request);
  ASSERT_TRUE(blend.ok() && blend->completed);
  EXPECT_GT(blend->steps.back().max_fold_angle_deg, 5.0);
}

TEST(Extrapolation, CompliantBaselineConvergesOnAPeriodicCell) {
  // Its Newton reached residual 1e-6 in four iterations and then backtracked to steps of
  // 1e-7 for ever: the energy change was round-off, and the compliant solver had no
  // force-based acceptance for that case (the static solver has).
  SheetSpec spec;  // examples/scenes/periodic_cell.json
  spec.mesh = testing::square_mesh(10, TriangulationPattern::kUniform, 0.1);
  spec.material = IsotropicMaterial{4e6, 0.2, 5e-4, 500};
  PeriodicBoundary periodic;
  periodic.lattice_vector_0 = Eigen::Vector3d(0.1, 0, 0);
  periodic.lattice_vector_1 = Eigen::Vector3d(0, 0.1, 0);
  spec.boundary.periodic = periodic;
  const Sheet cell = std::move(Sheet::create(std::move(spec))).value();
  const LinearModes modes = modes_of(cell, 12);
  auto request = request_for(4, ExtrapolationMethod::kCompliant, 30.0, 2);
  const auto result = extrapolate(cell, modes, request);
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  ASSERT_TRUE(result->completed) << result->failure.to_string();
  for (const StepRecord& step : result->steps) {
    EXPECT_TRUE(step.converged);
    EXPECT_LE(step.newton_iterations, 20) << "step " << step.step;
  }
}

TEST(Extrapolation, RejectsBadRequests) {
  const Sheet sheet = make_sheet(testing::square_mesh(4));
  const LinearModes modes = modes_of(sheet, 10);
  auto bad_mode = request_for(50, ExtrapolationMethod::kStrainSpace, 30.0, 3);
  EXPECT_EQ(extrapolate(sheet, modes, bad_mode).status().code(), StatusCode::kInvalidArgument);
  auto rigid = request_for(2, ExtrapolationMethod::kStrainSpace, 30.0, 3);
  EXPECT_NE(extrapolate(sheet, modes, rigid).status().message().find("rigid"), std::string::npos);
  auto both = request_for(7, ExtrapolationMethod::kStrainSpace, 30.0, 3);
  both.max_coefficient = 1.0;
  EXPECT_EQ(extrapolate(sheet, modes, both).status().code(), StatusCode::kInvalidArgument);
  auto steps = request_for(7, ExtrapolationMethod::kStrainSpace, 30.0, 0);
  EXPECT_EQ(extrapolate(sheet, modes, steps).status().code(), StatusCode::kInvalidArgument);
  // Finite weights whose blend is not (it used to say "does not bend any hinge").
  auto overflow = request_for(7, ExtrapolationMethod::kStrainSpace, 30.0, 3);
  overflow.modes = {{7, 1e308}, {8, 1e308}};
  const auto overflowed = extrapolate(sheet, modes, overflow);
  ASSERT_EQ(overflowed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(overflowed.status().message().find("overflow"), std::string::npos)
      << overflowed.status().message();
}

TEST(Extrapolation, SheetWithoutHingesIsRejectedNotCrashed) {
  // One triangle: no hinge, no fold angle. It used to crash (the largest rate of an empty
  // list of hinges).
  const Sheet sheet = make_sheet(testing::single_triangle(0.1));
  const LinearModes modes = modes_of(sheet, sheet.dof_count() - 1);
  ASSERT_EQ(modes.rigid_mode_count, 6);
  const auto rejected =
      extrapolate(sheet, modes, request_for(6, ExtrapolationMethod::kStrainSpace, 30.0, 2));
  ASSERT_EQ(rejected.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(rejected.status().message().find("no hinge"), std::string::npos)
      << rejected.status().message();
}

TEST(Extrapolation, ABarrierBeyondDoublePrecisionFailsWithoutCrashing) {
  // d̂ = 1e-300 m (scenes refuse it; the core must survive it): the barrier's stiffness
  // overflows, the reference solve fails, and the predictor used to read a factorization
  // that did not exist (a segmentation fault).
  const Sheet sheet = make_sheet(testing::square_mesh(4));
  const LinearModes modes = modes_of(sheet, 10);
  auto request = request_for(7, ExtrapolationMethod::kStrainSpace, 30.0, 2);
  request.contact = ContactOptions{ContactMode::kOn, 1e-300};
  const auto result = extrapolate(sheet, modes, request);
  if (result.ok()) {
    EXPECT_FALSE(result->completed);
    EXPECT_FALSE(result->failure.ok());
    std::printf("[ d-hat 1e-300 ] %s\n", result->failure.to_string().c_str());
    for (const StepRecord& step : result->steps) EXPECT_TRUE(std::isfinite(step.energy.total()));
  } else {
    EXPECT_NE(result.status().code(), StatusCode::kOk);
  }
}

TEST(Extrapolation, RejectsACoefficientBeyondAFullTurnOfFold) {
  // It used to hang: rest angles of ~1e300 rad. The bound is that of max_linearised_fold_angle_deg.
  const Sheet sheet = make_sheet(testing::square_mesh(4));
  const LinearModes modes = modes_of(sheet, 10);
  auto huge = request_for(7, ExtrapolationMethod::kStrainSpace, 30.0, 2);
  huge.max_linearised_fold_angle_deg.reset();
  huge.max_coefficient = -1e300;
  const auto rejected = extrapolate(sheet, modes, huge);
  ASSERT_EQ(rejected.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(rejected.status().message().find("schedule.max_coefficient"), std::string::npos);
  // The bound in coefficients is what the 30° schedule's conversion says of 360°.
  const auto thirty =
      extrapolate(sheet, modes, request_for(7, ExtrapolationMethod::kStrainSpace, 30.0, 2));
  ASSERT_TRUE(thirty.ok());
  auto full_turn = huge;
  full_turn.max_coefficient = 360.0 * thirty->coefficient_per_degree;
  EXPECT_EQ(extrapolate(sheet, modes, full_turn).status().code(), StatusCode::kInvalidArgument);
  auto below = huge;
  below.max_coefficient = 0.999 * 360.0 * thirty->coefficient_per_degree;
  below.steps = 1;
  below.newton.max_iterations = 1;  // validation is under test, not the fold
  below.adaptive = false;
  EXPECT_TRUE(extrapolate(sheet, modes, below).ok());
  // The linear baseline has no rest angles and may reach any coefficient.
  auto linear = huge;
  linear.method = ExtrapolationMethod::kLinear;
  linear.max_coefficient = 10.0 * full_turn.max_coefficient.value();
  EXPECT_TRUE(extrapolate(sheet, modes, linear).ok());
}

}  // namespace
}  // namespace modalfold
