#include "core/modes/in_plane_rigid_modes.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "core/model/sheet.h"
#include "core/modes/linear_mode_steps.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::make_sheet;
using testing::share_in_eigenspace;
using testing::share_in_modes;

/// The flat 1 m square of the decoupling test: at 1 mm its lowest 30 modes hold the in-plane
/// block's 3 rigid ones only, at 8 cm also in-plane flexible ones.
constexpr double kDecouplingSide = 1.0;
constexpr int kCells = 12;
constexpr double kThin = 1e-3;
constexpr double kThick = 8e-2;
constexpr int kCount = 30;

enum class Support { kFree, kSimplySupported, kMirrorPlane };

Material material_of(bool orthotropic, double thickness) {
  if (!orthotropic) return testing::paper_material(thickness);
  OrthotropicMaterial material;
  material.thickness = thickness;
  return material;
}

/// The square, free, pinned in z along its boundary (in-plane motion stays free), or
/// mirrored across its x = min edge (its x DOFs there held: no in-plane shortcut).
Sheet square(bool orthotropic, double thickness, Support support) {
  SheetSpec spec;
  spec.mesh = testing::square_mesh(kCells, TriangulationPattern::kUniform, kDecouplingSide);
  spec.material = material_of(orthotropic, thickness);
  spec.bending = orthotropic ? BendingModel::kShapeOperator : BendingModel::kHinge;
  const double lo = spec.mesh.vertices.col(0).minCoeff();
  const double tolerance = 1e-9 * kDecouplingSide;
  if (support == Support::kSimplySupported) {
    const double hi = spec.mesh.vertices.col(0).maxCoeff();
    for (int v = 0; v < spec.mesh.vertex_count(); ++v) {
      const double x = spec.mesh.vertices(v, 0), y = spec.mesh.vertices(v, 1);
      if (std::min({x - lo, hi - x, y - lo, hi - y}) > tolerance) continue;
      VertexPin pin;
      pin.vertex = v;
      pin.axis[0] = pin.axis[1] = false;
      spec.boundary.pins.push_back(pin);
    }
  } else if (support == Support::kMirrorPlane) {
    MirrorPlane plane;
    plane.point = Eigen::Vector3d(lo, 0.0, 0.0);
    plane.normal = Eigen::Vector3d::UnitX();
    spec.boundary.mirror_planes.push_back(plane);
  }
  auto sheet = Sheet::create(std::move(spec));
  EXPECT_TRUE(sheet.ok()) << sheet.status().to_string();
  return std::move(sheet).value();
}

LinearModes modes_of(const Sheet& sheet, bool split) {
  ModeOptions options;
  options.count = kCount;
  options.split_decoupled = split;
  auto modes = compute_linear_modes(sheet, options);
  EXPECT_TRUE(modes.ok()) << modes.status().to_string();
  return modes.ok() ? *modes : LinearModes{};
}

TEST(InPlaneRigidModes, SplitSolveGivesTheWholeSolvesModesThinAndThickWithAndWithoutSupports) {
  for (bool orthotropic : {false, true}) {
    for (double thickness : {kThin, kThick}) {
      for (Support support : {Support::kFree, Support::kSimplySupported, Support::kMirrorPlane}) {
        SCOPED_TRACE(std::string(orthotropic ? "orthotropic" : "isotropic") + " h " +
                     std::to_string(thickness) + " support " +
                     std::to_string(static_cast<int>(support)));
        const Sheet sheet = square(orthotropic, thickness, support);
        const LinearModes split = modes_of(sheet, true);
        const LinearModes whole = modes_of(sheet, false);
        ASSERT_EQ(split.eigenvalues.size(), kCount);
        ASSERT_EQ(whole.eigenvalues.size(), kCount);
        EXPECT_EQ(split.blocks, 2);
        ASSERT_EQ(split.rigid_mode_count, whole.rigid_mode_count);
        // The shortcut only where the in-plane rigid motions are free, and never where an
        // in-plane flexible mode is among the wanted ones (thick sheets).
        int in_plane_flexible = 0;
        for (int i = whole.rigid_mode_count; i < kCount; ++i) {
          double out_of_plane = 0.0;
          for (int v = 0; v < sheet.vertex_count(); ++v)
            out_of_plane += std::pow(whole.vectors(3 * v + 2, i), 2);
          if (out_of_plane < 1e-12) ++in_plane_flexible;
        }
        EXPECT_EQ(thickness == kThick, in_plane_flexible > 0);
        EXPECT_EQ(split.in_plane_rigid_only,
                  support != Support::kMirrorPlane && thickness == kThin);
        for (int i = split.rigid_mode_count; i < kCount; ++i) {
          EXPECT_NEAR(split.eigenvalues[i] / whole.eigenvalues[i], 1.0, 1e-9) << i;
          EXPECT_NEAR(share_in_eigenspace(whole, split, i, sheet.lumped_mass(), 1e-6), 1.0, 1e-8)
              << i;
        }
        // The rigid modes span the same space as the whole solve's.
        std::vector<int> whole_rigid(static_cast<size_t>(whole.rigid_mode_count));
        std::iota(whole_rigid.begin(), whole_rigid.end(), 0);
        for (int i = 0; i < split.rigid_mode_count; ++i) {
          EXPECT_NEAR(share_in_modes(whole, whole_rigid, split.vectors.col(i), sheet.lumped_mass()),
                      1.0, 1e-8)
              << i;
        }
        for (int i = 0; i < kCount; ++i) EXPECT_LE(split.residuals[i], 1e-8) << i;
      }
    }
  }
}

