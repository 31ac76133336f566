#include "core/modes/linear_modes.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::make_sheet;
using testing::share_in_eigenspace;

// docs/model.md#linear-modes: the reference implementation on square20x20 (hinge, Y = 4 MPa, nu =
// 0.2, h = 1 mm, rho = 500), modes 6..10.
constexpr double kReferenceMassFree[] = {1.345626e-2, 2.468501e-2, 4.467634e-2, 8.496954e-2,
                                         1.316644e-1};
constexpr double kReferenceLumped[] = {340.6170, 613.4902, 1106.014, 2170.770, 3306.554};
// Issue #3: match to 1e-6 relative (the figures carry 7 significant digits, <= 3.7e-7 rounding).
constexpr double kReferenceTolerance = 1e-6;

class ReferenceSquare : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sheet_ = new Sheet(make_sheet(testing::example_mesh("square20x20.obj")));
  }
  static void TearDownTestSuite() { delete sheet_; }
  static Sheet* sheet_;
};
Sheet* ReferenceSquare::sheet_ = nullptr;

/// The modes of `sheet` with default options but `count`.
StatusOr<LinearModes> modes_with_count(const Sheet& sheet, int count) {
  ModeOptions options;
  options.count = count;
  return compute_linear_modes(sheet, options);
}

/// Modes 6..10 of `sheet` under `mass` against the reference implementation's figures.
void expect_reference_eigenvalues(const Sheet& sheet, MassModel mass,
                                  const double (&reference)[5]) {
  ModeOptions options;
  options.count = 11;
  options.mass = mass;
  const auto modes = compute_linear_modes(sheet, options);
  ASSERT_TRUE(modes.ok()) << modes.status().to_string();
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(modes->eigenvalues[6 + i] / reference[i], 1.0, kReferenceTolerance) << i;
  }
}

TEST_F(ReferenceSquare, MassFreeEigenvaluesMatchReference) {
  expect_reference_eigenvalues(*sheet_, MassModel::kNone, kReferenceMassFree);
}

TEST_F(ReferenceSquare, LumpedMassEigenvaluesMatchReference) {
  expect_reference_eigenvalues(*sheet_, MassModel::kLumped, kReferenceLumped);
}

TEST_F(ReferenceSquare, FreeSheetHasSixRigidModesOrthogonalEigenvectorsAndSmallResiduals) {
  ModeOptions options;
  options.count = 30;
  const auto modes = compute_linear_modes(*sheet_, options);
  ASSERT_TRUE(modes.ok()) << modes.status().to_string();
  EXPECT_EQ(modes->rigid_mode_count, 6);
  const Eigen::VectorXd& m = sheet_->lumped_mass();
  const Eigen::MatrixXd& U = modes->vectors;
  const Eigen::MatrixXd gram = U.transpose() * m.asDiagonal() * U;
  // M-orthogonality among the flexible modes (the rigid block is any basis of the null space).
  for (int i = 6; i < options.count; ++i) {
    EXPECT_NEAR(U.col(i).norm(), 1.0, 1e-12);
    for (int j = 0; j < options.count; ++j) {
      if (i != j) {
        EXPECT_LT(std::abs(gram(i, j)) / std::sqrt(gram(i, i) * gram(j, j)), 1e-8) << i << " " << j;
      }
    }
  }
  for (int i = 0; i < options.count; ++i) EXPECT_LE(modes->residuals[i], 1e-8) << i;
  // The uniform-diagonal square is symmetric only about its diagonals: its symmetry group
  // has no 2-D representation, so no mode is degenerate.
  EXPECT_TRUE(modes->degenerate_groups.empty());
  // Modes 6..29 are out of plane (docs/model.md#linear-modes).
  for (int i = 6; i < options.count; ++i) {
    double in_plane = 0.0;
    for (int v = 0; v < sheet_->vertex_count(); ++v)
      in_plane += U.col(i).segment<2>(3 * v).squaredNorm();
    EXPECT_LT(in_plane, 1e-12) << i;
  }
}

