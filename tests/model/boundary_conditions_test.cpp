#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/mesh/mesh_validation.h"
#include "core/model/sheet_tiling.h"
#include "core/modes/linear_modes.h"
#include "core/solve/extra_potential.h"
#include "core/solve/static_solver.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::modes_of;
using testing::square_mesh;

StatusOr<Sheet> sheet_with(TriangleMesh mesh, BoundaryConditions boundary,
                           Material material = testing::paper_material(),
                           BendingModel bending = BendingModel::kHinge) {
  SheetSpec spec;
  spec.mesh = std::move(mesh);
  spec.material = material;
  spec.bending = bending;
  spec.boundary = std::move(boundary);
  return Sheet::create(std::move(spec));
}

/// Every flexible eigenvalue of `part` appears in `whole` to `tolerance` (relative).
void expect_contained(const LinearModes& part, const LinearModes& whole, double tolerance) {
  for (int i = part.rigid_mode_count; i < part.eigenvalues.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (int j = whole.rigid_mode_count; j < whole.eigenvalues.size(); ++j) {
      best = std::min(best, std::abs(whole.eigenvalues[j] / part.eigenvalues[i] - 1.0));
    }
    EXPECT_LE(best, tolerance) << "mode " << i << " eigenvalue " << part.eigenvalues[i] << " of "
                               << part.eigenvalues.size();
  }
}

PeriodicBoundary lattice(double size) {
  PeriodicBoundary p;
  p.lattice_vector_0 = {size, 0, 0};
  p.lattice_vector_1 = {0, size, 0};
  return p;
}

TEST(PeriodicBoundary, CellModesAppearInTwoByTwoTiling) {
  for (BendingModel bending : {BendingModel::kHinge, BendingModel::kShapeOperator}) {
    BoundaryConditions cell_bc, tiled_bc;
    cell_bc.periodic = lattice(0.1);
    tiled_bc.periodic = lattice(0.2);
    auto cell = sheet_with(square_mesh(6, TriangulationPattern::kUniform, 0.1), cell_bc,
                           testing::paper_material(), bending);
    auto tiled = sheet_with(square_mesh(12, TriangulationPattern::kUniform, 0.2), tiled_bc,
                            testing::paper_material(), bending);
    ASSERT_TRUE(cell.ok()) << cell.status().to_string();
    ASSERT_TRUE(tiled.ok()) << tiled.status().to_string();
    const LinearModes cell_modes = modes_of(*cell, 8);
    const LinearModes tiled_modes = modes_of(*tiled, 60);
    // With the lattice fixed only translations are rigid.
    EXPECT_EQ(cell_modes.rigid_mode_count, 3);
    EXPECT_EQ(tiled_modes.rigid_mode_count, 3);
    EXPECT_EQ(cell->rigid_dofs_eliminated(), 3);
    expect_contained(cell_modes, tiled_modes, 1e-6);
  }
}

