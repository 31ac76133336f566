#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/model/sheet_assembler.h"
#include "core/model/sheet_elements.h"
#include "core/model/stencil_gather.h"
#include "core/solve/static_solver.h"
#include "support/finite_difference.h"
#include "support/periodic_cells.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::periodic_cell;
using testing::relative_error;

constexpr double kCellSize = 0.1;  ///< [m]

/// Reduced coordinates of a folded, non-symmetric state: a bump that is not periodic (the
/// representatives' values are kept), noise, and a lattice that shrinks and shears.
Eigen::VectorXd folded_increment(const Sheet& sheet, std::mt19937& rng) {
  const DofMap& dofs = sheet.solver_dofs();
  const Eigen::VectorXd& X = sheet.reference_positions();
  Eigen::VectorXd bump = Eigen::VectorXd::Zero(X.size());
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    const double px = X[3 * v], py = X[3 * v + 1];
    bump[3 * v + 2] = 0.01 * (std::sin(40.0 * px + 1.0) + 30.0 * px * std::cos(25.0 * py));
  }
  Eigen::VectorXd q =
      dofs.restrict_vector(bump) + testing::random_vector(dofs.free_count(), 1e-3, rng);
  const int lattice = dofs.lattice_index();
  q[lattice] = -0.012;
  q[lattice + 1] = 0.007;
  q[lattice + 2] = -0.004;
  return q;
}

class FreeLatticeTest : public ::testing::TestWithParam<BendingModel> {};

TEST_P(FreeLatticeTest, ReducedGradientAndHessianMatchFiniteDifferencesInTheUnknowns) {
  auto& rng = testing::test_rng();
  const Sheet sheet = periodic_cell(4, kCellSize, true, GetParam(), testing::random_rotation(rng));
  const DofMap& dofs = sheet.solver_dofs();
  ASSERT_TRUE(dofs.is_weighted());
  ASSERT_EQ(dofs.lattice_index(), dofs.free_count() - 3);
  SheetAssembler assembler(sheet, dofs);
  const Eigen::VectorXd x = sheet.reference_positions() + dofs.expand(folded_increment(sheet, rng));
  const Eigen::VectorXd rest =
      sheet.reference_rest_strains() + testing::random_vector(sheet.strain_count(), 0.3, rng);
  Evaluation e;
  assembler.evaluate(x, rest, true, true, e);
  auto at = [&](const Eigen::VectorXd& q) { return Eigen::VectorXd(x + dofs.expand(q)); };
  auto energy = [&](const Eigen::VectorXd& q) { return sheet.energy(at(q), rest).total(); };
  auto gradient = [&](const Eigen::VectorXd& q) {
    Evaluation eq;
    assembler.evaluate(at(q), rest, true, false, eq);
    return eq.gradient;
  };
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(dofs.free_count());
  const double h = 1e-7;
  const Eigen::VectorXd fd = testing::fd_gradient(energy, q0, h);
  EXPECT_LT(relative_error(e.gradient, fd, 1e-30), 1e-6);
  // The lattice unknowns carry force of their own in this state: the check reaches them.
  EXPECT_GT(e.gradient.tail<3>().norm(), 1e-3 * e.gradient.norm());
  EXPECT_LT(relative_error(e.gradient.tail<3>(), fd.tail<3>(), 1e-30), 1e-6);
  const Eigen::MatrixXd H = Eigen::MatrixXd(SparseUpper(e.hessian.selfadjointView<Eigen::Upper>()));
  EXPECT_LT(relative_error(H, testing::fd_jacobian(gradient, q0, h), 1e-30), 1e-6);
  EXPECT_NEAR(e.energy.total(), sheet.energy(x, rest).total(), 1e-12 * e.energy.total());
  // The rest-strain force derivative through the same scatter.
  const Eigen::VectorXd direction = testing::random_vector(sheet.strain_count(), 1.0, rng);
  auto gradient_at_rest = [&](const Eigen::VectorXd& t) {
    Evaluation et;
    assembler.evaluate(x, rest + t[0] * direction, true, false, et);
    return et.gradient;
  };
  // The force is affine in the rest strains (both energies are quadratic in them), so a
  // central difference is exact for any step; a large one keeps round-off out of it.
  constexpr double kRestStep = 0.1;
  const Eigen::MatrixXd fd_force =
      testing::fd_jacobian(gradient_at_rest, Eigen::VectorXd::Zero(1), kRestStep);
  EXPECT_LT(
      relative_error(assembler.rest_strain_force_derivative(x, direction), fd_force.col(0), 1e-30),
      1e-6);
}

