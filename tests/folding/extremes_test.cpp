// Stability at the extremes (issue #10): every case computes its modes and folds to the end
// of its schedule, each step converged with its equilibrium residual checked independently —
// never a NaN, an infinity, a hang or a silently wrong answer. A numerical failure fails the
// case (it used to count as a pass).
#include <gtest/gtest.h>

#include <cmath>

#include "core/folding/extrapolation.h"
#include "core/model/sheet_assembler.h"
#include "core/modes/linear_modes.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

/// Checks one extrapolation outcome: completed, finite records, every step converged and its
/// residual evaluated independently at the reported positions.
void expect_sound(const Sheet& sheet, const StatusOr<ExtrapolationResult>& result,
                  const ExtrapolationRequest& request) {
  ASSERT_TRUE(result.ok()) << result.status().to_string();
  EXPECT_TRUE(result->completed) << result->failure.to_string();
  ASSERT_FALSE(result->steps.empty());
  SheetAssembler assembler(sheet, sheet.solver_dofs());
  for (const StepRecord& s : result->steps) {
    ASSERT_TRUE(std::isfinite(s.energy.total()) && std::isfinite(s.max_in_plane_strain) &&
                std::isfinite(s.displacement_norm) && std::isfinite(s.max_fold_angle_deg) &&
                std::isfinite(s.residual));
    ASSERT_TRUE(s.positions.allFinite());
    EXPECT_TRUE(s.converged) << "step " << s.step;
    if (!s.converged) continue;
    // Positions are centred; the energy is translation invariant, so the residual is too.
    Evaluation e;
    const Eigen::VectorXd rest =
        sheet.reference_rest_strains() + s.coefficient * result->rest_strain_direction;
    assembler.evaluate(s.positions, rest, true, false, e);
    const double residual = e.gradient.cwiseAbs().maxCoeff() / sheet.force_scale();
    const double floor = 1e-12 * sheet.membrane_force_scale() / sheet.force_scale();
    EXPECT_LE(residual, 10.0 * std::max(request.newton.tolerance, floor)) << "step " << s.step;
  }
}

void run_case(const Sheet& sheet, int mode, double degrees, int steps = 4) {
  ModeOptions options;
  options.count = std::max(10, mode + 2);
  const auto modes = compute_linear_modes(sheet, options);
  ASSERT_TRUE(modes.ok()) << modes.status().to_string();
  EXPECT_TRUE(modes->eigenvalues.allFinite());
  ExtrapolationRequest request;
  request.modes = {{std::max(mode, modes->rigid_mode_count), 1.0}};
  request.max_linearised_fold_angle_deg = degrees;
  request.steps = steps;
  request.newton.max_iterations = 60;
  request.contact.mode = ContactMode::kOff;
  expect_sound(sheet, extrapolate(sheet, *modes, request), request);
}

TEST(Extremes, ThicknessFromTenMicronsToTenMillimetres) {
  for (double h : {1e-5, 1e-4, 1e-3, 1e-2}) {
    SCOPED_TRACE(h);
    run_case(testing::make_sheet(testing::square_mesh(8), testing::paper_material(h)), 7, 60.0);
  }
}

TEST(Extremes, YoungsModulusFromFabricToSteel) {
  for (double y : {1e3, 4e6, 1.2e11, 2e11}) {
    SCOPED_TRACE(y);
    run_case(testing::make_sheet(testing::square_mesh(8), IsotropicMaterial{y, 0.3, 1e-3, 500}), 7,
             60.0);
  }
}

TEST(Extremes, PoissonRatios) {
  for (double nu : {-0.5, 0.0, 0.3, 0.49}) {
    SCOPED_TRACE(nu);
    run_case(testing::make_sheet(testing::square_mesh(8), IsotropicMaterial{4e6, nu, 1e-3, 500}), 7,
             60.0);
  }
}

TEST(Extremes, OrthotropicRatios) {
  for (double ratio : {0.01, 0.1, 10.0, 100.0}) {
    SCOPED_TRACE(ratio);
    OrthotropicMaterial m;
    m.youngs_modulus_1 = 4e6;
    m.youngs_modulus_0 = ratio * 4e6;
    m.poisson_ratio_01 = 0.2 * std::min(1.0, std::sqrt(ratio));  // keep Y0 Y1 > (nu01 Y1)^2
    m.shear_modulus_01 = 4e6 / 8.0;
    run_case(testing::make_sheet(testing::square_mesh(8), m, BendingModel::kShapeOperator), 7,
             45.0);
  }
}

TEST(Extremes, SliverTrianglesAndScaledMeshes) {
  auto sliver =
      rectangle_sheet(0.2, 2e-4, 10, 1, TriangulationPattern::kUniform);  // aspect ~1e-2 per cell
  ASSERT_TRUE(sliver.ok());
  run_case(testing::make_sheet(*sliver), 6, 30.0);
  for (double scale : {1e-3, 1e3}) {
    TriangleMesh mesh = testing::square_mesh(6);
    mesh.vertices *= scale;
    run_case(testing::make_sheet(mesh, testing::paper_material(1e-3 * scale)), 7, 60.0);
  }
}

TEST(Extremes, TwoTriangleSheetFoldsTo179Degrees) {
  const Sheet sheet = testing::make_sheet(testing::two_triangle_square(0.1));
  ModeOptions options;
  options.count = 7;
  const auto modes = compute_linear_modes(sheet, options);
  ASSERT_TRUE(modes.ok()) << modes.status().to_string();
  EXPECT_EQ(modes->rigid_mode_count, 6);
  ExtrapolationRequest request;
  request.modes = {{6, 1.0}};
  request.max_linearised_fold_angle_deg = 179.0;
  request.steps = 8;
  request.contact.mode = ContactMode::kOff;
  const auto result = extrapolate(sheet, *modes, request);
  expect_sound(sheet, result, request);
  ASSERT_TRUE(result.ok() && result->completed);
  EXPECT_NEAR(result->steps.back().max_fold_angle_deg, 179.0, 0.5);
}

}  // namespace
}  // namespace modalfold
