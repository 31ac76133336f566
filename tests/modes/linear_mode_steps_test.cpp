#include "core/modes/linear_mode_steps.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core/model/sheet.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

TEST(LinearModeSteps, InfinityNormCountsBothTrianglesOfTheUpperStorage) {
  Eigen::Matrix3d full;
  full << 4, -1, 2, -1, 3, 0, 2, 0, -5;
  const SparseUpper sparse = full.sparseView();
  const SparseUpper upper = sparse.triangularView<Eigen::Upper>();
  EXPECT_DOUBLE_EQ(symmetric_infinity_norm(upper), full.cwiseAbs().rowwise().sum().maxCoeff());
}

TEST(LinearModeSteps, DegenerateGroupsAreRunsOfNearlyEqualEigenvaluesFromTheFirstFlexible) {
  Eigen::VectorXd values(8);
  values << 0.0, 0.0, 1.0, 2.0, 2.0 * (1 + 1e-9), 3.0, 4.0, 4.0;
  const auto groups = degenerate_groups(values, 2, 1e-6);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0], (std::vector<int>{3, 4}));
  EXPECT_EQ(groups[1], (std::vector<int>{6, 7}));
  // The rigid pair before `first` is not a group.
  EXPECT_TRUE(degenerate_groups(values, 2, 1e-12).size() == 1u);
}

TEST(LinearModeSteps, RequestIsCheckedBeforeAnythingIsAssembled) {
  const Sheet sheet = testing::make_sheet(testing::square_mesh(4));
  ModeOptions options;
  options.count = 0;
  EXPECT_EQ(check_mode_request(sheet, options).code(), StatusCode::kInvalidArgument);
  options.count = max_mode_count(sheet) + 1;
  EXPECT_EQ(check_mode_request(sheet, options).code(), StatusCode::kInvalidArgument);
  options.count = 10;
  EXPECT_TRUE(check_mode_request(sheet, options).ok());
}

TEST(LinearModeSteps, StepsInOrderGiveWhatComputeLinearModesGives) {
  const Sheet sheet = testing::make_sheet(testing::square_mesh(8));
  for (bool split : {true, false}) {
    SCOPED_TRACE(split);
    ModeOptions options;
    options.count = 12;
    options.split_decoupled = split;
    const auto problem = assemble_mode_problem(sheet, options);
    ASSERT_TRUE(problem.ok()) << problem.status().to_string();
    EXPECT_GT(problem->trial, 0.0);
    EXPECT_GT(problem->stiffness_norm, 0.0);
    const auto blocks = mode_blocks(sheet, *problem, options);
    ASSERT_TRUE(blocks.ok()) << blocks.status().to_string();
    // A flat sheet at rest decouples its out-of-plane and in-plane motions.
    ASSERT_EQ(blocks->size(), split ? 2u : 1u);
    size_t rows = 0;
    for (const ModeBlock& block : *blocks) rows += block.rows.size();
    EXPECT_EQ(static_cast<int>(rows), sheet.mode_dofs().free_count());
    LinearModes modes;
    const auto solved = solve_mode_blocks(sheet, *problem, *blocks, options, {}, modes);
    ASSERT_TRUE(solved.ok()) << solved.status().to_string();
    ASSERT_TRUE(pick_smallest_modes(sheet, *blocks, *solved, options.count, modes).ok());
    ASSERT_TRUE(check_modes(sheet, *problem, *blocks, options, modes).ok());
    EXPECT_EQ(modes.rigid_mode_count, 6);
    const auto whole = compute_linear_modes(sheet, options);
    ASSERT_TRUE(whole.ok()) << whole.status().to_string();
    EXPECT_EQ(modes.eigenvalues, whole->eigenvalues);
    EXPECT_EQ(modes.vectors, whole->vectors);
    EXPECT_EQ(modes.residuals, whole->residuals);
  }
}

TEST(LinearModeSteps, TooFewPairsIsANumericalFailure) {
  const Sheet sheet = testing::make_sheet(testing::square_mesh(4));
  std::vector<ModeBlock> blocks(1);
  blocks[0].rows = {0, 1};
  std::vector<BlockModes> solved(1);
  solved[0].values = Eigen::VectorXd::Ones(2);
  solved[0].vectors = Eigen::MatrixXd::Identity(2, 2);
  LinearModes modes;
  EXPECT_EQ(pick_smallest_modes(sheet, blocks, solved, 3, modes).code(),
            StatusCode::kNumericalFailure);
}

}  // namespace
}  // namespace modalfold
