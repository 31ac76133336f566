#pragma once
/// The triangle mesh every part of modalfold shares: #V by 3 positions (metres) and
/// #F by 3 vertex indices, counter-clockwise seen from the side the normal points to.
/// Row-major so that `vertices` can be viewed as one flat vector [x0 y0 z0 x1 ...].

#include <Eigen/Core>
#include <vector>

namespace modalfold {

using VertexMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using FaceMatrix = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Per vertex (of `vertex_count`): 1 if some face uses it.
inline std::vector<char> vertices_used_by(const FaceMatrix& faces, int vertex_count) {
  std::vector<char> used(static_cast<size_t>(vertex_count), 0);
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) used[static_cast<size_t>(faces(f, k))] = 1;
  return used;
}

struct TriangleMesh {
  VertexMatrix vertices;  ///< #V by 3
  FaceMatrix faces;       ///< #F by 3, 0-based

  int vertex_count() const { return static_cast<int>(vertices.rows()); }
  int face_count() const { return static_cast<int>(faces.rows()); }
  /// Centre and diagonal length of the axis-aligned bounding box (the mesh's size; computed
  /// without overflow for coordinates up to double's range). Needs a vertex.
  Eigen::Vector3d bounding_box_centre() const {
    return 0.5 * (vertices.colwise().minCoeff() + vertices.colwise().maxCoeff()).transpose();
  }
  double bounding_box_diagonal() const {
    return (vertices.colwise().maxCoeff() - vertices.colwise().minCoeff()).stableNorm();
  }
};

/// Flat view [x0 y0 z0 x1 ...] of a row-major #V by 3 matrix.
inline Eigen::Map<const Eigen::VectorXd> flatten(const VertexMatrix& v) {
  return {v.data(), v.size()};
}
inline VertexMatrix unflatten(const Eigen::VectorXd& x) {
  return Eigen::Map<const VertexMatrix>(x.data(), x.size() / 3, 3);
}

}  // namespace modalfold