TEST(LinearModes, FourFoldSymmetricSquaresHaveDegeneratePairs) {
  // The cross and pinwheel triangulations keep the square's 90° rotation: its 2-D
  // representations give exactly degenerate pairs, which must be reported as groups.
  for (TriangulationPattern pattern :
       {TriangulationPattern::kCross, TriangulationPattern::kRotational}) {
    const Sheet sheet = make_sheet(testing::square_mesh(10, pattern));
    ModeOptions options;
    options.count = 20;
    const auto modes = compute_linear_modes(sheet, options);
    ASSERT_TRUE(modes.ok()) << modes.status().to_string();
    ASSERT_FALSE(modes->degenerate_groups.empty());
    for (const auto& group : modes->degenerate_groups) {
      EXPECT_EQ(group.size(), 2u);
      EXPECT_NEAR(modes->eigenvalues[group.front()] / modes->eigenvalues[group.back()], 1.0, 1e-6);
    }
  }
}

TEST(LinearModes, DecoupledBlocksGiveTheWholeProblemsModes) {
  // A flat sheet at rest: out-of-plane and in-plane motion decouple, and the two blocks
  // solved apart must give the spectrum and eigenvectors of the whole problem solved at once.
  // At 1 mm the lowest 30 hold the in-plane block's 3 rigid modes only; at 8 cm (on a 1 m
  // sheet) also in-plane flexible modes, more than the in-plane block is first asked for, so
  // it must be asked again.
  for (double thickness : {1e-3, 8e-2}) {
    for (BendingModel bending : {BendingModel::kHinge, BendingModel::kShapeOperator}) {
      SCOPED_TRACE(std::to_string(thickness) +
                   (bending == BendingModel::kHinge ? " hinge" : " shape operator"));
      const Sheet sheet = make_sheet(testing::square_mesh(12, TriangulationPattern::kUniform, 1.0),
                                     testing::paper_material(thickness), bending);
      ModeOptions options;
      options.count = 30;
      const auto split = compute_linear_modes(sheet, options);
      options.split_decoupled = false;
      const auto whole = compute_linear_modes(sheet, options);
      ASSERT_TRUE(split.ok() && whole.ok())
          << split.status().to_string() << whole.status().to_string();
      EXPECT_EQ(split->blocks, 2);
      EXPECT_EQ(whole->blocks, 1);
      ASSERT_EQ(split->rigid_mode_count, 6);
      ASSERT_EQ(whole->rigid_mode_count, 6);
      int in_plane_flexible = 0;
      for (int i = 6; i < options.count; ++i) {
        EXPECT_NEAR(split->eigenvalues[i] / whole->eigenvalues[i], 1.0, 1e-9)
            << thickness << " " << i;
        EXPECT_NEAR(share_in_eigenspace(*whole, *split, i, sheet.lumped_mass(), 1e-6), 1.0, 1e-8)
            << i;
        double out_of_plane = 0.0;
        for (int v = 0; v < sheet.vertex_count(); ++v)
          out_of_plane += std::pow(split->vectors(3 * v + 2, i), 2);
        if (out_of_plane < 1e-12) ++in_plane_flexible;
      }
      for (int i = 0; i < options.count; ++i) EXPECT_LE(split->residuals[i], 1e-8) << i;
      if (thickness > 1e-2) {
        EXPECT_GT(in_plane_flexible, 5);  // more than the first ask's 8 in-plane modes less 3 rigid
        EXPECT_GE(split->factorizations, 3);  // the in-plane block solved again
      } else {
        EXPECT_EQ(in_plane_flexible, 0);
      }
    }
  }
}

TEST(LinearModes, CurvedRestShapeIsSolvedWhole) {
  // A cylindrical patch couples out-of-plane and in-plane motion: no split. Its smooth trial
  // fields stretch it, so the first shift is far too low; the second, from the first
  // flexible eigenvalue, must find all six rigid modes (the first found three).
  TriangleMesh mesh = testing::square_mesh(10);
  for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v)
    mesh.vertices(v, 2) = 2.0 * std::pow(mesh.vertices(v, 0), 2);
  const auto modes = modes_with_count(make_sheet(mesh), 12);
  ASSERT_TRUE(modes.ok()) << modes.status().to_string();
  EXPECT_EQ(modes->blocks, 1);
  EXPECT_EQ(modes->factorizations, 2);
  EXPECT_EQ(modes->rigid_mode_count, 6);
  for (int i = 0; i < 12; ++i) EXPECT_LE(modes->residuals[i], 1e-8) << i;
}

