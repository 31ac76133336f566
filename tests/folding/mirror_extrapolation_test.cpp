#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <numbers>

#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_generators.h"
#include "core/model/sheet_tiling.h"
#include "core/modes/linear_modes.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::modes_of;
using testing::paper_material;

/// Newton tolerance of both runs: tight, so that the comparison below measures the boundary
/// conditions and not the stopping rule, yet above the solver's round-off floor
/// (1e-13 × membrane_force_scale / force_scale ≈ 5e-10 for the paper's 1 mm sheet).
constexpr double kNewtonTolerance = 1e-9;
/// Welding distance for the mirrored copies' shared vertices [m] (mesh spacing is 2 cm).
constexpr double kWeldDistance = 1e-9;
/// The quarter sheet [m]: 5 × 3 squares of 2 cm.
constexpr double kQuarterWidth = 0.1;
constexpr double kQuarterHeight = 0.06;
/// The fold the schedule ends at [deg] and its steps: moderate, below the first
/// symmetry-breaking bifurcation of the full sheet.
constexpr double kMirrorFoldAngleDeg = 40.0;
constexpr int kMirrorSteps = 4;
/// The residual bound on positions uses the softest stiffness at rest; folding may soften
/// the sheet, and this allowance covers it over a moderate schedule (an allowance, not a
/// measurement: the bound is a worst case, Newton's last quadratic step leaves far less).
constexpr double kSofteningAllowance = 10.0;

StatusOr<Sheet> sheet_with(TriangleMesh mesh, BoundaryConditions boundary, BendingModel bending) {
  SheetSpec spec;
  spec.mesh = std::move(mesh);
  spec.material = paper_material();
  spec.bending = bending;
  spec.boundary = std::move(boundary);
  return Sheet::create(std::move(spec));
}

/// For every vertex of `whole`, the vertex of `copies` (same positions, duplicates unwelded)
/// at the same place.
std::vector<int> match_vertices(const TriangleMesh& whole, const TriangleMesh& copies) {
  std::vector<int> match(whole.vertex_count(), -1);
  for (int w = 0; w < whole.vertex_count(); ++w) {
    for (int k = 0; k < copies.vertex_count() && match[w] < 0; ++k) {
      if ((copies.vertices.row(k) - whole.vertices.row(w)).norm() <= kWeldDistance) match[w] = k;
    }
  }
  return match;
}

