// Contact of a periodic cell with its images (periodic_image_contact.h): the patch's
// welding and the energy's count of pair classes (against plain tilings of the cell), the
// gradient and Hessian against finite differences (fixed and free lattice), and folds that
// pass through their neighbours without the term and stay intersection-free with it.
#include "core/contact/potentials/periodic_image_contact.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <chrono>
#include <cstdio>

#include "contact_test_util.h"
#include "core/contact/distance/triangle_intersection.h"
#include "core/folding/extrapolation.h"
#include "core/model/sheet_elements.h"
#include "core/model/sheet_tiling.h"
#include "core/modes/linear_modes.h"
#include "core/solve/upper_hessian_entries.h"
#include "support/periodic_cells.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

constexpr int kCellQuads = 3;
constexpr double kCellSize = 0.03;  // [m]: edges of 1 cm

/// A state of the cell with every vertex moved by a periodic random displacement (partners
/// alike) and, under a free lattice, the lattice changed in its plane: x_v = x_r + i a0 + j a1.
Eigen::VectorXd periodic_state(const Sheet& sheet, double amplitude,
                               const LatticeVectors& lattice) {
  const Eigen::VectorXd& X = sheet.reference_positions();
  const Eigen::VectorXd noise = testing::random_vector(X.size(), amplitude, testing::test_rng());
  Eigen::VectorXd x = X;
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    const int r = sheet.elements().periodic_representative[v];
    const auto& o = sheet.elements().lattice_offset[v];
    x.segment<3>(3 * v) =
        X.segment<3>(3 * r) + noise.segment<3>(3 * r) + o[0] * lattice[0] + o[1] * lattice[1];
  }
  return x;
}

LatticeVectors rest_lattice(const Sheet& sheet) {
  return {sheet.spec().boundary.periodic->lattice_vector_0,
          sheet.spec().boundary.periodic->lattice_vector_1};
}

/// The cell's m × m plain tiling at positions x (lattice `lattice`), welded at rest.
struct Tiling {
  Sheet sheet;
  Eigen::VectorXd x;
};
Tiling plain_tiling(const Sheet& cell, const Eigen::VectorXd& x, const LatticeVectors& lattice,
                    int m) {
  PeriodicBoundary at_rest = *cell.spec().boundary.periodic, now = at_rest;
  now.lattice_vector_0 = lattice[0];
  now.lattice_vector_1 = lattice[1];
  const TriangleMesh rest = tile_periodic(cell.mesh(), cell.reference_positions(), at_rest, m, m);
  const std::vector<int> map = weld_map(rest, 1e-9 * kCellSize);
  const TriangleMesh deformed = welded(tile_periodic(cell.mesh(), x, now, m, m), map);
  return {testing::make_sheet(welded(rest, map)), flatten(deformed.vertices)};
}

TEST(PeriodicPatch, WeldsTheNineCopiesAtTheirSeams) {
  const Sheet cell = testing::periodic_cell(kCellQuads, kCellSize, false);
  const PeriodicPatch patch = make_periodic_patch(
      cell.mesh().faces, cell.reference_positions(), cell.elements().periodic_representative,
      cell.elements().lattice_offset, rest_lattice(cell));
  const int side = 3 * kCellQuads + 1;
  EXPECT_EQ(patch.mesh.vertex_count, side * side);
  EXPECT_EQ(patch.mesh.faces.rows(), 9 * cell.mesh().face_count());
  // The cell's own vertices come first, where they are.
  for (int v = 0; v < cell.vertex_count(); ++v) {
    EXPECT_EQ(patch.source[v], v);
    EXPECT_TRUE((patch.copy[v] == LatticeCopy{0, 0}));
  }
  // Welded: no two patch vertices at one place.
  for (int p = 0; p < patch.mesh.vertex_count; ++p) {
    for (int q = p + 1; q < patch.mesh.vertex_count; ++q) {
      ASSERT_GT(
          (patch.rest_positions.segment<3>(3 * p) - patch.rest_positions.segment<3>(3 * q)).norm(),
          0.1 * kCellSize / kCellQuads);
    }
  }
}