TEST(LinearModes, SimplySupportedSheetKeepsItsThreeInPlaneRigidModes) {
  // Boundary pinned in z only: in-plane translation and rotation about z stay free. The trial
  // fields overestimate the first flexible eigenvalue here, and with the first shift alone
  // Lanczos finds 2 of the 3 rigid modes on this 80x80 sheet (checked); with the shift taken
  // again from the first flexible eigenvalue it must find all 3, split or whole.
  TriangleMesh mesh = testing::square_mesh(80);
  const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = mesh.vertices.colwise().maxCoeff().transpose();
  SheetSpec spec;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const double x = mesh.vertices(v, 0), y = mesh.vertices(v, 1);
    const double tolerance = 1e-9 * (hi - lo).norm();
    if (std::min({x - lo.x(), hi.x() - x, y - lo.y(), hi.y() - y}) > tolerance) continue;
    VertexPin pin;
    pin.vertex = v;
    pin.axis[0] = pin.axis[1] = false;
    spec.boundary.pins.push_back(pin);
  }
  spec.mesh = std::move(mesh);
  const auto sheet = Sheet::create(spec);
  ASSERT_TRUE(sheet.ok()) << sheet.status().to_string();
  for (bool split : {true, false}) {
    ModeOptions options;
    options.count = 12;
    options.split_decoupled = split;
    const auto modes = compute_linear_modes(*sheet, options);
    ASSERT_TRUE(modes.ok()) << modes.status().to_string();
    EXPECT_EQ(modes->blocks, split ? 2 : 1);
    EXPECT_EQ(modes->rigid_mode_count, 3) << split;
    for (int i = 0; i < options.count; ++i)
      EXPECT_LE(modes->residuals[i], 1e-8) << split << " " << i;
  }
}

TEST_F(ReferenceSquare, DeterministicAcrossRuns) {
  ModeOptions options;
  options.count = 12;
  const auto a = compute_linear_modes(*sheet_, options);
  const auto b = compute_linear_modes(*sheet_, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->eigenvalues, b->eigenvalues);
  EXPECT_EQ(a->vectors, b->vectors);
}

TEST_F(ReferenceSquare, CancellationIsHonoured) {
  ModeOptions options;
  options.count = 20;
  const auto modes = compute_linear_modes(
      *sheet_, options, [](const ModeProgress& p) { return p.phase != ModePhase::kEigensolve; });
  ASSERT_FALSE(modes.ok());
  EXPECT_EQ(modes.status().code(), StatusCode::kCancelled);
}

TEST(LinearModes, BitForBitWhateverOpenMPsProcessWideThreadCount) {
  // Bits may follow `threads` only. OpenMP's process-wide count (OMP_NUM_THREADS, else the
  // machine's cores) reaches the eigen solver's dense products (Eigen splits them by it): the
  // modes must not change with it, or one scene would give other bits on another machine.
  const Sheet sheet = make_sheet(testing::example_mesh("square40x40.obj"));
  ModeOptions options;
  options.count = 20;
  options.threads = 1;
  const int process_wide = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = compute_linear_modes(sheet, options);
  omp_set_num_threads(4);
  const auto four = compute_linear_modes(sheet, options);
  omp_set_num_threads(process_wide);
  ASSERT_TRUE(one.ok()) << one.status().to_string();
  ASSERT_TRUE(four.ok()) << four.status().to_string();
  ASSERT_EQ(one->vectors.cols(), four->vectors.cols());
  EXPECT_TRUE((one->eigenvalues.array() == four->eigenvalues.array()).all());
  EXPECT_TRUE((one->vectors.array() == four->vectors.array()).all());
}

