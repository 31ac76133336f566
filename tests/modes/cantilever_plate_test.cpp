// The square cantilever plate (one edge clamped, three free, ν = 0.3) against Leissa's
// frequency parameters ω a² √(ρh/D) = 3.492, 8.525, 21.43, 27.33, 31.11
// (bench/tradeoff/plate_theory.h), and the difference between a clamped and a hinged edge.
//
// Measured errors of the first five frequency parameters against Leissa's (uniform-diagonal
// grids; the test prints the parameters):
//   shape operator 10x10  −1.10  +0.57  −4.08  −3.44  −2.07 %
//                  20x20  −0.60  +0.81  −1.31  −0.72  −0.07 %
//                  40x40  −0.53  +0.46  −0.71  −0.28  +0.06 %  (3.473 8.565 21.28 27.26 31.13)
//   hinge          10x10  +61    +170   +65    +95    +137 %
//                  20x20  +63    +173   +70    +100   +145 %
//                  40x40  +63    +175   +72    +102   +148 %  (5.690 23.41 36.88 55.07 77.02)
// The shape-operator model's largest error halves per refinement (4.1, 1.3, 0.71 %); its
// lowest mode settles 0.5 % below Leissa's 3.492, which comes from a Rayleigh–Ritz series
// (an upper bound on each frequency), so part of that gap is the reference's. The hinge
// model converges too, but to a far stiffer limit (the torsion mode 2.75x): its energy on
// this triangulation is stiffer and anisotropic (docs/model.md#hinge-bending,
// plate_theory_test.cpp).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "bench/tradeoff/plate_theory.h"
#include "core/model/sheet.h"
#include "plate_runs.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

constexpr double kSide = 0.2;  // [m]
constexpr int kResolutions[] = {10, 20, 40};
constexpr int kCompared = 5;            // Leissa's five
constexpr int kModeCount = 8;           // computed: a few beyond the compared ones
constexpr double kMaxErrorAt40 = 0.03;  // the bound (measured 0.71 %)

IsotropicMaterial cantilever_material() {
  IsotropicMaterial material = testing::paper_material();
  material.poisson_ratio = bench::kCantileverPoissonRatio;
  return material;
}

Sheet sheet_with(const TriangleMesh& mesh, BoundaryConditions boundary, BendingModel bending) {
  SheetSpec spec;
  spec.mesh = mesh;
  spec.material = cantilever_material();
  spec.bending = bending;
  spec.boundary = std::move(boundary);
  auto sheet = Sheet::create(std::move(spec));
  EXPECT_TRUE(sheet.ok()) << sheet.status().to_string();
  return std::move(sheet).value();
}

/// Signed relative errors of the first kCompared frequency parameters (> 0: stiffer).
struct Measured {
  int rigid_modes = -1;
  Eigen::VectorXd parameter;
  Eigen::VectorXd error;
};

Measured measure(int cells, BendingModel bending) {
  const TriangleMesh mesh = testing::square_mesh(cells, TriangulationPattern::kUniform, kSide);
  const Sheet sheet = sheet_with(mesh, bench::clamped_left_edge(mesh), bending);
  const LinearModes modes = testing::modes_of(sheet, kModeCount);
  const std::vector<double> leissa = bench::square_cantilever_frequency_parameters();
  Measured m;
  m.rigid_modes = modes.rigid_mode_count;
  m.parameter.resize(kCompared);
  m.error.resize(kCompared);
  for (int k = 0; k < kCompared; ++k) {
    m.parameter[k] = bench::frequency_parameter(modes.eigenvalues[modes.rigid_mode_count + k],
                                                kSide, cantilever_material());
    m.error[k] = m.parameter[k] / leissa[static_cast<size_t>(k)] - 1.0;
  }
  return m;
}

class Cantilever : public testing::PlateRunsSuite<Measured> {
 protected:
  static void SetUpTestSuite() {
    measure_once(kResolutions, measure);
    // The figures beside Leissa's, for the record (ctest --output-on-failure -V shows them).
    for (BendingModel bending : {BendingModel::kShapeOperator, BendingModel::kHinge}) {
      for (int cells : kResolutions) {
        const Measured& m = measured(cells, bending);
        std::printf("%-14s %2dx%-2d", bending == BendingModel::kHinge ? "hinge" : "shape operator",
                    cells, cells);
        for (int k = 0; k < kCompared; ++k)
          std::printf("  %7.3f (%+6.2f %%)", m.parameter[k], 100.0 * m.error[k]);
        std::printf("\n");
      }
    }
  }
};

TEST_F(Cantilever, ClampLeavesNoRigidMode) {
  for (BendingModel bending : {BendingModel::kShapeOperator, BendingModel::kHinge}) {
    for (int cells : kResolutions) EXPECT_EQ(measured(cells, bending).rigid_modes, 0) << cells;
  }
}

// Hinge vs plate: at least this factor above Leissa on every compared frequency (measured
// 1.61x and more at every resolution: the hinge energy's stiffer continuum limit).
constexpr double kMinHingeStiffening = 1.5;
// The hinge figures converge: each refinement changes them less (measured changes of the
// largest parameter 2.4, then 0.7).
constexpr double kMaxHingeChangeRatio = 0.5;