TEST(PeriodicImageContact, EnergyCountsEachPairClassOnceAsThePlainTilingsDo) {
  // Pairs within d̂ join neighbouring copies at most, so the m x m plain tiling's barrier sum
  // is E(m) = m² A + m (m − 1) B + (m − 1)² C (A: pairs in a cell, B: across an edge of the
  // lattice, C: across a corner), and the periodic cell's is
  // A + B + C = (E(3) − 2 E(2) + E(1)) / 2.
  const Sheet cell = testing::periodic_cell(kCellQuads, kCellSize, false);
  const double dhat = 0.7 * kCellSize / kCellQuads;  // well inside a cell, beyond the clearance
  const Eigen::VectorXd x = periodic_state(cell, 0.15 * kCellSize / kCellQuads, rest_lattice(cell));
  PeriodicImageContact periodic(cell, ContactOptions{ContactMode::kOn, dhat},
                                ContactHessian::kExact);
  ASSERT_TRUE(periodic.update(x));
  const double per_cell = periodic.energy(x) / periodic.patch_contact().stiffness();
  double E[4];
  for (int m = 1; m <= 3; ++m) {
    const Tiling tiling = plain_tiling(cell, x, rest_lattice(cell), m);
    SelfContactPotential plain(tiling.sheet, ContactOptions{ContactMode::kOn, dhat});
    ASSERT_TRUE(plain.update(tiling.x));
    E[m] = plain.energy(tiling.x) / plain.stiffness();
  }
  EXPECT_GT(E[2], 4.0 * E[1] * (1.0 + 1e-3)) << "premise: pairs across the seams";
  EXPECT_NEAR(per_cell, 0.5 * (E[3] - 2.0 * E[2] + E[1]), 1e-10 * per_cell);
}

class PeriodicImageDerivatives : public ::testing::TestWithParam<bool> {};

