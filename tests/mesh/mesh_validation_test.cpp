// validate_mesh: counts against independent truths, each error naming its element, the
// orientation repair, warnings.
#include "core/mesh/mesh_validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/mesh/mesh_generators.h"
#include "core/mesh/mesh_io.h"
#include "mesh_test_util.h"

namespace modalfold {
namespace {

using testing::make_mesh;

void expect_invalid(TriangleMesh mesh, const std::string& message) {
  StatusOr<MeshReport> report = validate_mesh(mesh);
  ASSERT_FALSE(report.ok()) << "expected: " << message;
  EXPECT_EQ(report.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(report.status().message().find(message), std::string::npos)
      << report.status().message();
}

TriangleMesh square_sheet(int n) {
  return *rectangle_sheet(1.0, 1.0, n, n, TriangulationPattern::kUniform);
}

TEST(ValidateMesh, SizeBeyondDoublePrecisionIsNamedNotTakenForAZeroArea) {
  // At 1e150 the squared areas overflow and at 1e-150 they underflow: both used to read as
  // "near-zero area inf" / "0". The limits leave the usual units far inside.
  for (const double scale : {1e150, 1e-150, 1e60, 1e-60}) {
    TriangleMesh mesh = square_sheet(3);
    mesh.vertices *= scale;
    expect_invalid(mesh, "its size (bounding-box diagonal) is");
  }
  for (const double scale : {1e6, 1e-6}) {
    TriangleMesh mesh = square_sheet(3);
    mesh.vertices *= scale;
    EXPECT_TRUE(validate_mesh(mesh).ok()) << scale;
  }
}

TEST(ValidateMesh, CountsOfTheExampleMatchEulerForADisk) {
  StatusOr<TriangleMesh> mesh = read_mesh(testing::example_mesh("square20x20.obj"));
  ASSERT_TRUE(mesh.ok());
  StatusOr<MeshReport> report = validate_mesh(*mesh);
  ASSERT_TRUE(report.ok()) << report.status().to_string();
  const int cells_per_side = 20;
  const int expected_edges = report->vertex_count + report->face_count - 1;  // V - E + F = 1
  EXPECT_EQ(report->vertex_count, 441);
  EXPECT_EQ(report->face_count, 800);
  EXPECT_EQ(report->edge_count, expected_edges);
  EXPECT_EQ(report->boundary_edge_count, 4 * cells_per_side);
  EXPECT_EQ(report->interior_edge_count, expected_edges - 4 * cells_per_side);
  EXPECT_EQ(report->component_count, 1);
  EXPECT_EQ(report->boundary_loop_count, 1);
  EXPECT_EQ(report->reoriented_face_count, 0);
  EXPECT_TRUE(report->warnings.empty());
}

TEST(ValidateMesh, RejectsEmptyMeshes) {
  expect_invalid(TriangleMesh{}, "mesh has no vertices");
  TriangleMesh points = make_mesh({{0, 0, 0}}, {});
  expect_invalid(points, "mesh has no faces");
}

TEST(ValidateMesh, RejectsNonFiniteCoordinatesNamingTheVertex) {
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    TriangleMesh mesh = square_sheet(4);
    mesh.vertices(12, 1) = bad;
    expect_invalid(mesh, "vertex 12 has a non-finite coordinate");
  }
}

TEST(ValidateMesh, RejectsIndicesOutOfRangeAndRepeatedVertices) {
  TriangleMesh mesh = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 3}});
  expect_invalid(mesh, "face 0 (0, 1, 3) references vertex 3, out of range (3 vertices)");
  mesh.faces(0, 2) = -1;
  expect_invalid(mesh, "references vertex -1");
  mesh.faces.row(0) << 0, 1, 1;
  expect_invalid(mesh, "face 0 (0, 1, 1) has a repeated vertex");
}

TEST(ValidateMesh, RejectsNearZeroAreaRelativeToTheMeanAtAnyScale) {
  for (const double scale : {1e-8, 1.0, 1e8}) {
    TriangleMesh mesh = square_sheet(2);
    mesh.vertices *= scale;
    // Make face 3 a sliver: move vertex 4 (centre) onto the line of face 3's other two
    // vertices, then a hair (1e-14 of the size) off it.
    const int f = 3;
    const int moved = 4;
    int others[2], count = 0;
    for (int k = 0; k < 3; ++k) {
      if (mesh.faces(f, k) != moved) others[count++] = mesh.faces(f, k);
    }
    ASSERT_EQ(count, 2);
    const Eigen::RowVector3d mid =
        0.5 * (mesh.vertices.row(others[0]) + mesh.vertices.row(others[1]));
    const Eigen::RowVector3d off(0, 0, 1e-14 * scale);
    TriangleMesh sliver = mesh;
    sliver.vertices.row(moved) = mid + off;
    expect_invalid(sliver, "face 3 (");
    expect_invalid(sliver, "has near-zero area");
    StatusOr<MeshReport> fine = validate_mesh(mesh);
    EXPECT_TRUE(fine.ok()) << "scale " << scale;
  }
}

TEST(ValidateMesh, RejectsNeedlesOfOrdinaryAreaAtAnyScale) {
  // A needle as long as its neighbours: its area is far above the near-zero bound, but its
  // altitude is 1e-8 of its length, where K's rigid modes are lost in round-off.
  for (const double scale : {1e-8, 1.0, 1e8}) {
    auto needle = [&](double height) {
      TriangleMesh mesh;
      mesh.vertices.resize(5, 3);
      mesh.vertices << 0, 0, 0, 1, 0, 0, 0.5, height, 0, 0.5, -1, 0, 0.5, 1, 0.1;
      mesh.vertices *= scale;
      mesh.faces.resize(4, 3);
      mesh.faces << 0, 1, 2, 0, 3, 1, 0, 2, 4, 2, 1, 4;
      return mesh;
    };
    expect_invalid(needle(1e-8), "face 0 (0, 1, 2) is a sliver: its smallest altitude is");
    TriangleMesh thin = needle(1e-4);
    EXPECT_TRUE(validate_mesh(thin).ok()) << "scale " << scale;
  }
}