TEST_P(FreeLatticeTest, MapIsLinearWithALeftInverseAndItsTranspose) {
  auto& rng = testing::test_rng();
  const Sheet sheet = periodic_cell(3, kCellSize, true, GetParam(), testing::random_rotation(rng));
  const DofMap& dofs = sheet.solver_dofs();
  const Eigen::VectorXd q = testing::random_vector(dofs.free_count(), 1.0, rng);
  const Eigen::VectorXd v = testing::random_vector(dofs.dof_count(), 1.0, rng);
  const Eigen::VectorXd Pq = dofs.expand(q);
  EXPECT_LT((dofs.restrict_vector(Pq) - q).norm(), 1e-12 * q.norm());
  EXPECT_NEAR(v.dot(Pq), dofs.restrict_sum(v).dot(q), 1e-12 * v.norm() * Pq.norm());
  // The increments keep every partner at its lattice offset, read the same from any pair.
  const Eigen::VectorXd x = sheet.reference_positions() + Pq;
  const LatticeVectors a = *sheet.lattice_vectors(x);
  const LatticeVectors rest = *sheet.lattice_vectors(sheet.reference_positions());
  const FreeLattice& lattice = *dofs.free_lattice();
  EXPECT_NEAR((a[0] - rest[0]).dot(lattice.basis[0]), q[dofs.lattice_index()], 1e-12);
  EXPECT_NEAR((a[0] - rest[0]).cross(lattice.basis[0]).norm(), 0.0,
              1e-12);  // gauge: a0 keeps its direction
  const Eigen::Vector3d normal = lattice.basis[0].cross(lattice.basis[1]);
  EXPECT_NEAR((a[1] - rest[1]).dot(normal), 0.0, 1e-12);  // gauge: a1 stays in the rest plane
}

TEST_P(FreeLatticeTest, FixedLatticeMapIsUnweightedAndLatticeStaysAtRest) {
  const Sheet fixed = periodic_cell(3, kCellSize, false, GetParam());
  EXPECT_FALSE(fixed.solver_dofs().is_weighted());
  EXPECT_EQ(fixed.solver_dofs().lattice_index(), -1);
  const Sheet free = periodic_cell(3, kCellSize, true, GetParam());
  EXPECT_EQ(free.solver_dofs().free_count(), fixed.solver_dofs().free_count() + 3);
  // Modes stay at the rest lattice.
  EXPECT_EQ(free.mode_dofs().free_count(), fixed.mode_dofs().free_count());
  EXPECT_EQ(free.rigid_dofs_eliminated(), 3);
  const LatticeVectors a = *fixed.lattice_vectors(fixed.reference_positions() +
                                                  Eigen::VectorXd::Ones(fixed.dof_count()));
  EXPECT_EQ(a[0], Eigen::Vector3d(kCellSize, 0, 0));
}

/// The cell folded along its grid lines x = const into a zigzag of panels turned by ±angle:
/// an isometry of the flat cell (every panel rigid) that is periodic with a0 shortened by
/// cos(angle). With its bending strains as rest strains, a free lattice relaxes to it.
Eigen::VectorXd zigzag(const Sheet& sheet, int cells, double angle, bool contract) {
  const Eigen::VectorXd& X = sheet.reference_positions();
  const double h = kCellSize / cells, left = -0.5 * kCellSize;
  Eigen::VectorXd y = X;
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    const int column = static_cast<int>(std::lround((X[3 * v] - left) / h));
    if (contract) y[3 * v] = left + column * h * std::cos(angle);
    y[3 * v + 2] = column % 2 == 1 ? h * std::sin(angle) : 0.0;
  }
  return y;
}