TEST_F(Cantilever, HingeModelConvergesToAStifferLimitThanThePlate) {
  for (int cells : kResolutions) {
    EXPECT_GT(measured(cells, BendingModel::kHinge).error.minCoeff(), kMinHingeStiffening - 1.0)
        << cells;
  }
  const double coarse =
      (measured(20, BendingModel::kHinge).parameter - measured(10, BendingModel::kHinge).parameter)
          .cwiseAbs()
          .maxCoeff();
  const double fine =
      (measured(40, BendingModel::kHinge).parameter - measured(20, BendingModel::kHinge).parameter)
          .cwiseAbs()
          .maxCoeff();
  EXPECT_LT(fine, kMaxHingeChangeRatio * coarse);
}

TEST_F(Cantilever, ShapeOperatorConvergesToLeissa) {
  double previous = 1.0;
  for (int cells : kResolutions) {
    const double error = measured(cells, BendingModel::kShapeOperator).error.cwiseAbs().maxCoeff();
    EXPECT_LT(error, previous) << cells;
    previous = error;
  }
  EXPECT_LT(previous, kMaxErrorAt40) << "at 40 x 40";
}

// The sheet: 20 x 10 cells, supported on a short edge.
constexpr double kStripLength = 0.2, kStripWidth = 0.1;
constexpr int kStripCells = 20;
// The rigid mode of a hinged edge is the rotation about it: cos² of its angle to that field
// (measured 1 - 1e-12; the eigen solve's residual tolerance allows ~1e-6).
constexpr double kMinRotationMac = 1.0 - 1e-6;

TEST(SupportedEdge, HingedEdgeKeepsExactlyOneRigidModeTheRotationAboutIt) {
  auto mesh = rectangle_sheet(kStripLength, kStripWidth, kStripCells, kStripCells / 2,
                              TriangulationPattern::kUniform);
  ASSERT_TRUE(mesh.ok());
  const BoundaryConditions clamp = bench::clamped_left_edge(*mesh);
  BoundaryConditions hinge;
  for (int v : clamp.clamped_edges[0].vertices) hinge.pins.push_back(VertexPin{v});
  const double left = mesh->vertices.col(0).minCoeff();
  Eigen::VectorXd rotation = Eigen::VectorXd::Zero(3 * mesh->vertex_count());
  for (int v = 0; v < mesh->vertex_count(); ++v) rotation[3 * v + 2] = mesh->vertices(v, 0) - left;
  rotation.normalize();
  for (BendingModel bending : {BendingModel::kShapeOperator, BendingModel::kHinge}) {
    const LinearModes hinged = testing::modes_of(sheet_with(*mesh, hinge, bending), 4);
    ASSERT_EQ(hinged.rigid_mode_count, 1);
    const double mac =
        std::pow(hinged.vectors.col(0).dot(rotation), 2) / hinged.vectors.col(0).squaredNorm();
    EXPECT_GT(mac, kMinRotationMac);
    EXPECT_EQ(testing::modes_of(sheet_with(*mesh, clamp, bending), 4).rigid_mode_count, 0);
  }
}

TEST(SupportedEdge, ClampOnAnInteriorLineASeamOrWithoutAnEdgeIsRejected) {
  const TriangleMesh mesh = testing::square_mesh(4, TriangulationPattern::kUniform, kSide);
  auto clamped = [&](ClampedEdge clamp) {
    SheetSpec spec;
    spec.mesh = mesh;
    spec.boundary.clamped_edges.push_back(std::move(clamp));
    return Sheet::create(std::move(spec));
  };
  ClampedEdge middle;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    if (std::abs(mesh.vertices(v, 0)) < 1e-12) middle.vertices.push_back(v);
  }
  auto sheet = clamped(middle);
  ASSERT_FALSE(sheet.ok());
  EXPECT_NE(sheet.status().message().find("faces on both sides"), std::string::npos)
      << sheet.status().message();
  sheet = clamped(ClampedEdge{{0}});  // one corner: no edge to hold
  ASSERT_FALSE(sheet.ok());
  EXPECT_NE(sheet.status().message().find("no boundary edge"), std::string::npos)
      << sheet.status().message();
  // A periodic seam is no boundary: the cell continues across it.
  SheetSpec cell;
  cell.mesh = mesh;
  cell.boundary = bench::clamped_left_edge(mesh);
  PeriodicBoundary periodic;
  periodic.lattice_vector_0 = Eigen::Vector3d(kSide, 0, 0);
  periodic.lattice_vector_1 = Eigen::Vector3d(0, kSide, 0);
  cell.boundary.periodic = periodic;
  sheet = Sheet::create(std::move(cell));
  ASSERT_FALSE(sheet.ok());
  EXPECT_NE(sheet.status().message().find("periodic seam"), std::string::npos)
      << sheet.status().message();
}

}  // namespace
}  // namespace modalfold
