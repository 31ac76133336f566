// Linear modes of the simply supported square against Kirchhoff plate theory
// (bench/tradeoff/plate_theory.h), the paper's material on the uniform-diagonal grids.
//
// What the measurements show (first 10 flexible modes, 10 -> 160 cells per side):
// * shape operator: every mode converges; asymptotically all are stiffer than the plate
//   with error ~ A/N (first order: the boundary row of triangles, whose shape operators miss
//   the absent flaps' terms), the lowest mode's N·error going 0.73, 0.87, 0.93, 0.97, 0.98.
//   The interior error is second order and of the opposite sign, and it dominates the higher
//   modes on coarse meshes ((1,4): −22 % at 10 cells, −5.5 % at 20, −1.1 % at 40). The
//   plate's degenerate pairs (m,n), (n,m) are split by the mesh at second order (largest
//   split 4.1e-2, 1.2e-2, 2.9e-3, 7.3e-4).
// * hinge: converges, but not to the plate: λ_h/λ of the lowest mode goes 5.11, 5.27, 5.32,
//   5.33, 5.34 (other modes 3.5–5.3×, pairs split by 16–38 %): the hinge energy on this
//   triangulation has a stiffer, anisotropic continuum limit (docs/model.md#hinge-bending's 3× for
//   cylinders across the grid lines is the same effect).

#include "bench/tradeoff/plate_theory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <utility>

#include "core/model/sheet.h"
#include "plate_runs.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using bench::compare_with_plate;
using bench::PlateComparison;
using bench::PlateMode;

constexpr double kPlateSide = 0.2;   // [m]
constexpr int kPlateModes = 10;      // flexible modes compared
constexpr int kPlateModeCount = 14;  // computed: a few beyond the compared ones
constexpr int kPlateResolutions[] = {10, 20, 40};

// Shape operator, first order: the error is A/N with A ≈ 1 for the lowest mode (measured
// N·error → 0.98 at 160 cells); this bound allows 1.5× that constant over all 10 modes
// from 20 cells on (at 10 the second-order interior error of the high modes still dominates).
constexpr double kFirstOrderConstant = 1.5;
constexpr int kFirstOrderFrom = 20;
// The lowest mode's error halves per refinement asymptotically (measured 1.69, 1.86 at
// 10 -> 20 -> 40, approaching 2 from below as the opposite-sign second-order part fades);
// a ratio below this means the convergence is slower than first order.
constexpr double kMinFirstOrderRatio = 1.6;
// Pair splitting converges at second order (measured ratios 3.55, 3.95); 2^1.5: order 1.5.
constexpr double kMinSplittingRatio = 2.83;
// Shapes: 1 − MAC at 40 cells is 1.4e-4 (decreasing ~5× per refinement).
constexpr double kMinMacAt40 = 0.9995;
// Hinge: the change of λ_h/λ per refinement shrinks ~3× (measured 0.16, 0.050, 0.016).
constexpr double kPlateMaxHingeChangeRatio = 0.5;
// Hinge vs plate: at least this factor on every compared mode (measured 2.8–5.3× at 10
// cells, 3.5–5.3× at 40).
constexpr double kPlateMinHingeStiffening = 2.0;

std::vector<PlateMode> plate() {
  return bench::simply_supported_plate_modes(kPlateSide, kPlateSide, testing::paper_material(),
                                             kPlateModes);
}

Sheet supported_sheet(int cells, BendingModel bending, bool pin_in_plane = true) {
  SheetSpec spec;
  spec.mesh = testing::square_mesh(cells, TriangulationPattern::kUniform, kPlateSide);
  spec.material = testing::paper_material();
  spec.bending = bending;
  spec.boundary = bench::simple_support(spec.mesh);
  for (VertexPin& pin : spec.boundary.pins) pin.axis[0] = pin.axis[1] = pin_in_plane;
  auto sheet = Sheet::create(std::move(spec));
  EXPECT_TRUE(sheet.ok()) << sheet.status().to_string();
  return std::move(sheet).value();
}

struct PlateMeasured {
  LinearModes modes;
  PlateComparison plate;
};

PlateMeasured measure_plate(int cells, BendingModel bending) {
  const Sheet sheet = supported_sheet(cells, bending);
  PlateMeasured m;
  m.modes = testing::modes_of(sheet, kPlateModeCount);
  m.plate = compare_with_plate(sheet.mesh(), m.modes.eigenvalues, m.modes.vectors,
                               m.modes.rigid_mode_count, plate());
  return m;
}

/// Both models at every resolution of kResolutions, computed once for the suite.
class SupportedSquare : public testing::PlateRunsSuite<PlateMeasured> {
 protected:
  static void SetUpTestSuite() { measure_once(kPlateResolutions, measure_plate); }
};

