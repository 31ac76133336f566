#include "core/contact/certificates/height_field_certificate.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <string>

#include "core/contact/potentials/self_contact_potential.h"
#include "support/contact_meshes.h"
#include "support/finite_difference.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

constexpr int kHeightFieldCells = 8;
constexpr double kHeightFieldSheetSize = 0.2;
constexpr double kHeightFieldCellSize = kHeightFieldSheetSize / kHeightFieldCells;

std::mt19937& height_field_rng() {
  static std::mt19937 generator(7321u);
  return generator;
}

using testing::contact_mesh;

Eigen::VectorXd positions(const TriangleMesh& mesh) { return flatten(mesh.vertices); }

/// The smallest distance between two primitives sharing no vertex if some pair is within
/// `distance` (the box candidates hold every such pair), otherwise infinity.
double brute_clearance_within(const ContactMesh& mesh, const Eigen::VectorXd& x, double distance) {
  const ContactCandidates near = box_candidates(mesh, x, distance);
  double d2 = std::numeric_limits<double>::infinity();
  for (const auto& c : near.point_triangle) d2 = std::min(d2, squared_distance(mesh, x, c));
  for (const auto& c : near.edge_edge) d2 = std::min(d2, squared_distance(mesh, x, c));
  return std::sqrt(d2);
}

/// The smallest distance between two primitives sharing no vertex, over every pair.
double brute_clearance(const ContactMesh& mesh, const Eigen::VectorXd& x) {
  return brute_clearance_within(mesh, x, 1e3);
}

/// The largest distance the certificate clears at x (bisection; 0 if none).
double certified_distance(const HeightFieldCertificate& certificate, const Eigen::VectorXd& x) {
  double lo = 0.0, hi = kHeightFieldSheetSize;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (certificate.certifies(x, mid) ? lo : hi) = mid;
  }
  return lo;
}

/// A random smooth height field over the sheet (waves and a tilt, amplitude up to `height`),
/// with in-plane noise, turned by a random rotation and moved.
Eigen::VectorXd random_height_field(const TriangleMesh& mesh, double height) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double kx = 40.0 * u(height_field_rng()), ky = 40.0 * u(height_field_rng()),
               phase = 3.0 * u(height_field_rng());
  const double amplitude = height * std::abs(u(height_field_rng())), tilt = u(height_field_rng());
  Eigen::VectorXd x = positions(mesh);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const double px = x[3 * v], py = x[3 * v + 1];
    x[3 * v + 2] = amplitude * std::sin(kx * px + phase) * std::cos(ky * py) + tilt * px;
  }
  x += testing::random_vector(x.size(), 0.15 * kHeightFieldCellSize, height_field_rng());
  const Eigen::Matrix3d r = testing::random_rotation(height_field_rng());
  const Eigen::Vector3d shift(u(height_field_rng()), u(height_field_rng()), u(height_field_rng()));
  for (int v = 0; v < mesh.vertex_count(); ++v)
    x.segment<3>(3 * v) = r * x.segment<3>(3 * v) + shift;
  return x;
}

TEST(HeightFieldCertificate, IsAvailableOnlyForAConsistentlyOrientedDisk) {
  const TriangleMesh square = testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize);
  EXPECT_TRUE(HeightFieldCertificate(contact_mesh(square)).available());

  // Two sheets side by side: two components.
  TriangleMesh pair;
  pair.vertices.resize(2 * square.vertex_count(), 3);
  TriangleMesh moved = square;
  moved.vertices.col(0).array() += 2.0 * kHeightFieldSheetSize;
  pair.vertices << square.vertices, moved.vertices;
  pair.faces.resize(2 * square.face_count(), 3);
  pair.faces << square.faces, (square.faces.array() + square.vertex_count()).matrix();
  EXPECT_FALSE(HeightFieldCertificate(contact_mesh(pair)).available());

  // A hole in the middle: two boundary loops.
  std::vector<int> kept;
  for (int f = 0; f < square.face_count(); ++f) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i)
      centroid += square.vertices.row(square.faces(f, i)).transpose() / 3.0;
    if (centroid.head<2>().cwiseAbs().maxCoeff() > 0.2 * kHeightFieldSheetSize) kept.push_back(f);
  }
  TriangleMesh holed = square;
  holed.faces.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t i = 0; i < kept.size(); ++i) holed.faces.row(i) = square.faces.row(kept[i]);
  EXPECT_FALSE(
      HeightFieldCertificate(make_contact_mesh(holed.vertex_count(), holed.faces, {})).available());

  // One face turned over.
  TriangleMesh flipped = square;
  std::swap(flipped.faces(5, 1), flipped.faces(5, 2));
  EXPECT_FALSE(HeightFieldCertificate(make_contact_mesh(flipped.vertex_count(), flipped.faces, {}))
                   .available());

  // A closed surface (tetrahedron): no boundary.
  TriangleMesh tetrahedron;
  tetrahedron.vertices.resize(4, 3);
  tetrahedron.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  tetrahedron.faces.resize(4, 3);
  tetrahedron.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  EXPECT_FALSE(HeightFieldCertificate(contact_mesh(tetrahedron)).available());
}