TEST_P(PeriodicImageDerivatives, GradientAndHessianMatchFiniteDifferences) {
  const bool free = GetParam();
  const Sheet cell = testing::periodic_cell(kCellQuads, kCellSize, free);
  const double dhat = 0.7 * kCellSize / kCellQuads;
  LatticeVectors lattice = rest_lattice(cell);
  if (free) {  // sheared and stretched in its plane
    lattice[0] *= 0.97;
    lattice[1] += Eigen::Vector3d(0.04 * kCellSize, 0.0, 0.0);
  }
  const Eigen::VectorXd x = periodic_state(cell, 0.15 * kCellSize / kCellQuads, lattice);
  PeriodicImageContact contact(cell, ContactOptions{ContactMode::kOn, dhat},
                               ContactHessian::kExact);
  ASSERT_TRUE(contact.update(x));
  int image_terms = 0;
  for (const auto& c : contact.patch_contact().constraints()) {
    for (int k = 0; k < c.vertex_count(); ++k) image_terms += c.vertices[k] >= cell.vertex_count();
  }
  ASSERT_GT(image_terms, 0) << "premise: the images are within d̂";
  const int n = cell.dof_count();
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  std::vector<Eigen::Triplet<double>> entries;
  contact.add_derivatives(x, g, entries);
  EXPECT_GE(contact.hessian_entry_count(x), entries.size());  // a bound, for the memory limit
  auto energy = [&](const Eigen::VectorXd& y) { return contact.energy(y); };
  EXPECT_LE(testing::gradient_error(energy, x, g, 1e-9), 1e-6);
  // The upper triangle (extra_potential.h), images below the cell's diagonal swapped.
  for (const auto& t : entries) EXPECT_LE(t.row(), t.col());
  const Eigen::MatrixXd H(symmetric_from_upper(entries, n));
  Eigen::VectorXd g_alone = Eigen::VectorXd::Zero(n);
  contact.add_gradient(x, g_alone);
  EXPECT_EQ(g_alone, g);
  auto gradient = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
    Eigen::VectorXd gy = Eigen::VectorXd::Zero(n);
    std::vector<Eigen::Triplet<double>> unused;
    contact.add_derivatives(y, gy, unused);
    return gy;
  };
  EXPECT_LE(testing::hessian_error(gradient, x, H, 1e-9), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(FixedAndFreeLattice, PeriodicImageDerivatives, ::testing::Bool());

/// examples/scenes/periodic_cell_free_lattice.json: a 0.1 m cell of 10 x 10 quads, hinges,
/// h = 0.5 mm, free lattice.
Sheet example_free_cell() {
  SheetSpec spec;
  spec.mesh = testing::square_mesh(10, TriangulationPattern::kUniform, 0.1);
  spec.material = IsotropicMaterial{4e6, 0.2, 5e-4, 500};
  PeriodicBoundary periodic;
  periodic.lattice_vector_0 = Eigen::Vector3d(0.1, 0, 0);
  periodic.lattice_vector_1 = Eigen::Vector3d(0, 0.1, 0);
  periodic.free_lattice = true;
  spec.boundary.periodic = periodic;
  auto sheet = Sheet::create(std::move(spec));
  EXPECT_TRUE(sheet.ok()) << sheet.status().to_string();
  return std::move(sheet).value();
}

/// Whether the 3 x 3 tiling of a step (its positions and lattice) has intersecting faces.
bool tiling_intersects(const Sheet& cell, const StepRecord& step) {
  PeriodicBoundary now = *cell.spec().boundary.periodic;
  now.lattice_vector_0 = (*step.lattice_vectors)[0];
  now.lattice_vector_1 = (*step.lattice_vectors)[1];
  const TriangleMesh rest =
      tile_periodic(cell.mesh(), cell.reference_positions(), *cell.spec().boundary.periodic, 3, 3);
  const std::vector<int> map = weld_map(rest, 1e-9 * cell.mean_edge_length());
  const TriangleMesh tiled = welded(tile_periodic(cell.mesh(), step.positions, now, 3, 3), map);
  return mesh_self_intersects(tiled, flatten(tiled.vertices));
}

TEST(PeriodicImageContact, FoldedCellStaysOutOfItsNeighbours) {
  // The fold: mode 3 to 170° (linearised) in 10 steps. The cell alone never meets
  // itself, but without its images it folds through its neighbours; with them, contact on
  // and auto (which must switch itself on) keep every tiled step intersection-free.
  const Sheet cell = example_free_cell();
  ModeOptions mode_options;
  mode_options.count = 12;
  auto modes = compute_linear_modes(cell, mode_options);
  ASSERT_TRUE(modes.ok()) << modes.status().to_string();
  struct Case {
    const char* name;
    ContactMode mode;
    bool images;
  };
  const Case cases[] = {{"on, cell only", ContactMode::kOn, false},
                        {"on, with images", ContactMode::kOn, true},
                        {"auto, with images", ContactMode::kAuto, true}};
  for (const Case& c : cases) {
    ExtrapolationRequest request;
    request.modes = {ModeWeight{3, 1.0}};
    request.max_linearised_fold_angle_deg = 170.0;
    request.steps = 10;
    request.contact.mode = c.mode;
    request.contact.periodic_images = c.images;
    const auto start = std::chrono::steady_clock::now();
    auto result = extrapolate(cell, *modes, request);
    ASSERT_TRUE(result.ok()) << result.status().to_string();
    ASSERT_TRUE(result->completed) << c.name << ": " << result->failure.to_string();
    bool intersected = false, active = false;
    for (const StepRecord& step : result->steps) {
      intersected |= tiling_intersects(cell, step);
      active |= step.contact_active;
    }
    std::printf("%-18s %d Newton iterations, %.2f s\n", c.name, result->total_newton_iterations,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    EXPECT_EQ(intersected, !c.images) << c.name;
    EXPECT_TRUE(active) << c.name;
  }
}

}  // namespace
}  // namespace modalfold