TEST(SimplySupportedPlate, AnalyticSpectrumOfTheSquareHasItsPairs) {
  // (m² + n²)² on a square: 4, 25, 25, 64, 100, 100, 169, 169, 289, 289 times λ₁₁ / 4.
  const int expected_sum_of_squares[kPlateModes] = {2, 5, 5, 8, 10, 10, 13, 13, 17, 17};
  const IsotropicMaterial material = testing::paper_material();
  const double D = material.youngs_modulus * std::pow(material.thickness, 3) /
                   (12.0 * (1.0 - material.poisson_ratio * material.poisson_ratio));
  const double k = std::numbers::pi * std::numbers::pi / (kPlateSide * kPlateSide);
  const std::vector<PlateMode> modes = plate();
  for (int i = 0; i < kPlateModes; ++i) {
    const PlateMode& mode = modes[static_cast<size_t>(i)];
    EXPECT_EQ(mode.m * mode.m + mode.n * mode.n, expected_sum_of_squares[i]) << i;
    const double s = expected_sum_of_squares[i];
    EXPECT_NEAR(mode.eigenvalue / (D * k * k * s * s / (material.density * material.thickness)),
                1.0, 1e-14)
        << i;
  }
  const auto groups = bench::plate_degenerate_groups(plate());
  const std::vector<std::vector<int>> expected{{0}, {1, 2}, {3}, {4, 5}, {6, 7}, {8, 9}};
  EXPECT_EQ(groups, expected);
}

TEST(SimplySupportedPlate, RectangleOrdersModesByWavenumber) {
  // a = 2b: λ ∝ (m²/4 + n²)² = 1.25², 2², 3.25², 4.25² for (1,1), (2,1), (3,1), (1,2).
  const auto modes =
      bench::simply_supported_plate_modes(2 * kPlateSide, kPlateSide, testing::paper_material(), 4);
  ASSERT_EQ(modes.size(), 4u);
  const std::pair<int, int> expected[] = {{1, 1}, {2, 1}, {3, 1}, {1, 2}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(std::make_pair(modes[i].m, modes[i].n), expected[i]) << i;
  }
  EXPECT_NEAR(modes[3].eigenvalue / modes[0].eigenvalue, std::pow(4.25 / 1.25, 2), 1e-12);
}

TEST_F(SupportedSquare, PinningOnlyTheOutOfPlaneDofGivesTheSameTransverseSpectrum) {
  // Flat rest state: in-plane and transverse motion decouple, so holding u, v on the edges
  // changes only the (far stiffer) in-plane modes; z-only pins leave the 3 in-plane rigid ones.
  constexpr int kCells = 20;
  const LinearModes z_only = testing::modes_of(
      supported_sheet(kCells, BendingModel::kShapeOperator, false), kPlateModeCount);
  const LinearModes& all = measured(kCells, BendingModel::kShapeOperator).modes;
  EXPECT_EQ(all.rigid_mode_count, 0);
  ASSERT_EQ(z_only.rigid_mode_count, 3);
  for (int k = 0; k < kPlateModes; ++k) {
    EXPECT_NEAR(z_only.eigenvalues[3 + k] / all.eigenvalues[k], 1.0, 1e-9) << k;
  }
}

TEST_F(SupportedSquare, ShapeOperatorConvergesToThePlateAtFirstOrder) {
  double previous = std::numeric_limits<double>::infinity();
  for (int cells : kPlateResolutions) {
    const PlateComparison& c = measured(cells, BendingModel::kShapeOperator).plate;
    EXPECT_LT(c.max_abs_error(), previous) << cells;
    previous = c.max_abs_error();
    if (cells >= kFirstOrderFrom) {
      EXPECT_LT(c.max_abs_error(), kFirstOrderConstant / cells) << cells;
    }
  }
  const double e20 = measured(20, BendingModel::kShapeOperator).plate.relative_error[0];
  const double e40 = measured(40, BendingModel::kShapeOperator).plate.relative_error[0];
  EXPECT_GT(e40, 0.0) << "the boundary error makes the lowest mode stiffer";
  EXPECT_GT(e20 / e40, kMinFirstOrderRatio);
  EXPECT_GT(measured(40, BendingModel::kShapeOperator).plate.min_mac(), kMinMacAt40);
}

TEST_F(SupportedSquare, ShapeOperatorFindsThePlatesDegeneratePairs) {
  const PlateComparison& c20 = measured(20, BendingModel::kShapeOperator).plate;
  const PlateComparison& c40 = measured(40, BendingModel::kShapeOperator).plate;
  ASSERT_EQ(c40.pair_splitting.size(), 4u);
  // A pair is found as a pair: split far less than the eigenvalue error, and less each time.
  EXPECT_LT(c40.max_splitting(), c40.max_abs_error());
  EXPECT_GT(c20.max_splitting() / c40.max_splitting(), kMinSplittingRatio);
}

TEST_F(SupportedSquare, HingeModelConvergesToAStifferLimitThanThePlate) {
  double ratio[3];
  for (int i = 0; i < 3; ++i) {
    const PlateComparison& c = measured(kPlateResolutions[i], BendingModel::kHinge).plate;
    ratio[i] = 1.0 + c.relative_error[0];
    EXPECT_GT(c.relative_error.minCoeff(), kPlateMinHingeStiffening - 1.0) << kPlateResolutions[i];
  }
  EXPECT_LT(std::abs(ratio[2] - ratio[1]),
            kPlateMaxHingeChangeRatio * std::abs(ratio[1] - ratio[0]));
}

}  // namespace
}  // namespace modalfold