TEST(HeightFieldCertificate, ClearsAFlatSheetUpToItsTrueClearanceAndNoFurther) {
  const TriangleMesh square = testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize);
  const ContactMesh mesh = contact_mesh(square);
  const HeightFieldCertificate certificate(mesh);
  const Eigen::VectorXd x = positions(square);
  const double clearance = brute_clearance(mesh, x);
  // Flat, the nearest pairs are a vertex and the faces across its link: the star radius.
  EXPECT_NEAR(clearance, kHeightFieldCellSize / std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(certificate.certifies(x, 0.999 * clearance));
  EXPECT_FALSE(certificate.certifies(x, clearance));
  // Distances do not see a rigid motion, nor does the certificate.
  const Eigen::Matrix3d r = testing::random_rotation(height_field_rng());
  Eigen::VectorXd y = x;
  for (int v = 0; v < square.vertex_count(); ++v) y.segment<3>(3 * v) = r * x.segment<3>(3 * v);
  EXPECT_TRUE(certificate.certifies(y, 0.999 * clearance));
}

TEST(HeightFieldCertificate, NeverClearsADistanceSomePairIsWithin) {
  const TriangleMesh square = testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize);
  const ContactMesh mesh = contact_mesh(square);
  const HeightFieldCertificate certificate(mesh);
  int certified = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd x =
        random_height_field(square, (trial % 4 + 1) * 0.5 * kHeightFieldCellSize);
    const double cleared = certified_distance(certificate, x);
    if (cleared > 0.0) ++certified;
    EXPECT_LT(cleared, brute_clearance(mesh, x)) << "trial " << trial;
  }
  // Most of the random height fields are certified at some distance: the test has teeth.
  EXPECT_GT(certified, 100);
}

TEST(HeightFieldCertificate, NeverClearsAPathThatComesWithinTheDistance) {
  const TriangleMesh square = testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize);
  const ContactMesh mesh = contact_mesh(square);
  const HeightFieldCertificate certificate(mesh);
  constexpr int kSamples = 40;
  int certified = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd x = random_height_field(square, kHeightFieldCellSize);
    const Eigen::VectorXd dx = random_height_field(square, kHeightFieldCellSize) - x;
    const double cleared = certified_distance(certificate, x);
    if (!(cleared > 0.0)) continue;
    // Scale the step so that some paths are cleared and some are not.
    const Eigen::VectorXd step = (0.02 * (trial % 10 + 1)) * dx;
    const double distance = 0.5 * cleared;
    if (!certificate.certifies(x, step, distance)) continue;
    ++certified;
    for (int k = 0; k <= kSamples; ++k) {
      const Eigen::VectorXd y = x + (static_cast<double>(k) / kSamples) * step;
      EXPECT_GT(brute_clearance_within(mesh, y, distance), distance)
          << "trial " << trial << " sample " << k;
    }
  }
  EXPECT_GT(certified, 20);
}

TEST(HeightFieldCertificate, ChecksThePathNotOnlyItsEnds) {
  // A half turn in the plane by straight lines: both ends are the flat sheet turned, but
  // halfway every vertex passes through the centre.
  const TriangleMesh square = testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize);
  const ContactMesh mesh = contact_mesh(square);
  const HeightFieldCertificate certificate(mesh);
  const Eigen::VectorXd x = positions(square);
  const Eigen::VectorXd dx = -2.0 * x;
  const double distance = 0.5 * kHeightFieldCellSize;
  EXPECT_TRUE(certificate.certifies(x, distance));
  EXPECT_TRUE(certificate.certifies(Eigen::VectorXd(x + dx), distance));
  EXPECT_FALSE(certificate.certifies(x, dx, distance));
  EXPECT_TRUE(certificate.certifies(x, Eigen::VectorXd(0.1 * dx), distance));
}