TEST(ValidateMesh, WarnsAboutSmallButAcceptedFaces) {
  // A well-shaped face 1e-4 the size of its neighbour (a graded fan, not a sliver).
  const double s = 1e-4;
  TriangleMesh mesh = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-s, 0, 0}, {0, -s, 0}},
                                {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}});
  StatusOr<MeshReport> report = validate_mesh(mesh);
  ASSERT_TRUE(report.ok()) << report.status().to_string();
  ASSERT_EQ(report->warnings.size(), 1u);
  EXPECT_NE(report->warnings[0].find("1 faces are smaller than 1e-06 of the mean face area: 2"),
            std::string::npos)
      << report->warnings[0];
}

TEST(ValidateMesh, RejectsDuplicateFacesWhateverTheirOrientation) {
  const auto vertices = {std::array<double, 3>{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  TriangleMesh same = make_mesh(vertices, {{0, 1, 2}, {1, 3, 2}, {1, 2, 0}});
  expect_invalid(same, "faces 0 and 2 are duplicates (vertices 0, 1, 2)");
  TriangleMesh flipped = make_mesh(vertices, {{0, 1, 2}, {2, 1, 0}});
  expect_invalid(flipped, "faces 0 and 1 are duplicates");
}

TEST(ValidateMesh, RejectsNonManifoldEdgeNamingItsVerticesAndFaces) {
  TriangleMesh fin = make_mesh({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}},
                               {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  expect_invalid(fin, "non-manifold edge (0, 1) is shared by 3 faces: 0, 1, 2");
}

TEST(ValidateMesh, ReorientsFlippedFacesAndWarns) {
  const TriangleMesh original = square_sheet(6);
  TriangleMesh mesh = original;
  for (const int f : {3, 17, 40, 71}) std::swap(mesh.faces(f, 1), mesh.faces(f, 2));
  StatusOr<MeshReport> report = validate_mesh(mesh);
  ASSERT_TRUE(report.ok()) << report.status().to_string();
  EXPECT_EQ(report->reoriented_face_count, 4);
  ASSERT_EQ(report->warnings.size(), 1u);
  EXPECT_EQ(report->warnings[0], "reoriented 4 faces");
  EXPECT_EQ(mesh.faces, original.faces);
}

TEST(ValidateMesh, KeepsTheOrientationOfEachComponentsFirstFace) {
  const TriangleMesh original = square_sheet(3);
  TriangleMesh mesh = original;
  std::swap(mesh.faces(0, 1), mesh.faces(0, 2));
  StatusOr<MeshReport> report = validate_mesh(mesh);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->reoriented_face_count, original.face_count() - 1);
  for (int f = 0; f < mesh.face_count(); ++f) EXPECT_LT(testing::signed_area_z(mesh, f), 0.0);
}

TEST(ValidateMesh, LeavesAConsistentlyClockwiseComponentAlone) {
  TriangleMesh mesh = square_sheet(3);
  mesh.faces.col(1).swap(mesh.faces.col(2));
  StatusOr<MeshReport> report = validate_mesh(mesh);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->reoriented_face_count, 0);
}

TEST(ValidateMesh, RejectsAMoebiusStripAndLeavesItUnchanged) {
  TriangleMesh strip = testing::strip_mesh(12, /*twisted=*/true);
  const FaceMatrix before = strip.faces;
  StatusOr<MeshReport> report = validate_mesh(strip);
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(report.status().message().find("the component containing face 0 is not orientable"),
            std::string::npos)
      << report.status().message();
  EXPECT_EQ(strip.faces, before);
}

TEST(ValidateMesh, AcceptsAnAnnulusWithTwoBoundaryLoops) {
  TriangleMesh ring = testing::strip_mesh(12, /*twisted=*/false);
  StatusOr<MeshReport> report = validate_mesh(ring);
  ASSERT_TRUE(report.ok()) << report.status().to_string();
  EXPECT_EQ(report->boundary_loop_count, 2);
  EXPECT_EQ(report->vertex_count - report->edge_count + report->face_count, 0);  // annulus
  EXPECT_EQ(report->reoriented_face_count, 0);
}

TEST(ValidateMesh, WarnsAboutUnreferencedVerticesAndKeepsThem) {
  TriangleMesh mesh = make_mesh({{0, 0, 0}, {5, 5, 5}, {1, 0, 0}, {0, 1, 0}}, {{0, 2, 3}});
  StatusOr<MeshReport> report = validate_mesh(mesh);
  ASSERT_TRUE(report.ok()) << report.status().to_string();
  EXPECT_EQ(report->vertex_count, 4);
  ASSERT_EQ(report->warnings.size(), 1u);
  EXPECT_NE(report->warnings[0].find("1 vertices are used by no face"), std::string::npos);
  EXPECT_NE(report->warnings[0].find(": 1"), std::string::npos);
}

TEST(ValidateMesh, CountsComponentsSeparately) {
  TriangleMesh mesh = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}},
                                {{0, 1, 2}, {3, 5, 4}});
  StatusOr<MeshReport> report = validate_mesh(mesh);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->component_count, 2);
  EXPECT_EQ(report->boundary_loop_count, 2);
  EXPECT_EQ(report->reoriented_face_count, 0);  // each component keeps its own first face
}

}  // namespace
}  // namespace modalfold
