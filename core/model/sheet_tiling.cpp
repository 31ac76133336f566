#include "core/model/sheet_tiling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace modalfold {

TriangleMesh tile_periodic(const TriangleMesh& cell, const Eigen::VectorXd& x,
                           const PeriodicBoundary& periodic, int m, int n) {
  const VertexMatrix positions = unflatten(x);
  TriangleMesh out;
  const int v = cell.vertex_count(), f = cell.face_count();
  out.vertices.resize(static_cast<Eigen::Index>(v) * m * n, 3);
  out.faces.resize(static_cast<Eigen::Index>(f) * m * n, 3);
  int copy = 0;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j, ++copy) {
      const Eigen::RowVector3d shift =
          (i * periodic.lattice_vector_0 + j * periodic.lattice_vector_1).transpose();
      out.vertices.middleRows(copy * v, v) = positions.rowwise() + shift;
      out.faces.middleRows(copy * f, f) = cell.faces.array() + copy * v;
    }
  }
  return out;
}

TriangleMesh mirror_whole(const TriangleMesh& part, const Eigen::VectorXd& x,
                          const std::vector<MirrorPlane>& planes) {
  TriangleMesh whole;
  whole.vertices = unflatten(x);
  whole.faces = part.faces;
  for (const MirrorPlane& plane : planes) {
    const Eigen::Vector3d normal = plane.normal.normalized();
    const Eigen::Matrix3d reflection =
        Eigen::Matrix3d::Identity() - 2.0 * normal * normal.transpose();
    const Eigen::RowVector3d offset = (2.0 * normal.dot(plane.point) * normal).transpose();
    const int v = whole.vertex_count(), f = whole.face_count();
    VertexMatrix vertices(2 * v, 3);
    FaceMatrix faces(2 * f, 3);
    vertices.topRows(v) = whole.vertices;
    vertices.bottomRows(v) = (whole.vertices * reflection.transpose()).rowwise() + offset;
    faces.topRows(f) = whole.faces;
    for (int k = 0; k < f; ++k)
      faces.row(f + k) << whole.faces(k, 0) + v, whole.faces(k, 2) + v, whole.faces(k, 1) + v;
    whole.vertices = vertices;
    whole.faces = faces;
  }
  return whole;
}

std::vector<int> weld_map(const TriangleMesh& mesh, double tolerance) {
  const int n = mesh.vertex_count();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return mesh.vertices(a, 0) < mesh.vertices(b, 0); });
  std::vector<int> target(n, -1);
  for (int i = 0; i < n; ++i) {
    const int a = order[i];
    if (target[a] >= 0) continue;
    target[a] = a;
    for (int j = i + 1; j < n && mesh.vertices(order[j], 0) - mesh.vertices(a, 0) <= tolerance;
         ++j) {
      const int b = order[j];
      if (target[b] < 0 && (mesh.vertices.row(b) - mesh.vertices.row(a)).norm() <= tolerance)
        target[b] = a;
    }
  }
  std::vector<int> index(n, -1);
  int kept = 0;
  for (int v = 0; v < n; ++v) {
    if (target[v] == v) index[v] = kept++;
  }
  std::vector<int> map(n);
  for (int v = 0; v < n; ++v) map[v] = index[target[v]];
  return map;
}

TriangleMesh welded(const TriangleMesh& mesh, const std::vector<int>& map) {
  const int kept = map.empty() ? 0 : *std::max_element(map.begin(), map.end()) + 1;
  TriangleMesh out;
  out.vertices.resize(kept, 3);
  std::vector<bool> placed(kept, false);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    if (!placed[map[v]]) {
      out.vertices.row(map[v]) = mesh.vertices.row(v);
      placed[map[v]] = true;
    }
  }
  out.faces.resize(mesh.face_count(), 3);
  for (int f = 0; f < mesh.face_count(); ++f) {
    for (int k = 0; k < 3; ++k) out.faces(f, k) = map[mesh.faces(f, k)];
  }
  return out;
}

TriangleMesh weld_vertices(const TriangleMesh& mesh, double tolerance) {
  return welded(mesh, weld_map(mesh, tolerance));
}

Eigen::VectorXd onto_mirror_planes(const Eigen::VectorXd& x, const Eigen::VectorXd& reference,
                                   const std::vector<MirrorPlane>& planes) {
  Eigen::VectorXd out = x;
  const Eigen::Index n = x.size() / 3;
  for (const MirrorPlane& plane : planes) {
    const Eigen::Vector3d normal = plane.normal.normalized();
    Eigen::Index nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index v = 0; v < n; ++v) {
      const double d = std::abs(normal.dot(reference.segment<3>(3 * v) - plane.point));
      if (d < best) best = d, nearest = v;
    }
    const Eigen::Vector3d shift = normal.dot(out.segment<3>(3 * nearest) - plane.point) * normal;
    for (Eigen::Index v = 0; v < n; ++v) out.segment<3>(3 * v) -= shift;
  }
  return out;
}

}  // namespace modalfold