/// The square sheet with its upper half folded down over the lower half, `gap` above it.
Eigen::VectorXd folded_over(const TriangleMesh& square, double gap) {
  Eigen::VectorXd x = positions(square);
  for (int v = 0; v < square.vertex_count(); ++v) {
    const double y = x[3 * v + 1];
    if (y > 0.0) {
      // Around a half cylinder of diameter `gap` at y = 0.
      const double angle = std::min(std::numbers::pi, y / (0.5 * gap));
      const double rest = y - std::min(y, 0.5 * gap * std::numbers::pi);
      x[3 * v + 1] = 0.5 * gap * std::sin(angle) - rest;
      x[3 * v + 2] = 0.5 * gap * (1.0 - std::cos(angle));
    }
  }
  return x;
}

TEST(HeightFieldCertificate, RefusesASheetFoldedOverItself) {
  const TriangleMesh square = testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize);
  const ContactMesh mesh = contact_mesh(square);
  const HeightFieldCertificate certificate(mesh);
  const double gap = 0.2 * kHeightFieldCellSize;
  const Eigen::VectorXd x = folded_over(square, gap);
  EXPECT_LT(brute_clearance(mesh, x), 1.5 * gap);
  EXPECT_FALSE(certificate.certifies(x, 1e-9));
}

TEST(HeightFieldCertificate, RefusesAStripWoundOverItselfWhoseStarsAreAllFine) {
  // A strip wound one and a half turns as a flat helix: every face looks up, every star is
  // clear, but the turns lie a pitch above each other. Only the boundary tells.
  TriangleMesh strip =
      std::move(rectangle_sheet(1.0, 0.1, 60, 2, TriangulationPattern::kUniform)).value();
  const double pitch = 0.01, inner = 0.3, turns = 1.5;
  for (int v = 0; v < strip.vertex_count(); ++v) {
    const double s = strip.vertices(v, 0) + 0.5, w = strip.vertices(v, 1) + 0.05;
    const double angle = 2.0 * std::numbers::pi * turns * s;
    const double radius = inner + w;
    strip.vertices.row(v) << radius * std::cos(angle), radius * std::sin(angle),
        pitch * angle / (2.0 * std::numbers::pi);
  }
  const ContactMesh mesh = contact_mesh(strip);
  const HeightFieldCertificate certificate(mesh);
  ASSERT_TRUE(certificate.available());
  const Eigen::VectorXd x = positions(strip);
  const double clearance = brute_clearance(mesh, x);
  EXPECT_LE(clearance, pitch);
  EXPECT_FALSE(certificate.certifies(x, clearance));
  EXPECT_FALSE(certificate.certifies(x, 0.5 * clearance));
}

/// Whether a pair has a vertex of `thin` as its point or as an endpoint of either edge.
bool involves(const ContactMesh&, const std::vector<char>& thin, const PointTriangleCandidate& c) {
  return thin[static_cast<size_t>(c.vertex)] != 0;
}
bool involves(const ContactMesh& mesh, const std::vector<char>& thin, const EdgeEdgeCandidate& c) {
  for (int e : {c.edge0, c.edge1})
    for (int v : mesh.edges[static_cast<size_t>(e)])
      if (thin[static_cast<size_t>(v)]) return true;
  return false;
}

std::vector<char> flags(int vertex_count, const std::vector<int>& vertices) {
  std::vector<char> out(static_cast<size_t>(vertex_count), 0);
  for (int v : vertices) out[static_cast<size_t>(v)] = 1;
  return out;
}

