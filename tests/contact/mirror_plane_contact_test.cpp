#include "core/contact/potentials/mirror_plane_contact.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "contact_test_util.h"
#include "core/contact/potentials/barrier.h"
#include "core/contact/potentials/self_contact_potential.h"
#include "core/model/sheet.h"
#include "core/solve/upper_hessian_entries.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

constexpr int kMirrorCells = 4;
constexpr double kMirrorSheetSize = 0.2;
constexpr double kDhat = 0.01;

/// A 4×4 square sheet ([-0.1, 0.1]²) that is one half of a whole mirrored across x = −0.1;
/// the normal points away from the sheet, so the side must come from the sheet itself.
Sheet mirrored_sheet() {
  SheetSpec spec;
  spec.mesh = testing::square_mesh(kMirrorCells, TriangulationPattern::kUniform, kMirrorSheetSize);
  spec.material = testing::paper_material();
  spec.bending = BendingModel::kHinge;
  spec.boundary.mirror_planes.push_back(
      MirrorPlane{Eigen::Vector3d(-0.5 * kMirrorSheetSize, 0.0, 0.0), -Eigen::Vector3d::UnitX()});
  auto sheet = Sheet::create(std::move(spec));
  EXPECT_TRUE(sheet.ok()) << sheet.status().to_string();
  return std::move(sheet).value();
}

int vertex_at(int i, int j) { return j * (kMirrorCells + 1) + i; }

/// Reference positions with the second column (one edge off the plane) moved to the given
/// gaps from the plane, as fractions of d̂; the other columns stay beyond d̂.
Eigen::VectorXd near_plane(const Sheet& sheet, const std::vector<double>& gap_fractions) {
  Eigen::VectorXd x = sheet.reference_positions();
  for (int j = 0; j < static_cast<int>(gap_fractions.size()); ++j) {
    x[3 * vertex_at(1, j)] = -0.5 * kMirrorSheetSize + gap_fractions[j] * kDhat;
  }
  return x;
}

TEST(MirrorPlaneContact, EnergyIsTheBarrierOfEachFreeVertexGapToThePlane) {
  const Sheet sheet = mirrored_sheet();
  const MirrorPlaneContact mirror(sheet);
  ASSERT_FALSE(mirror.empty());
  const std::vector<double> fractions = {0.3, 0.55, 0.8, 1.4, 0.95};
  const Eigen::VectorXd x = near_plane(sheet, fractions);
  const double s_hat = kDhat * kDhat;
  double expected = 0.0;
  double smallest = std::numeric_limits<double>::infinity();
  for (const double f : fractions) {
    const double s = f * kDhat * f * kDhat;
    smallest = std::min(smallest, f * kDhat);
    if (s < s_hat) expected += -(s - s_hat) * (s - s_hat) * std::log(s / s_hat);
  }
  EXPECT_NEAR(mirror.energy(x, s_hat), expected, 1e-12 * expected);
  // The vertices held on the plane (gap 0) carry no barrier: the smallest gap is a moved one.
  EXPECT_NEAR(mirror.min_gap(x), smallest, 1e-15);
  // Far from the plane: no energy; across it: infinite.
  EXPECT_EQ(mirror.energy(sheet.reference_positions(), s_hat), 0.0);
  Eigen::VectorXd crossed = x;
  crossed[3 * vertex_at(1, 2)] = -0.5 * kMirrorSheetSize - 1e-4;
  EXPECT_EQ(mirror.energy(crossed, s_hat), std::numeric_limits<double>::infinity());
}

TEST(MirrorPlaneContact, GradientAndHessianMatchFiniteDifferences) {
  const Sheet sheet = mirrored_sheet();
  const MirrorPlaneContact mirror(sheet);
  // Off-axis motion too: the gap must depend on the plane-normal coordinate only.
  Eigen::VectorXd x = near_plane(sheet, {0.3, 0.55, 0.8, 1.4, 0.95});
  for (int j = 0; j <= kMirrorCells; ++j) x[3 * vertex_at(1, j) + 2] = 0.01 * j;
  const double s_hat = kDhat * kDhat;
  const double scale = 3.5;
  const int n = static_cast<int>(x.size());
  auto energy = [&](const Eigen::VectorXd& y) { return scale * mirror.energy(y, s_hat); };
  auto gradient = [&](const Eigen::VectorXd& y) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    std::vector<Eigen::Triplet<double>> unused;
    mirror.add_derivatives(y, s_hat, scale, false, g, unused);
    return g;
  };
  auto hessian = [&](bool project) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    std::vector<Eigen::Triplet<double>> entries;
    mirror.add_derivatives(x, s_hat, scale, project, g, entries);
    EXPECT_LE(entries.size(), mirror.hessian_entry_bound());
    for (const auto& t : entries) EXPECT_LE(t.row(), t.col());
    Eigen::VectorXd g_alone = Eigen::VectorXd::Zero(n);
    mirror.add_gradient(x, s_hat, scale, g_alone);
    EXPECT_EQ(g_alone, g);
    return Eigen::MatrixXd(symmetric_from_upper(entries, n));
  };
  const double h = 1e-6 * kDhat;
  EXPECT_LT(testing::gradient_error(energy, x, gradient(x), h), 1e-6);
  const Eigen::MatrixXd exact = hessian(false);
  EXPECT_GT(exact.norm(), 0.0);
  EXPECT_LT(testing::hessian_error(gradient, x, exact, h), 1e-6);
  // Projected: symmetric positive semi-definite, and equal to the exact one here (the
  // barrier is convex in the gap).
  const Eigen::MatrixXd projected = hessian(true);
  EXPECT_TRUE(projected == projected.transpose());
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(projected).eigenvalues().minCoeff(),
            -1e-9 * projected.norm());
  EXPECT_LT((projected - exact).norm(), 1e-12 * exact.norm());
}