/// The bending strains of state x: rest strains that leave x free of bending stress.
Eigen::VectorXd bending_strains(const Sheet& sheet, const Eigen::VectorXd& x) {
  if (sheet.bending() == BendingModel::kHinge) return sheet.hinge_angles(x);
  const SheetElements& el = sheet.elements();
  Eigen::VectorXd strains(sheet.strain_count());
  for (size_t f = 0; f < el.shape_operators.size(); ++f) {
    const auto& s = el.shape_operators[f];
    strains.segment<3>(3 * f) = shape_operator(gather_positions<6>(el, x, s.vertices), s.rest);
  }
  return strains;
}

TEST_P(FreeLatticeTest, FreeLatticeAbsorbsAZigzagRestStrainThatTheFixedLatticeCannot) {
  constexpr int kCells = 4;  // even: the zigzag closes over the cell
  const double angle = 20.0 * std::numbers::pi / 180.0;
  const Sheet free = periodic_cell(kCells, kCellSize, true, GetParam());
  const Sheet fixed = periodic_cell(kCells, kCellSize, false, GetParam());
  // Rest strains of the contracted zigzag; both solves start from its heights over the flat
  // cell (a state either lattice admits).
  const Eigen::VectorXd rest = bending_strains(free, zigzag(free, kCells, angle, true));
  const Eigen::VectorXd start = zigzag(free, kCells, angle, false);
  StaticSolver free_solver(free, NewtonOptions{});
  StaticSolver fixed_solver(fixed, NewtonOptions{});
  const SolveResult free_result = free_solver.solve(start, rest);
  const SolveResult fixed_result = fixed_solver.solve(start, rest);
  ASSERT_TRUE(free_result.converged()) << solve_status_name(free_result.status);
  ASSERT_TRUE(fixed_result.converged()) << solve_status_name(fixed_result.status);
  const double fixed_energy = fixed.energy(fixed_result.positions, rest).total();
  const double free_energy = free.energy(free_result.positions, rest).total();
  EXPECT_GT(fixed_energy, 0.0);
  EXPECT_LT(free_energy, 1e-8 * fixed_energy);
  const LatticeVectors a = *free.lattice_vectors(free_result.positions);
  EXPECT_NEAR(a[0].norm() / kCellSize, std::cos(angle), 1e-6);
  EXPECT_NEAR((a[1] - Eigen::Vector3d(0, kCellSize, 0)).norm() / kCellSize, 0.0, 1e-6);
  const LatticeVectors held = *fixed.lattice_vectors(fixed_result.positions);
  EXPECT_EQ(held[0], Eigen::Vector3d(kCellSize, 0, 0));
  EXPECT_LT(free.face_in_plane_strain(free_result.positions).maxCoeff(),
            1e-3 * fixed.face_in_plane_strain(fixed_result.positions).maxCoeff());
}

INSTANTIATE_TEST_SUITE_P(BothModels, FreeLatticeTest,
                         ::testing::Values(BendingModel::kHinge, BendingModel::kShapeOperator));

TEST(FreeLattice, MirrorPlanesAndPinsOnTheSeamAreRejected) {
  SheetSpec spec;
  spec.mesh = testing::square_mesh(4, TriangulationPattern::kUniform, kCellSize);
  spec.material = testing::paper_material();
  PeriodicBoundary periodic;
  periodic.lattice_vector_0 = {kCellSize, 0, 0};
  periodic.lattice_vector_1 = {0, kCellSize, 0};
  periodic.free_lattice = true;
  spec.boundary.periodic = periodic;
  spec.boundary.mirror_planes = {MirrorPlane{{0, 0, 0}, {1, 0, 0}}};
  auto with_mirror = Sheet::create(spec);
  ASSERT_FALSE(with_mirror.ok());
  EXPECT_NE(with_mirror.status().message().find("boundary.periodic.free_lattice"),
            std::string::npos)
      << with_mirror.status().message();
  spec.boundary.mirror_planes.clear();
  spec.boundary.pins = {VertexPin{0}};  // a corner: on the seam
  auto with_pin = Sheet::create(spec);
  ASSERT_FALSE(with_pin.ok());
  EXPECT_NE(with_pin.status().message().find("boundary.periodic.free_lattice: pinned vertex 0"),
            std::string::npos)
      << with_pin.status().message();
}

}  // namespace
}  // namespace modalfold
