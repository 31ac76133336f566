#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/folding/extrapolation.h"
#include "core/modes/linear_modes.h"
#include "support/periodic_cells.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

constexpr double kCellSize = 0.1;  ///< [m]
constexpr int kCellQuads = 10;
/// The schedule: far beyond the few degrees where a fixed lattice stalls.
constexpr double kFoldAngleDeg = 40.0;
constexpr int kSteps = 8;
/// The schedule's angle is the linearised one; the reached fold is within this of it.
constexpr double kNearlyReached = 0.9;

ExtrapolationResult fold(const Sheet& sheet, const LinearModes& modes) {
  ExtrapolationRequest request;
  request.modes = {{modes.rigid_mode_count, 1.0}};
  request.max_linearised_fold_angle_deg = kFoldAngleDeg;
  request.steps = kSteps;
  request.keep_positions = false;
  auto result = extrapolate(sheet, modes, request);
  EXPECT_TRUE(result.ok()) << result.status().to_string();
  return result.ok() ? *result : ExtrapolationResult{};
}

double area(const LatticeVectors& a) { return a[0].cross(a[1]).norm(); }

TEST(FreeLatticeExtrapolation, FoldsFurtherWithLessStretchAndTheLatticeContracts) {
  const Sheet fixed = testing::periodic_cell(kCellQuads, kCellSize, false);
  const Sheet free = testing::periodic_cell(kCellQuads, kCellSize, true);
  // Modes stay at the rest lattice: both sheets have the same ones.
  const LinearModes modes = testing::modes_of(fixed, 6);
  const ExtrapolationResult held = fold(fixed, modes);
  const ExtrapolationResult relaxed = fold(free, modes);
  ASSERT_FALSE(relaxed.steps.empty());
  ASSERT_FALSE(held.steps.empty());
  EXPECT_TRUE(relaxed.completed) << relaxed.failure.to_string();
  const StepRecord& free_last = relaxed.steps.back();
  const StepRecord& fixed_last = held.steps.back();
  // The fixed lattice cannot contract: the fold stalls a few degrees in, stretching the cell.
  // The free one follows the schedule and, folding several times further, still stretches less.
  EXPECT_GT(free_last.max_fold_angle_deg, kNearlyReached * kFoldAngleDeg);
  EXPECT_GT(free_last.max_fold_angle_deg, 4.0 * fixed_last.max_fold_angle_deg);
  EXPECT_LT(free_last.max_in_plane_strain, fixed_last.max_in_plane_strain);
  // Every step reports its lattice; the fixed one stays at rest, the free one contracts.
  const LatticeVectors rest = *fixed.lattice_vectors(fixed.reference_positions());
  for (const StepRecord& step : held.steps) {
    ASSERT_TRUE(step.lattice_vectors.has_value());
    EXPECT_EQ(area(*step.lattice_vectors), area(rest));
  }
  double previous = area(rest);
  for (const StepRecord& step : relaxed.steps) {
    ASSERT_TRUE(step.lattice_vectors.has_value());
    EXPECT_LT(area(*step.lattice_vectors), previous) << "step " << step.step;
    previous = area(*step.lattice_vectors);
  }
  EXPECT_LT(previous, (1.0 - 1e-2) * area(rest));
}

}  // namespace
}  // namespace modalfold