TEST(PeriodicBoundary, UnmatchedVerticesAreListed) {
  BoundaryConditions bc;
  bc.periodic = lattice(0.1);
  bc.periodic->lattice_vector_0 = {0.13, 0, 0};  // matches nothing on the x boundaries
  const auto sheet = sheet_with(square_mesh(4, TriangulationPattern::kUniform, 0.1), bc);
  ASSERT_FALSE(sheet.ok());
  EXPECT_EQ(sheet.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(sheet.status().message().find("no partner"), std::string::npos)
      << sheet.status().message();
}

/// The quarter [0, a]² of a square and its two mirror planes x = 0 and y = 0.
struct Quarter {
  TriangleMesh mesh;
  std::vector<MirrorPlane> planes;
};

Quarter quarter_sheet(int cells, double half) {
  Quarter q;
  q.mesh = square_mesh(cells, TriangulationPattern::kUniform, half);
  q.mesh.vertices.rowwise() += Eigen::RowVector3d(0.5 * half, 0.5 * half, 0.0);
  q.planes = {MirrorPlane{{0, 0, 0}, {1, 0, 0}}, MirrorPlane{{0, 0, 0}, {0, 1, 0}}};
  return q;
}

TEST(MirrorBoundary, QuarterModesAreTheDoublySymmetricModesOfTheWhole) {
  for (BendingModel bending : {BendingModel::kHinge, BendingModel::kShapeOperator}) {
    const Quarter q = quarter_sheet(5, 0.1);
    BoundaryConditions bc;
    bc.mirror_planes = q.planes;
    auto quarter = sheet_with(q.mesh, bc, testing::paper_material(), bending);
    ASSERT_TRUE(quarter.ok()) << quarter.status().to_string();
    TriangleMesh whole_mesh =
        weld_vertices(mirror_whole(q.mesh, flatten(q.mesh.vertices), q.planes), 1e-9);
    ASSERT_TRUE(validate_mesh(whole_mesh).ok());
    EXPECT_EQ(whole_mesh.vertex_count(), 11 * 11);
    auto whole = sheet_with(whole_mesh, {}, testing::paper_material(), bending);
    ASSERT_TRUE(whole.ok());
    const LinearModes quarter_modes = modes_of(*quarter, 8);
    const LinearModes whole_modes = modes_of(*whole, 40);
    EXPECT_EQ(quarter_modes.rigid_mode_count, 1);  // translation normal to the sheet
    EXPECT_EQ(quarter->rigid_dofs_eliminated(), 1);
    expect_contained(quarter_modes, whole_modes, 1e-6);
  }
}

TEST(MirrorBoundary, PlaneCuttingTrianglesOrNotAnAxisIsRejected) {
  BoundaryConditions bc;
  bc.mirror_planes = {MirrorPlane{{0.013, 0, 0}, {1, 0, 0}}};
  auto sheet = sheet_with(square_mesh(4), bc);
  ASSERT_FALSE(sheet.ok());
  EXPECT_NE(sheet.status().message().find("cuts face"), std::string::npos)
      << sheet.status().message();
  bc.mirror_planes = {MirrorPlane{{0.1, 0, 0}, {1, 1, 0}}};
  sheet = sheet_with(square_mesh(4), bc);
  ASSERT_FALSE(sheet.ok());
  EXPECT_NE(sheet.status().message().find("coordinate axis"), std::string::npos);
}

// A clamped strip with ν = 0, so plate and beam agree (D per unit width = Y I / width).
constexpr double kStripLength = 0.2, kStripWidth = 0.02, kStripYoungs = 4e6, kStripThickness = 1e-3,
                 kStripDensity = 500;

/// The strip with nx cells along it, clamped at x = −L/2: the first column of vertices
/// pinned, and the out-of-plane DOF of the second.
StatusOr<Sheet> cantilever(int nx) {
  auto mesh =
      rectangle_sheet(kStripLength, kStripWidth, nx, nx / 10, TriangulationPattern::kAlternating);
  if (!mesh.ok()) return mesh.status();
  BoundaryConditions bc;
  for (int v = 0; v < mesh->vertex_count(); ++v) {
    if (mesh->vertices(v, 0) < -0.5 * kStripLength + 1e-9) bc.pins.push_back(VertexPin{v});
  }
  for (int v = 0; v < mesh->vertex_count(); ++v) {
    if (std::abs(mesh->vertices(v, 0) - (-0.5 * kStripLength + kStripLength / nx)) < 1e-9) {
      bc.pins.push_back(VertexPin{v, {false, false, true}});
    }
  }
  return sheet_with(*mesh, bc, IsotropicMaterial{kStripYoungs, 0.0, kStripThickness, kStripDensity},
                    BendingModel::kShapeOperator);
}

TEST(Pins, CantileverFirstModeApproachesBeamTheory) {
  // λ₁ = ω₁² = 1.8751⁴ Y h² / (12 ρ L⁴) for a clamped strip.
  const double beam = std::pow(1.87510407, 4) * kStripYoungs * kStripThickness * kStripThickness /
                      (12.0 * kStripDensity * std::pow(kStripLength, 4));
  double previous = 1.0;
  for (int nx : {20, 40}) {
    auto sheet = cantilever(nx);
    ASSERT_TRUE(sheet.ok()) << sheet.status().to_string();
    const LinearModes modes = modes_of(*sheet, 4);
    EXPECT_EQ(modes.rigid_mode_count, 0);
    const double error = std::abs(modes.eigenvalues[0] / beam - 1.0);
    EXPECT_LT(error, previous) << nx;
    previous = error;
  }
  EXPECT_LT(previous, 0.15);
}

/// A dead load: energy −fᵀx (a constant force; no Hessian), as an extra term of the solver.
class DeadLoad final : public ExtraPotential {
 public:
  explicit DeadLoad(Eigen::VectorXd force) : force_(std::move(force)) {}
  bool update(const Eigen::VectorXd&) override { return true; }
  bool active() const override { return true; }
  double energy(const Eigen::VectorXd& x) const override { return -force_.dot(x); }
  void add_derivatives(const Eigen::VectorXd&, Eigen::VectorXd& gradient,
                       std::vector<Eigen::Triplet<double>>&) const override {
    gradient -= force_;
  }
  void add_gradient(const Eigen::VectorXd&, Eigen::VectorXd& gradient) const override {
    gradient -= force_;
  }
  double max_step(const Eigen::VectorXd&, const Eigen::VectorXd&) const override { return 1.0; }
  double min_distance() const override { return std::numeric_limits<double>::infinity(); }

 private:
  Eigen::VectorXd force_;
};

TEST(Pins, CantileverTipDeflectionApproachesBeamTheory) {
  // A small tip load P, shared by the tip vertices: δ = P L³ / (3 Y I), I = w h³ / 12. The load
  // gives δ/L = 0.5 %, where the geometric nonlinearity is of order (δ/L)² — far below the
  // discretization error this test follows.
  constexpr double kTipDeflection = 1e-3;  // [m], the beam's
  const double inertia = kStripWidth * std::pow(kStripThickness, 3) / 12.0;
  const double load = 3.0 * kStripYoungs * inertia * kTipDeflection / std::pow(kStripLength, 3);
  double previous = 1.0;
  for (int nx : {20, 40}) {
    auto sheet = cantilever(nx);
    ASSERT_TRUE(sheet.ok()) << sheet.status().to_string();
    const Eigen::VectorXd& X = sheet->reference_positions();
    std::vector<int> tip;
    for (int v = 0; v < sheet->vertex_count(); ++v) {
      if (X[3 * v] > 0.5 * kStripLength - 1e-9) tip.push_back(v);
    }
    ASSERT_FALSE(tip.empty());
    Eigen::VectorXd force = Eigen::VectorXd::Zero(X.size());
    for (int v : tip) force[3 * v + 2] = load / static_cast<double>(tip.size());
    DeadLoad dead_load(force);
    StaticSolver solver(*sheet, NewtonOptions{});
    solver.set_extra_potential(&dead_load);
    const SolveResult solved = solver.solve(X, sheet->reference_rest_strains());
    ASSERT_EQ(solved.status, SolveStatus::kConverged) << nx;
    double deflection = 0.0;
    for (int v : tip)
      deflection += (solved.positions[3 * v + 2] - X[3 * v + 2]) / static_cast<double>(tip.size());
    const double error = std::abs(deflection / kTipDeflection - 1.0);
    EXPECT_LT(error, previous) << nx << ": deflection " << deflection;
    previous = error;
  }
  // Measured 7.4 % at 20 cells and 3.7 % at 40 (stiffer than the beam): first order, the
  // discrete clamp; the bound leaves room for the 40-cell figure only.
  EXPECT_LT(previous, 0.05);
}

}  // namespace
}  // namespace modalfold