TEST(LinearModes, RejectsBadCount) {
  const Sheet sheet = make_sheet(testing::square_mesh(3));
  ModeOptions options;
  options.count = 0;
  EXPECT_EQ(compute_linear_modes(sheet, options).status().code(), StatusCode::kInvalidArgument);
  options.count = sheet.dof_count();
  EXPECT_EQ(compute_linear_modes(sheet, options).status().code(), StatusCode::kInvalidArgument);
  // Every vertex pinned: no count can be valid, and the message says why (it used to read
  // "count: must be in [1, -1]").
  SheetSpec pinned;
  pinned.mesh = testing::square_mesh(3);
  for (int v = 0; v < pinned.mesh.vertex_count(); ++v) pinned.boundary.pins.push_back(VertexPin{v});
  const Sheet immobile = std::move(Sheet::create(pinned)).value();
  options.count = 1;
  const auto none = compute_linear_modes(immobile, options);
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(none.status().message().find("free degrees of freedom"), std::string::npos)
      << none.status().message();
}

TEST(LinearModes, EveryModeOfASmallSheetAgreesWithTheSmallestFew) {
  // 16 vertices, 48 DOFs: 47 modes is more than Lanczos can hold (with its guard modes), so
  // that request is solved densely; its first modes must be those of the sparse solve.
  const Sheet sheet = make_sheet(testing::square_mesh(3));
  ModeOptions few;
  few.count = 12;
  ModeOptions all;
  all.count = sheet.dof_count() - 1;
  const auto sparse = compute_linear_modes(sheet, few);
  const auto dense = compute_linear_modes(sheet, all);
  ASSERT_TRUE(sparse.ok()) << sparse.status().to_string();
  ASSERT_TRUE(dense.ok()) << dense.status().to_string();
  ASSERT_EQ(dense->eigenvalues.size(), all.count);
  EXPECT_EQ(dense->rigid_mode_count, 6);
  EXPECT_EQ(sparse->rigid_mode_count, 6);
  for (int i = 1; i < all.count; ++i) EXPECT_LE(dense->eigenvalues[i - 1], dense->eigenvalues[i]);
  const double scale = sparse->eigenvalues[few.count - 1];
  for (int i = 0; i < few.count; ++i) {
    EXPECT_NEAR(dense->eigenvalues[i], sparse->eigenvalues[i], 1e-9 * scale) << "mode " << i;
  }
  for (int i = 0; i < all.count; ++i) EXPECT_LE(dense->residuals[i], 1e-8) << "mode " << i;
}

TEST(LinearModes, LongStripIsResolvedDownToTheRoundOffFloor) {
  // 800 x 4 cells over 0.8 m: the out-of-plane block's condition grows as cells^4, and the
  // residual of a converged pair sits at the round-off of evaluating it, 7e-6 here (it used
  // to fail as "the eigen solve did not resolve it" against a fixed 1e-6).
  SheetSpec spec;
  spec.mesh =
      std::move(rectangle_sheet(0.8, 0.004, 800, 4, TriangulationPattern::kUniform)).value();
  const Sheet strip = std::move(Sheet::create(std::move(spec))).value();
  ModeOptions options;
  options.count = 10;
  const auto modes = compute_linear_modes(strip, options);
  ASSERT_TRUE(modes.ok()) << modes.status().to_string();
  EXPECT_EQ(modes->rigid_mode_count, 6);
  EXPECT_GT(modes->residuals.maxCoeff(), 1e-6);  // the regime under test
  EXPECT_LT(modes->residuals.maxCoeff(), 1e-4);
  // Resolved: the flexible modes are M-orthogonal as exact eigenvectors are.
  const Eigen::MatrixXd& U = modes->vectors;
  const Eigen::MatrixXd gram = U.transpose() * strip.lumped_mass().asDiagonal() * U;
  for (int i = 6; i < options.count; ++i) {
    for (int j = 6; j < options.count; ++j) {
      if (i == j) continue;
      EXPECT_LT(std::abs(gram(i, j)) / std::sqrt(gram(i, i) * gram(j, j)), 1e-8) << i << " " << j;
    }
  }
}

