/// The nested grid of a regular grid sheet (core/mesh/nested_grid.h): half the cells, the
/// same diagonal and winding, and an interpolation that is exact where the grids meet and for
/// every affine field.

#include "core/mesh/nested_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "core/mesh/mesh_generators.h"

namespace modalfold {
namespace {

TriangleMesh grid(int nx, int ny, TriangulationPattern pattern = TriangulationPattern::kUniform) {
  auto mesh = rectangle_sheet(0.2, 0.1, nx, ny, pattern);
  EXPECT_TRUE(mesh.ok()) << mesh.status().to_string();
  return *mesh;
}

Eigen::Vector3d face_normal(const TriangleMesh& mesh, int f) {
  const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).transpose();
  const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1)).transpose();
  const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2)).transpose();
  return (b - a).cross(c - a);
}

/// The faces as sorted triples of corner positions, so that two meshes compare whatever
/// their vertex order.
std::vector<std::array<std::array<double, 3>, 3>> face_corners(const TriangleMesh& mesh) {
  std::vector<std::array<std::array<double, 3>, 3>> faces;
  for (int f = 0; f < mesh.face_count(); ++f) {
    std::array<std::array<double, 3>, 3> corners;
    for (int k = 0; k < 3; ++k) {
      for (int a = 0; a < 3; ++a) corners[k][a] = mesh.vertices(mesh.faces(f, k), a);
    }
    std::sort(corners.begin(), corners.end());
    faces.push_back(corners);
  }
  std::sort(faces.begin(), faces.end());
  return faces;
}

TEST(NestedGrid, HalvesAUniformGridKeepingItsDiagonalAndWinding) {
  const TriangleMesh fine = grid(8, 4);
  const auto nested = coarsen_grid(fine);
  ASSERT_TRUE(nested.has_value());
  EXPECT_EQ(nested->cells_x, 4);
  EXPECT_EQ(nested->cells_y, 2);
  const TriangleMesh expected = grid(4, 2);
  ASSERT_EQ(nested->coarse.vertex_count(), expected.vertex_count());
  ASSERT_EQ(nested->coarse.face_count(), expected.face_count());
  EXPECT_EQ(face_corners(nested->coarse), face_corners(expected));
  for (int f = 0; f < nested->coarse.face_count(); ++f) {
    EXPECT_GT(face_normal(nested->coarse, f).z(), 0.0) << f;  // as every fine face's
  }
  for (int f = 0; f < fine.face_count(); ++f) ASSERT_GT(face_normal(fine, f).z(), 0.0);
  for (int v = 0; v < nested->coarse.vertex_count(); ++v) {
    EXPECT_EQ(nested->coarse.vertices.row(v), fine.vertices.row(nested->fine_vertex[v]));
  }
}

TEST(NestedGrid, InterpolationIsExactWhereTheGridsMeetAndForAffineFields) {
  // The grid's vertices and faces shuffled, and mirrored in x (rising diagonals, the other
  // winding): the grid is read from the positions, not from the generator's order.
  TriangleMesh fine = grid(6, 10);
  fine.vertices.col(0) *= -1.0;
  std::vector<int> order(fine.vertex_count());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 random(7);
  std::shuffle(order.begin(), order.end(), random);
  TriangleMesh shuffled = fine;
  for (int v = 0; v < fine.vertex_count(); ++v)
    shuffled.vertices.row(order[v]) = fine.vertices.row(v);
  for (int f = 0; f < fine.face_count(); ++f) {
    for (int k = 0; k < 3; ++k) shuffled.faces(f, k) = order[fine.faces(f, k)];
  }
  const auto nested = coarsen_grid(shuffled);
  ASSERT_TRUE(nested.has_value());
  for (int f = 0; f < nested->coarse.face_count(); ++f) {
    EXPECT_LT(face_normal(nested->coarse, f).z(), 0.0) << f;  // the mirrored winding
  }
  // An affine field of the coarse positions, interpolated: the same field at the fine ones.
  const Eigen::Matrix3d a{{0.3, -1.2, 0.5}, {2.0, 0.1, -0.7}, {-0.4, 0.9, 1.1}};
  const Eigen::Vector3d b(0.01, -0.02, 0.03);
  const auto affine = [&](const TriangleMesh& mesh) {
    Eigen::VectorXd field(3 * mesh.vertex_count());
    for (int v = 0; v < mesh.vertex_count(); ++v) {
      field.segment<3>(3 * v) = a * mesh.vertices.row(v).transpose() + b;
    }
    return field;
  };
  const Eigen::VectorXd coarse = affine(nested->coarse);
  const Eigen::VectorXd prolonged = prolong(*nested, coarse);
  EXPECT_LT((prolonged - affine(shuffled)).cwiseAbs().maxCoeff(), 1e-15);
  // Where the grids share a vertex the interpolation is the coarse value itself, bit for bit.
  EXPECT_EQ(restrict_to_coarse(*nested, prolonged), coarse);
  for (std::size_t v = 0; v < nested->corners.size(); ++v) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(nested->weights[v][k], 0.0);
      EXPECT_LE(nested->weights[v][k], 1.0);
    }
  }
}

TEST(NestedGrid, NoneWhereTheMeshIsNoGridOfEvenCellsSplitAlike) {
  EXPECT_FALSE(coarsen_grid(grid(5, 4)).has_value());  // odd cells across
  EXPECT_FALSE(coarsen_grid(grid(4, 3)).has_value());
  EXPECT_FALSE(coarsen_grid(grid(1, 2)).has_value());
  // Alternating diagonals: a coarse diagonal is no union of fine ones.
  EXPECT_FALSE(coarsen_grid(grid(8, 8, TriangulationPattern::kAlternating)).has_value());
  EXPECT_FALSE(coarsen_grid(grid(8, 8, TriangulationPattern::kCross)).has_value());
  EXPECT_FALSE(coarsen_grid(*disk_sheet(0.1, 4)).has_value());
  TriangleMesh lifted = grid(4, 4);
  lifted.vertices(7, 2) = 1e-3;  // not planar
  EXPECT_FALSE(coarsen_grid(lifted).has_value());
  TriangleMesh uneven = grid(4, 4);
  for (int v = 0; v < uneven.vertex_count(); ++v) {
    if (uneven.vertices(v, 0) > 0.09) uneven.vertices(v, 0) += 0.001;  // one column moved
  }
  EXPECT_FALSE(coarsen_grid(uneven).has_value());
  // One cell's diagonal flipped: faces (0,1,w) and (1,w+1,w) of the first cell become the
  // rising pair.
  TriangleMesh flipped = grid(4, 4);
  const int w = 5;  // vertices per row
  bool changed = false;
  for (int f = 0; f + 1 < flipped.face_count() && !changed; ++f) {
    std::array<int, 3> corners{flipped.faces(f, 0), flipped.faces(f, 1), flipped.faces(f, 2)};
    std::sort(corners.begin(), corners.end());
    if (corners == std::array<int, 3>{0, 1, w}) {
      flipped.faces.row(f) << 0, 1, w + 1;
      for (int g = 0; g < flipped.face_count(); ++g) {
        std::array<int, 3> other{flipped.faces(g, 0), flipped.faces(g, 1), flipped.faces(g, 2)};
        std::sort(other.begin(), other.end());
        if (other == std::array<int, 3>{1, w, w + 1}) flipped.faces.row(g) << 0, w + 1, w;
      }
      changed = true;
    }
  }
  ASSERT_TRUE(changed);
  EXPECT_FALSE(coarsen_grid(flipped).has_value());
}

}  // namespace
}  // namespace modalfold