/// Every pair within `distance` at y involves a thin vertex, and the restricted query at y
/// (dx == nullptr) or over the path finds it.
void expect_left_pairs_covered(const ContactMesh& mesh, const Eigen::VectorXd& y,
                               const std::vector<char>& thin, double distance,
                               const ContactCandidates& found, const std::string& where) {
  std::set<std::pair<int, int>> have_pt, have_ee;
  for (const auto& c : found.point_triangle) {
    EXPECT_TRUE(involves(mesh, thin, c)) << where;
    have_pt.insert({c.vertex, c.face});
  }
  for (const auto& c : found.edge_edge) {
    EXPECT_TRUE(involves(mesh, thin, c)) << where;
    EXPECT_LT(c.edge0, c.edge1) << where;
    EXPECT_TRUE(have_ee.insert({c.edge0, c.edge1}).second) << where;
  }
  const ContactCandidates near = box_candidates(mesh, y, distance);
  for (const auto& c : near.point_triangle) {
    if (squared_distance(mesh, y, c) > distance * distance) continue;
    EXPECT_TRUE(involves(mesh, thin, c)) << where << ": point " << c.vertex << " face " << c.face;
    EXPECT_TRUE(have_pt.count({c.vertex, c.face})) << where;
  }
  for (const auto& c : near.edge_edge) {
    if (squared_distance(mesh, y, c) > distance * distance) continue;
    EXPECT_TRUE(involves(mesh, thin, c)) << where << ": edges " << c.edge0 << " " << c.edge1;
    EXPECT_TRUE(have_ee.count({c.edge0, c.edge1})) << where;
  }
}

TEST(HeightFieldCertificate, LeavesOnlyThePairsOfItsThinVerticesAndTheQueryFindsThem) {
  // Steep waves: the projection still embeds the sheet, but squeezes the stars on the
  // slopes below the distance.
  const TriangleMesh square = testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize);
  const ContactMesh mesh = contact_mesh(square);
  const HeightFieldCertificate certificate(mesh);
  const double distance = 0.5 * kHeightFieldCellSize;
  int partial = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const Eigen::VectorXd x = random_height_field(square, (trial % 3 + 2) * kHeightFieldCellSize);
    std::vector<int> thin;
    if (!certificate.embeds(x, nullptr, distance, static_cast<size_t>(square.vertex_count()), thin))
      continue;
    if (!thin.empty()) ++partial;
    const std::vector<char> marked = flags(square.vertex_count(), thin);
    expect_left_pairs_covered(mesh, x, marked, distance,
                              box_candidates_involving(mesh, x, nullptr, distance, marked),
                              "trial " + std::to_string(trial));
  }
  EXPECT_GT(partial, 20);
}

TEST(HeightFieldCertificate, LeavesOnlyThePairsOfItsThinVerticesOnAPath) {
  const TriangleMesh square = testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize);
  const ContactMesh mesh = contact_mesh(square);
  const HeightFieldCertificate certificate(mesh);
  const double distance = 0.5 * kHeightFieldCellSize;
  constexpr int kSamples = 20;
  int partial = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd x = random_height_field(square, 2.0 * kHeightFieldCellSize);
    const Eigen::VectorXd step =
        (0.05 * (trial % 5 + 1)) * (random_height_field(square, 2.0 * kHeightFieldCellSize) - x);
    std::vector<int> thin;
    if (!certificate.embeds(x, &step, distance, static_cast<size_t>(square.vertex_count()), thin))
      continue;
    if (!thin.empty()) ++partial;
    const std::vector<char> marked = flags(square.vertex_count(), thin);
    const ContactCandidates found = box_candidates_involving(mesh, x, &step, distance, marked);
    for (int k = 0; k <= kSamples; ++k) {
      const Eigen::VectorXd y = x + (static_cast<double>(k) / kSamples) * step;
      expect_left_pairs_covered(mesh, y, marked, distance, found,
                                "trial " + std::to_string(trial) + " sample " + std::to_string(k));
    }
  }
  EXPECT_GT(partial, 10);
}