TEST(LinearModes, TwoTrianglesHaveSixRigidModesAndOneHingeMode) {
  // The shift from the trial quotient was below the round-off of K here, so K - sigma M did
  // not factor ("not positive definite"); a block this small is solved densely instead.
  const auto modes = modes_with_count(make_sheet(testing::two_triangle_square(1.0)), 8);
  ASSERT_TRUE(modes.ok()) << modes.status().to_string();
  EXPECT_EQ(modes->rigid_mode_count, 6);
  // Mode 6 bends the one hinge (out of plane only), mode 7 stretches (in plane only).
  const Eigen::VectorXd& hinge = modes->vectors.col(6);
  for (int v = 0; v < 4; ++v) EXPECT_LT(hinge.segment<2>(3 * v).norm(), 1e-9 * hinge.norm());
  EXPECT_GT(modes->eigenvalues[7], 1e3 * modes->eigenvalues[6]);
  for (int i = 0; i < 8; ++i) EXPECT_LE(modes->residuals[i], 1e-8) << i;
}

TEST(LinearModes, VertexNoFaceUsesStaysPutAndAddsNoMode) {
  TriangleMesh mesh = testing::square_mesh(4);
  const int stray = mesh.vertex_count();
  mesh.vertices.conservativeResize(stray + 1, 3);
  mesh.vertices.row(stray) << 0.3, 0.7, 0.2;
  const Sheet with_stray = make_sheet(mesh);
  const Sheet without = make_sheet(testing::square_mesh(4));
  ModeOptions options;
  options.count = 12;
  const auto a = compute_linear_modes(with_stray, options);
  const auto b = compute_linear_modes(without, options);
  ASSERT_TRUE(a.ok()) << a.status().to_string();  // was: K - sigma M not positive definite
  ASSERT_TRUE(b.ok()) << b.status().to_string();
  EXPECT_EQ(a->rigid_mode_count, 6);
  for (int i = 0; i < options.count; ++i) {
    EXPECT_NEAR(a->eigenvalues[i], b->eigenvalues[i], 1e-9 * b->eigenvalues[options.count - 1])
        << "mode " << i;
    EXPECT_EQ(a->vectors.col(i).segment<3>(3 * stray).norm(), 0.0) << "mode " << i;
  }
}

TEST(LinearModes, RigidModeCountFollowsThePins) {
  // One pinned row is a line support: rotation about it stays free (1 rigid mode). Two rows
  // clamp the edge: no rigid mode. Counted from the spectrum, never assumed.
  for (int rows : {1, 2}) {
    SheetSpec spec;
    spec.mesh = testing::square_mesh(6);
    for (int v = 0; v < 7 * rows; ++v) spec.boundary.pins.push_back(VertexPin{v});
    auto sheet = Sheet::create(spec);
    ASSERT_TRUE(sheet.ok());
    ModeOptions options;
    options.count = 8;
    const auto modes = compute_linear_modes(*sheet, options);
    ASSERT_TRUE(modes.ok()) << modes.status().to_string();
    EXPECT_EQ(modes->rigid_mode_count, rows == 1 ? 1 : 0) << rows;
    EXPECT_GT(modes->eigenvalues[rows == 1 ? 1 : 0], 0.0);
  }
}

TEST(LinearModes, EigenvaluesScaleWithModulusAndModesDoNot) {
  const Sheet a = make_sheet(testing::square_mesh(8), IsotropicMaterial{4e6, 0.2, 1e-3, 500});
  const Sheet b = make_sheet(testing::square_mesh(8), IsotropicMaterial{4e12, 0.2, 1e-3, 500});
  ModeOptions options;
  options.count = 10;
  const auto ma = compute_linear_modes(a, options);
  const auto mb = compute_linear_modes(b, options);
  ASSERT_TRUE(ma.ok() && mb.ok());
  EXPECT_EQ(ma->rigid_mode_count, 6);
  EXPECT_EQ(mb->rigid_mode_count, 6);
  for (int i = 6; i < 10; ++i) EXPECT_NEAR(mb->eigenvalues[i] / ma->eigenvalues[i], 1e6, 1e-3);
}

