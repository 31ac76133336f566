#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/model/sheet_assembler.h"
#include "support/finite_difference.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::make_sheet;
using testing::paper_material;
using testing::relative_error;
using testing::square_mesh;

/// A smoothly folded state of the square plus noise: large enough angles to exercise the
/// nonlinear terms.
Eigen::VectorXd folded_state(const Sheet& sheet, double amplitude, std::mt19937& rng) {
  Eigen::VectorXd x = sheet.reference_positions();
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    const double px = x[3 * v], py = x[3 * v + 1];
    x[3 * v + 2] += amplitude * (std::sin(12.0 * px) + std::cos(9.0 * py) * px * 10.0);
  }
  return x + testing::random_vector(x.size(), 1e-3, rng);
}

class AssemblyTest : public ::testing::TestWithParam<BendingModel> {};

TEST_P(AssemblyTest, GradientAndHessianMatchFiniteDifferences) {
  auto& rng = testing::test_rng();
  const Sheet sheet = make_sheet(square_mesh(4), paper_material(), GetParam());
  SheetAssembler assembler(sheet, DofMap::all_free(sheet.dof_count()));
  const Eigen::VectorXd x = folded_state(sheet, 0.02, rng);
  Eigen::VectorXd rest =
      sheet.reference_rest_strains() + testing::random_vector(sheet.strain_count(), 0.3, rng);
  Evaluation e;
  assembler.evaluate(x, rest, true, true, e);
  const double h = 1e-7;
  auto energy = [&](const Eigen::VectorXd& y) {
    Evaluation ey;
    assembler.evaluate(y, rest, false, false, ey);
    return ey.energy.total();
  };
  auto gradient = [&](const Eigen::VectorXd& y) {
    Evaluation ey;
    assembler.evaluate(y, rest, true, false, ey);
    return ey.gradient;
  };
  EXPECT_LT(relative_error(e.gradient, testing::fd_gradient(energy, x, h), 1e-30), 1e-6);
  const Eigen::MatrixXd H = Eigen::MatrixXd(SparseUpper(e.hessian.selfadjointView<Eigen::Upper>()));
  EXPECT_LT(relative_error(H, testing::fd_jacobian(gradient, x, h), 1e-30), 1e-6);
  EXPECT_NEAR(e.energy.total(), sheet.energy(x, rest).total(), 1e-12 * e.energy.total());
}

TEST_P(AssemblyTest, ZeroEnergyAndForceAtRest) {
  const Sheet sheet = make_sheet(square_mesh(6), paper_material(), GetParam());
  SheetAssembler assembler(sheet, DofMap::all_free(sheet.dof_count()));
  Evaluation e;
  assembler.evaluate(sheet.reference_positions(), sheet.reference_rest_strains(), true, false, e);
  EXPECT_NEAR(e.energy.total(), 0.0, 1e-25);
  EXPECT_LT(e.gradient.cwiseAbs().maxCoeff(), 1e-14 * sheet.membrane_force_scale());
}

TEST_P(AssemblyTest, EnergyInvariantUnderRigidMotion) {
  auto& rng = testing::test_rng();
  const Sheet sheet = make_sheet(square_mesh(5), paper_material(), GetParam());
  const Eigen::VectorXd x = folded_state(sheet, 0.03, rng);
  const double w = sheet.energy(x, sheet.reference_rest_strains()).total();
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix3d R = testing::random_rotation(rng);
    const Eigen::Vector3d t = testing::random_vector(3, 1.0, rng);
    Eigen::VectorXd y = x;
    for (int v = 0; v < sheet.vertex_count(); ++v)
      y.segment<3>(3 * v) = R * x.segment<3>(3 * v) + t;
    EXPECT_NEAR(sheet.energy(y, sheet.reference_rest_strains()).total(), w, 1e-9 * w);
  }
}

TEST_P(AssemblyTest, ThreadedAssemblyIsDeterministicAndAgrees) {
  auto& rng = testing::test_rng();
  const Sheet sheet = make_sheet(square_mesh(8), paper_material(), GetParam());
  const Eigen::VectorXd x = folded_state(sheet, 0.02, rng);
  const DofMap& dofs = sheet.solver_dofs();
  SheetAssembler serial(sheet, dofs, {1, HessianProjection::kNone});
  SheetAssembler threaded(sheet, dofs, {2, HessianProjection::kNone});
  Evaluation a, b, c;
  serial.evaluate(x, sheet.reference_rest_strains(), true, true, a);
  threaded.evaluate(x, sheet.reference_rest_strains(), true, true, b);
  threaded.evaluate(x, sheet.reference_rest_strains(), true, true, c);
  EXPECT_EQ(b.gradient, c.gradient);  // bit-identical for one thread count
  EXPECT_EQ(b.energy.total(), c.energy.total());
  EXPECT_LT((a.gradient - b.gradient).norm(), 1e-12 * a.gradient.norm());
  EXPECT_LT((Eigen::MatrixXd(a.hessian) - Eigen::MatrixXd(b.hessian)).norm(),
            1e-12 * Eigen::MatrixXd(a.hessian).norm());
}

TEST_P(AssemblyTest, ProjectedHessianIsPositiveSemiDefinite) {
  auto& rng = testing::test_rng();
  const Sheet sheet = make_sheet(square_mesh(4), paper_material(), GetParam());
  SheetAssembler assembler(sheet, DofMap::all_free(sheet.dof_count()),
                           {1, HessianProjection::kPerElement});
  Evaluation e;
  assembler.evaluate(folded_state(sheet, 0.05, rng), sheet.reference_rest_strains(), false, true,
                     e);
  EXPECT_GT(e.projected_elements, 0);
  const Eigen::MatrixXd H = Eigen::MatrixXd(SparseUpper(e.hessian.selfadjointView<Eigen::Upper>()));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(H);
  EXPECT_GE(eigen.eigenvalues().minCoeff(), -1e-10 * eigen.eigenvalues().cwiseAbs().maxCoeff());
}

INSTANTIATE_TEST_SUITE_P(BothModels, AssemblyTest,
                         ::testing::Values(BendingModel::kHinge, BendingModel::kShapeOperator));

}  // namespace
}  // namespace modalfold