/// Largest vertex distance between a and b after the best rigid motion of a onto b (Kabsch):
/// the two runs remove rigid motion with different fixed DOFs, so their shapes agree only up
/// to a rigid motion.
double max_distance_after_alignment(const VertexMatrix& a, const VertexMatrix& b) {
  const Eigen::RowVector3d ca = a.colwise().mean(), cb = b.colwise().mean();
  const Eigen::MatrixXd a0 = a.rowwise() - ca, b0 = b.rowwise() - cb;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(a0.transpose() * b0,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d rotation = svd.matrixV() * d * svd.matrixU().transpose();
  const Eigen::MatrixXd aligned = a0 * rotation.transpose();
  return (aligned - b0).rowwise().norm().maxCoeff();
}

TEST(MirrorExtrapolation, QuarterFoldsLikeTheDoublySymmetricWhole) {
  for (BendingModel bending : {BendingModel::kHinge, BendingModel::kShapeOperator}) {
    SCOPED_TRACE(bending == BendingModel::kHinge ? "hinge" : "shape operator");
    // The quarter [0, 0.1] × [0, 0.06] with mirror planes x = 0 and y = 0; the whole is its
    // welded mirror image. Not a square: a square's doubly symmetric folds come in pairs of
    // equal energy related by a quarter turn (a saddle rest curvature bends the sheet along x
    // or along y), and round-off picks one — the shape-operator quarter and whole picked
    // different ones. A rectangle leaves one branch.
    auto generated =
        rectangle_sheet(kQuarterWidth, kQuarterHeight, 5, 3, TriangulationPattern::kUniform);
    ASSERT_TRUE(generated.ok());
    TriangleMesh quarter_mesh = *generated;
    quarter_mesh.vertices.rowwise() +=
        Eigen::RowVector3d(0.5 * kQuarterWidth, 0.5 * kQuarterHeight, 0.0);
    const std::vector<MirrorPlane> planes = {MirrorPlane{{0, 0, 0}, {1, 0, 0}},
                                             MirrorPlane{{0, 0, 0}, {0, 1, 0}}};
    BoundaryConditions bc;
    bc.mirror_planes = planes;
    auto quarter = sheet_with(quarter_mesh, bc, bending);
    ASSERT_TRUE(quarter.ok()) << quarter.status().to_string();
    const TriangleMesh copies = mirror_whole(quarter_mesh, quarter->reference_positions(), planes);
    auto whole = sheet_with(weld_vertices(copies, kWeldDistance), {}, bending);
    ASSERT_TRUE(whole.ok()) << whole.status().to_string();
    const std::vector<int> copy_of = match_vertices(whole->mesh(), copies);
    ASSERT_EQ(std::count(copy_of.begin(), copy_of.end(), -1), 0);

    // The quarter's first flexible mode is a doubly symmetric mode of the whole; find it as
    // the whole's mode that best overlaps the quarter's when restricted to the quarter
    // (copies 0..nq-1 of the mirrored mesh are the quarter itself).
    const LinearModes quarter_modes = modes_of(*quarter, 4);
    const LinearModes whole_modes = modes_of(*whole, 16);
    const int q_mode = quarter_modes.rigid_mode_count;
    const Eigen::VectorXd u_q = quarter_modes.vectors.col(q_mode);
    const int nq = quarter->vertex_count();
    auto restricted = [&](const Eigen::VectorXd& u_whole) {
      Eigen::VectorXd r = Eigen::VectorXd::Zero(3 * nq);
      for (int w = 0; w < whole->vertex_count(); ++w) {
        if (copy_of[w] < nq) r.segment<3>(3 * copy_of[w]) = u_whole.segment<3>(3 * w);
      }
      return r;
    };
    int w_mode = -1;
    double best = 0.0;
    for (int j = whole_modes.rigid_mode_count; j < whole_modes.eigenvalues.size(); ++j) {
      const Eigen::VectorXd r = restricted(whole_modes.vectors.col(j));
      const double overlap = std::abs(r.dot(u_q)) / r.norm();
      if (overlap > best) best = overlap, w_mode = j;
    }
    ASSERT_GE(w_mode, 0);
    EXPECT_NEAR(whole_modes.eigenvalues[w_mode] / quarter_modes.eigenvalues[q_mode], 1.0, 1e-6);
    // Modes are unit vectors in the Euclidean norm, each on its own DOFs. The whole's mode
    // restricted to the quarter, r, is parallel to the quarter's: u_q = alpha r. Interior
    // vertices appear 4 times in the whole, plane vertices twice and the centre once, so
    // alpha = ±1/|r| is a little under 2, not 2 — with mass-normalised modes it would be
    // exactly 2, as the lumped mass of a plane vertex is halved in the quarter.
    const Eigen::VectorXd r = restricted(whole_modes.vectors.col(w_mode));
    const double alpha = (r.dot(u_q) > 0 ? 1.0 : -1.0) / r.norm();
    EXPECT_LT((u_q - alpha * r).cwiseAbs().maxCoeff(), 1e-6)
        << "modes differ beyond the eigensolver's accuracy";
    EXPECT_GT(std::abs(alpha), 1.5);
    EXPECT_LT(std::abs(alpha), 2.0);

    // Same schedule: the whole runs to kFoldAngleDeg in c; the quarter, whose mode is alpha
    // times larger, runs to c / alpha, so both rest strains are rest0 + c eps(r).
    ExtrapolationRequest request;
    request.method = ExtrapolationMethod::kStrainSpace;
    request.steps = kMirrorSteps;
    request.newton.tolerance = kNewtonTolerance;
    request.modes = {{w_mode, 1.0}};
    request.max_linearised_fold_angle_deg = kMirrorFoldAngleDeg;
    const auto whole_run = extrapolate(*whole, whole_modes, request);
    ASSERT_TRUE(whole_run.ok()) << whole_run.status().to_string();
    ASSERT_TRUE(whole_run->completed) << whole_run->failure.to_string();
    request.modes = {{q_mode, 1.0}};
    request.max_linearised_fold_angle_deg.reset();
    request.max_coefficient = whole_run->steps.back().coefficient / alpha;
    const auto quarter_run = extrapolate(*quarter, quarter_modes, request);
    ASSERT_TRUE(quarter_run.ok()) << quarter_run.status().to_string();
    ASSERT_TRUE(quarter_run->completed) << quarter_run->failure.to_string();
    // The schedules' own conversions agree: the quarter's mode reaches a degree at 1/alpha of c.
    EXPECT_NEAR(quarter_run->coefficient_per_degree * alpha / whole_run->coefficient_per_degree,
                1.0, 1e-9);

    // Position error allowed by the stopping rule: |g|_inf <= tau F at each step of either run
    // (tau: the residual the solver stopped at — the tolerance, or its round-off floor where
    // that is higher), so |dx|_2 <= sqrt(ndof) tau F / k_min with k_min >= lambda_1 min(m) at
    // rest (Rayleigh quotient of K u = lambda M u on the non-rigid DOFs), softened by the fold;
    // both runs contribute.
    double tau = 0.0;
    for (int k = 0; k < kMirrorSteps; ++k) {
      EXPECT_TRUE(whole_run->steps[k].converged && quarter_run->steps[k].converged)
          << "step " << k + 1;
      tau = std::max({tau, whole_run->steps[k].residual, quarter_run->steps[k].residual});
    }
    const Eigen::VectorXd& mass = whole->lumped_mass();
    const double k_min = whole_modes.eigenvalues[whole_modes.rigid_mode_count] * mass.minCoeff() /
                         kSofteningAllowance;
    const double position_tolerance = 2.0 * std::sqrt(static_cast<double>(whole->dof_count())) *
                                      tau * whole->force_scale() / k_min;
    for (int k = 0; k < kMirrorSteps; ++k) {
      const StepRecord& w = whole_run->steps[k];
      const StepRecord& q = quarter_run->steps[k];
      EXPECT_NEAR(q.coefficient * alpha / w.coefficient, 1.0, 1e-12);
      // Step positions are centred at the vertex centroid: move the quarter back onto its
      // planes before mirroring it into the whole.
      const Eigen::VectorXd xq =
          onto_mirror_planes(q.positions, quarter->reference_positions(), planes);
      const TriangleMesh mirrored = mirror_whole(quarter_mesh, xq, planes);
      VertexMatrix from_quarter(whole->vertex_count(), 3);
      for (int w_v = 0; w_v < whole->vertex_count(); ++w_v)
        from_quarter.row(w_v) = mirrored.vertices.row(copy_of[w_v]);
      const double distance = max_distance_after_alignment(from_quarter, unflatten(w.positions));
      EXPECT_LE(distance, position_tolerance)
          << "step " << k + 1 << ", fold " << w.max_fold_angle_deg << " deg";
      // Energies: the quarter holds a quarter of every kind (half of each mirror-plane hinge).
      // A position error dx changes a curvature ~ theta / l by ~ dx / l², a strain eps by
      // ~ dx / l, so the quadratic energies by the relative 2 dx / (l theta), 2 dx / (l eps).
      const double l = whole->mean_edge_length();
      const double theta = w.max_fold_angle_deg * std::numbers::pi / 180.0;
      EXPECT_NEAR(4.0 * q.energy.bending / w.energy.bending, 1.0,
                  2.0 * position_tolerance / (l * theta))
          << "step " << k + 1;
      EXPECT_NEAR(4.0 * q.energy.membrane / w.energy.membrane, 1.0,
                  2.0 * position_tolerance / (l * w.max_in_plane_strain))
          << "step " << k + 1;
    }
    EXPECT_GT(whole_run->steps.back().max_fold_angle_deg, 0.5 * kMirrorFoldAngleDeg);
  }
}

}  // namespace
}  // namespace modalfold