TEST(HeightFieldCertificate, ASqueezedStarIsFoundByTheRestrictedQueryAsByTheSearch) {
  // A vertex dragged in the plane toward the far edge of its star, step by step as the
  // solver goes (max_step, update): the certificate leaves that star thin, the restricted
  // query finds the vertex nearing the face beyond, and kAuto switches on at the same step,
  // with the same steps, as the always-search reference.
  const Sheet sheet = testing::make_sheet(testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize));
  const Eigen::VectorXd x0 = sheet.reference_positions();
  // An interior vertex and the direction to the midpoint of an edge opposite it.
  const int v = (kHeightFieldCells / 2) * (kHeightFieldCells + 1) + kHeightFieldCells / 2;
  const Eigen::Vector3d target =
      0.5 * (x0.segment<3>(3 * (v + 1)) + x0.segment<3>(3 * (v + kHeightFieldCells + 1)));
  struct Run {
    std::vector<double> steps;
    int first_active = -1;
    int searches_before = 0;
  };
  auto drive = [&](bool certificate) {
    SelfContactPotential contact(sheet, ContactOptions{ContactMode::kAuto, 0.0});
    contact.set_far_certificate(certificate);
    Eigen::VectorXd x = x0;
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(x.size());
    dx.segment<3>(3 * v) = 0.05 * (target - x0.segment<3>(3 * v));
    Run run;
    contact.update(x);
    for (int k = 0; k < 40 && run.first_active < 0; ++k) {
      run.searches_before = contact.broad_phase().searches();
      const double t = contact.max_step(x, dx);
      run.steps.push_back(t);
      x += t * dx;
      if (contact.update(x)) run.first_active = k;
    }
    return run;
  };
  const Run certified = drive(true);
  const Run reference = drive(false);
  ASSERT_GE(reference.first_active, 0);
  EXPECT_EQ(certified.first_active, reference.first_active);
  EXPECT_EQ(certified.steps, reference.steps);
  // Until the step that switched contact on, the certificate and its query did all the work.
  EXPECT_EQ(certified.searches_before, 0);
  EXPECT_GT(reference.searches_before, 0);
}

TEST(HeightFieldCertificate, SparesAGentleFoldEveryPairSearchAndChangesNoStep) {
  // kAuto driving a square sheet from flat into a shallow trough, a step at a time as the
  // solver does (max_step, then update at the state reached): with the certificate no pair
  // search runs at all, and every step and activation is the always-search reference's.
  const Sheet sheet = testing::make_sheet(testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize));
  auto drive = [&](bool certificate, std::vector<double>& steps) {
    SelfContactPotential contact(sheet, ContactOptions{ContactMode::kAuto, 0.0});
    contact.set_far_certificate(certificate);
    Eigen::VectorXd x = sheet.reference_positions();
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(x.size());
    for (int v = 0; v < sheet.vertex_count(); ++v)
      dx[3 * v + 2] = 0.002 * x[3 * v] * x[3 * v] / kHeightFieldSheetSize;
    EXPECT_FALSE(contact.update(x));
    for (int k = 0; k < 20; ++k) {
      const double t = contact.max_step(x, dx);
      steps.push_back(t);
      x += t * dx;
      EXPECT_FALSE(contact.update(x));
    }
    return contact.broad_phase().searches();
  };
  std::vector<double> certified_steps, reference_steps;
  EXPECT_EQ(drive(true, certified_steps), 0);
  EXPECT_GT(drive(false, reference_steps), 0);
  EXPECT_EQ(certified_steps, reference_steps);
}

TEST(HeightFieldCertificate, ACertifiedStepVouchesOnlyForTheStatesOnIt) {
  // max_step clears a small step of the flat sheet at the band, which spares the update at
  // its end a check; an update at a state off the step (folded over, within d̂ of itself)
  // must still find the contact.
  const TriangleMesh square = testing::square_mesh(
      kHeightFieldCells, TriangulationPattern::kUniform, kHeightFieldSheetSize);
  const Sheet sheet = testing::make_sheet(square);
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kAuto, 0.0});
  const Eigen::VectorXd x = sheet.reference_positions();
  const Eigen::VectorXd dx =
      testing::random_vector(x.size(), 0.01 * kHeightFieldCellSize, height_field_rng());
  EXPECT_FALSE(contact.update(x));
  EXPECT_EQ(contact.max_step(x, dx), 1.0);
  EXPECT_FALSE(contact.update(x + dx));
  EXPECT_EQ(contact.broad_phase().searches(), 0);
  const Eigen::VectorXd folded = folded_over(square, 0.5 * contact.activation_distance());
  EXPECT_TRUE(contact.update(folded));
  EXPECT_LT(contact.min_distance(), contact.activation_distance());
}

}  // namespace
}  // namespace modalfold