TEST(InPlaneRigidModes, ModesAreMassOrthogonalAndBitForBitRepeatable) {
  const Sheet sheet = square(false, kThin, Support::kFree);
  const LinearModes a = modes_of(sheet, true);
  const LinearModes b = modes_of(sheet, true);
  ASSERT_TRUE(a.in_plane_rigid_only);
  EXPECT_EQ(a.rigid_mode_count, 6);
  EXPECT_EQ(a.eigenvalues, b.eigenvalues);
  EXPECT_EQ(a.vectors, b.vectors);
  const Eigen::MatrixXd gram = a.vectors.transpose() * sheet.lumped_mass().asDiagonal() * a.vectors;
  for (int i = 0; i < kCount; ++i) {
    EXPECT_NEAR(a.vectors.col(i).norm(), 1.0, 1e-12);
    for (int j = 0; j < kCount; ++j) {
      if (i == j) continue;
      EXPECT_LT(std::abs(gram(i, j)) / std::sqrt(gram(i, i) * gram(j, j)), 1e-8) << i << " " << j;
    }
  }
}

/// The in-plane block of a thin free square and its directly built rigid modes.
class InPlaneBlock : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    sheet_ = std::make_unique<Sheet>(square(GetParam(), kThin, Support::kFree));
    auto problem = assemble_mode_problem(*sheet_, ModeOptions{});
    ASSERT_TRUE(problem.ok());
    problem_ = std::move(*problem);
    auto blocks = mode_blocks(*sheet_, problem_, ModeOptions{});
    ASSERT_TRUE(blocks.ok() && blocks->size() == 2u);
    in_plane_ = std::move((*blocks)[1]);
    auto rigid = in_plane_rigid_modes(*sheet_, in_plane_);
    ASSERT_TRUE(rigid.has_value());
    rigid_ = std::move(*rigid);
  }
  std::unique_ptr<Sheet> sheet_;
  ModeProblem problem_;
  ModeBlock in_plane_;
  BlockModes rigid_;
};

TEST_P(InPlaneBlock, RigidModesAreTheThreeInPlaneMotionsMassOrthonormal) {
  ASSERT_EQ(rigid_.vectors.cols(), 3);
  const Eigen::MatrixXd gram =
      rigid_.vectors.transpose() * in_plane_.mass.asDiagonal() * rigid_.vectors;
  EXPECT_LT((gram - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  // K annihilates them to round-off: ||K r|| against ||K|| ||r||.
  const Eigen::MatrixXd Kr = in_plane_.stiffness.selfadjointView<Eigen::Upper>() * rigid_.vectors;
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(Kr.col(k).norm() / (problem_.stiffness_norm * rigid_.vectors.col(k).norm()), 1e-12);
    EXPECT_LE(std::abs(rigid_.values[k]), problem_.rigid_noise);
  }
}

TEST_P(InPlaneBlock, FlexibleBoundHoldsBelowTheFirstFlexibleEigenvalueAndFailsAboveIt) {
  // The proof is sound (it must fail above the block's fourth eigenvalue, Weyl) and sharp
  // enough to be useful (it holds at half of it).
  // The block's spectrum, densely: its fourth eigenvalue is its first flexible one.
  const Eigen::VectorXd scale = in_plane_.mass.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd K = Eigen::MatrixXd(
      Eigen::SparseMatrix<double>(in_plane_.stiffness.selfadjointView<Eigen::Upper>()));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> spectrum(scale.asDiagonal() * K *
                                                                scale.asDiagonal());
  ASSERT_EQ(spectrum.info(), Eigen::Success);
  EXPECT_LT(std::abs(spectrum.eigenvalues()[2]), 1e-8 * spectrum.eigenvalues()[3]);
  const double first_flexible = spectrum.eigenvalues()[3];
  ASSERT_GT(first_flexible, 0.0);
  EXPECT_TRUE(
      flexible_modes_lie_above(*sheet_, in_plane_, rigid_.vectors, 0.5 * first_flexible, 1));
  EXPECT_FALSE(
      flexible_modes_lie_above(*sheet_, in_plane_, rigid_.vectors, 1.01 * first_flexible, 1));
}

INSTANTIATE_TEST_SUITE_P(IsotropicAndOrthotropic, InPlaneBlock, ::testing::Bool());

}  // namespace
}  // namespace modalfold