TEST(LinearModes, MicronThinSheetKeepsSixRigidModesAndBendsAsThicknessSquared) {
  // At 1 µm on the 20×20 sheet (bending forces 3e-10 of the membrane's) the rigid
  // eigenvalues' round-off (~1e-8 1/s²) is 1e-5 of the first flexible one: the old
  // threshold, relative to the first flexible eigenvalue, counted 3 rigid modes here.
  // At a flat rest state out-of-plane stiffness is bending alone (∝ h³) and the mass ∝ h,
  // so the bending eigenvalues scale as h², up to the round-off of the membrane terms that
  // vanish there: ε / (bending / membrane) ≈ 7e-7 relative at 1 µm.
  const TriangleMesh mesh = testing::example_mesh("square20x20.obj");
  const Sheet thick = make_sheet(mesh, IsotropicMaterial{4e6, 0.2, 1e-3, 500});
  const Sheet thin = make_sheet(mesh, IsotropicMaterial{4e6, 0.2, 1e-6, 500});
  ModeOptions options;
  options.count = 12;
  const auto a = compute_linear_modes(thick, options);
  const auto b = compute_linear_modes(thin, options);
  ASSERT_TRUE(a.ok() && b.ok()) << b.status().to_string();
  EXPECT_EQ(a->rigid_mode_count, 6);
  EXPECT_EQ(b->rigid_mode_count, 6);
  for (int i = 0; i < options.count; ++i) EXPECT_LE(b->residuals[i], 1e-8) << i;
  for (int i = 6; i < 10; ++i)
    EXPECT_NEAR(b->eigenvalues[i] / a->eigenvalues[i], 1e-6, 1e-6 * 1e-5) << i;
}

TEST(LinearModes, SheetTooThinForDoublePrecisionIsANumericalFailureNamingWhy) {
  // 10 nm on 1 cm elements: bending forces 3e-16 of the membrane's, below round-off; at 1 pm
  // (3e-22) even the trial Rayleigh quotient of the out-of-plane block is lost, and the
  // failure says why just the same.
  for (const double thickness : {1e-8, 1e-12}) {
    const Sheet sheet = make_sheet(testing::example_mesh("square20x20.obj"),
                                   IsotropicMaterial{4e6, 0.2, thickness, 500});
    ModeOptions options;
    options.count = 12;
    const auto modes = compute_linear_modes(sheet, options);
    ASSERT_FALSE(modes.ok()) << thickness;
    EXPECT_EQ(modes.status().code(), StatusCode::kNumericalFailure);
    EXPECT_NE(modes.status().message().find("of the membrane's"), std::string::npos)
        << modes.status().message();
    EXPECT_NE(modes.status().message().find("beyond double precision"), std::string::npos)
        << modes.status().message();
  }
}

TEST(LinearModes, UnresolvedPairIsAFailureNotAnAnswer) {
  // Poisson's ratio within 1e-10 of -1: the membrane's shear and bulk stiffnesses differ by
  // 1e10 and Spectra returns pairs with residuals near 1. Reported, never returned as modes.
  const Sheet sheet = make_sheet(testing::example_mesh("square20x20.obj"),
                                 IsotropicMaterial{4e6, -0.9999999999, 1e-3, 500});
  ModeOptions options;
  options.count = 20;
  const auto modes = compute_linear_modes(sheet, options);
  ASSERT_FALSE(modes.ok());
  EXPECT_EQ(modes.status().code(), StatusCode::kNumericalFailure);
  EXPECT_NE(modes.status().message().find("eigen residual"), std::string::npos)
      << modes.status().message();
  // A ratio merely close to the limit still resolves every pair.
  const Sheet auxetic = make_sheet(testing::example_mesh("square20x20.obj"),
                                   IsotropicMaterial{4e6, -0.9999, 1e-3, 500});
  const auto resolved = compute_linear_modes(auxetic, options);
  ASSERT_TRUE(resolved.ok()) << resolved.status().to_string();
  EXPECT_LE(resolved->residuals.maxCoeff(), 1e-8);
}

}  // namespace
}  // namespace modalfold