TEST(MirrorPlaneContact, TimeOfImpactIsWhereTheFirstGapReachesTheDistance) {
  const Sheet sheet = mirrored_sheet();
  const MirrorPlaneContact mirror(sheet);
  const Eigen::VectorXd x = sheet.reference_positions();
  const double h = kMirrorSheetSize / kMirrorCells;
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(x.size());
  dx[3 * vertex_at(1, 1)] = -2.0 * h;  // crosses the plane at t = 1/2
  dx[3 * vertex_at(2, 3)] = -1.0 * h;  // stays one edge away
  dx[3 * vertex_at(0, 2)] = -5.0 * h;  // held on the plane: ignored
  EXPECT_NEAR(mirror.time_of_impact(x, dx, 0.0), 0.5, 1e-15);
  EXPECT_NEAR(mirror.time_of_impact(x, dx, kDhat), (h - kDhat) / (2.0 * h), 1e-15);
  EXPECT_EQ(mirror.time_of_impact(x, -dx, kDhat), 1.0);  // moving away
  EXPECT_EQ(mirror.time_of_impact(near_plane(sheet, {0.0, 0.5}), dx, kDhat), 0.0);
}

TEST(MirrorPlaneContact, SelfContactTermStopsTheSheetAtItsMirrorPlaneAndPushesBack) {
  const Sheet sheet = mirrored_sheet();
  const double h = kMirrorSheetSize / kMirrorCells;
  SelfContactPotential automatic(sheet, ContactOptions{ContactMode::kAuto, kDhat});
  const Eigen::VectorXd x = sheet.reference_positions();
  EXPECT_FALSE(automatic.update(x));  // one edge (5 d̂) from the plane: off
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(x.size());
  for (int j = 0; j <= kMirrorCells; ++j) dx[3 * vertex_at(1, j)] = -2.0 * h;  // through the plane
  // Off: stopped before d̂, so that the barrier sees the vertices arrive.
  const double t_off = automatic.max_step(x, dx);
  EXPECT_GT(t_off, 0.0);
  EXPECT_LT(t_off, (h - kDhat) / (2.0 * h));
  const Eigen::VectorXd y = x + t_off * dx;
  EXPECT_TRUE(automatic.update(y));  // now within the band
  EXPECT_LE(automatic.min_distance(), y[3 * vertex_at(1, 0)] + 0.5 * kMirrorSheetSize + 1e-15);
  // On: the same step stops before the plane, not before d̂.
  const double t_on = automatic.max_step(y, dx);
  EXPECT_GT(t_on, 0.0);
  const Eigen::VectorXd z = y + t_on * dx;
  for (int j = 0; j <= kMirrorCells; ++j)
    EXPECT_GT(z[3 * vertex_at(1, j)], -0.5 * kMirrorSheetSize) << j;
  // Inside d̂ the term has energy and pushes the vertices back off the plane (+x).
  SelfContactPotential on(sheet, ContactOptions{ContactMode::kOn, kDhat}, ContactHessian::kExact);
  const Eigen::VectorXd w = near_plane(sheet, {0.3, 0.55, 0.8, 1.4, 0.95});
  on.update(w);
  EXPECT_GT(on.energy(w), 0.0);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(w.size());
  std::vector<Eigen::Triplet<double>> entries;
  on.add_derivatives(w, g, entries);
  EXPECT_LT(g[3 * vertex_at(1, 0)], 0.0);  // energy falls as the gap grows
  auto energy = [&](const Eigen::VectorXd& p) { return on.energy(p); };
  EXPECT_LT(testing::gradient_error(energy, w, g, 1e-6 * kDhat), 1e-6);
}

}  // namespace
}  // namespace modalfold
