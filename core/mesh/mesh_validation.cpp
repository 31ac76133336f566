#include "core/mesh/mesh_validation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "core/mesh/edge_incidence.h"
#include "core/mesh/face_orientation.h"
#include "core/mesh/mesh_topology.h"
#include "core/mesh/text_format.h"

namespace modalfold {
namespace {

using mesh_detail::short_number;

/// "4, 7, 9" — at most kMaxListed ids, then "... (N in all)", to keep messages one line.
std::string list_ids(const std::vector<int>& ids) {
  constexpr size_t kMaxListed = 10;
  std::string out;
  for (size_t k = 0; k < ids.size() && k < kMaxListed; ++k) {
    out += (k ? ", " : "") + std::to_string(ids[k]);
  }
  if (ids.size() > kMaxListed) out += ", ... (" + std::to_string(ids.size()) + " in all)";
  return out;
}

std::string face_name(const TriangleMesh& mesh, int f) {
  return "face " + std::to_string(f) + " (" + std::to_string(mesh.faces(f, 0)) + ", " +
         std::to_string(mesh.faces(f, 1)) + ", " + std::to_string(mesh.faces(f, 2)) + ")";
}

Status check_vertices(const TriangleMesh& mesh) {
  if (mesh.vertex_count() == 0) return invalid_argument("mesh has no vertices");
  if (mesh.face_count() == 0) return invalid_argument("mesh has no faces");
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    if (!mesh.vertices.row(v).allFinite()) {
      return invalid_argument("vertex " + std::to_string(v) + " has a non-finite coordinate");
    }
  }
  return Status::ok_status();
}

Status check_face_indices(const TriangleMesh& mesh) {
  for (int f = 0; f < mesh.face_count(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      if (v < 0 || v >= mesh.vertex_count()) {
        return invalid_argument(face_name(mesh, f) + " references vertex " + std::to_string(v) +
                                ", out of range (" + std::to_string(mesh.vertex_count()) +
                                " vertices)");
      }
    }
    if (mesh.faces(f, 0) == mesh.faces(f, 1) || mesh.faces(f, 1) == mesh.faces(f, 2) ||
        mesh.faces(f, 2) == mesh.faces(f, 0)) {
      return invalid_argument(face_name(mesh, f) + " has a repeated vertex");
    }
  }
  return Status::ok_status();
}

/// Largest and smallest mesh size (bounding-box diagonal, in the mesh's units) the elements
/// compute with: they form up to fourth powers of lengths (squared areas, squared edge
/// lengths in the hinge weights), which must stay well inside double's 1e±308.
constexpr double kRepresentableSize = 1e50;

Status check_mesh_size(const TriangleMesh& mesh) {
  const double size = mesh.bounding_box_diagonal();
  if (!(size >= 1.0 / kRepresentableSize && size <= kRepresentableSize)) {
    return invalid_argument(
        "its size (bounding-box diagonal) is " + short_number(size) + ", outside [" +
        short_number(1.0 / kRepresentableSize) + ", " + short_number(kRepresentableSize) +
        "] m, where lengths, areas and their squares stay representable (check the units or "
        "the scale)");
  }
  return Status::ok_status();
}

double face_area(const TriangleMesh& mesh, int f) {
  const Eigen::RowVector3d a = mesh.vertices.row(mesh.faces(f, 0));
  const Eigen::RowVector3d b = mesh.vertices.row(mesh.faces(f, 1));
  const Eigen::RowVector3d c = mesh.vertices.row(mesh.faces(f, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}

Status check_face_areas(const TriangleMesh& mesh, const MeshValidationOptions& options,
                        MeshReport& report) {
  std::vector<double> areas(mesh.face_count());
  double total = 0.0;
  for (int f = 0; f < mesh.face_count(); ++f) {
    areas[f] = face_area(mesh, f);
    total += areas[f];
  }
  const double mean = total / mesh.face_count();
  std::vector<int> small_faces;
  for (int f = 0; f < mesh.face_count(); ++f) {
    if (areas[f] <= options.min_relative_area * mean) {
      return invalid_argument(face_name(mesh, f) + " has near-zero area " + short_number(areas[f]) +
                              " (at most " + short_number(options.min_relative_area) +
                              " of the mean face area " + short_number(mean) + ")");
    }
    // Smallest altitude over longest edge: 2 A / L_max².
    double longest2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      longest2 = std::max(longest2, (mesh.vertices.row(mesh.faces(f, (k + 1) % 3)) -
                                     mesh.vertices.row(mesh.faces(f, k)))
                                        .squaredNorm());
    }
    const double aspect = 2.0 * areas[f] / longest2;
    if (aspect <= options.min_aspect_ratio) {
      return invalid_argument(face_name(mesh, f) + " is a sliver: its smallest altitude is " +
                              short_number(aspect) + " of its longest edge (more than " +
                              short_number(options.min_aspect_ratio) + " needed)");
    }
    if (areas[f] < options.warn_relative_area * mean) small_faces.push_back(f);
  }
  if (!small_faces.empty()) {
    report.warnings.push_back(std::to_string(small_faces.size()) + " faces are smaller than " +
                              short_number(options.warn_relative_area) +
                              " of the mean face area: " + list_ids(small_faces));
  }
  return Status::ok_status();
}

Status check_duplicate_faces(const TriangleMesh& mesh) {
  std::vector<std::pair<std::array<int, 3>, int>> sorted(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    std::array<int, 3> key = {mesh.faces(f, 0), mesh.faces(f, 1), mesh.faces(f, 2)};
    std::sort(key.begin(), key.end());
    sorted[f] = {key, f};
  }
  std::sort(sorted.begin(), sorted.end());
  for (size_t k = 1; k < sorted.size(); ++k) {
    if (sorted[k].first != sorted[k - 1].first) continue;
    const auto& v = sorted[k].first;
    return invalid_argument("faces " + std::to_string(sorted[k - 1].second) + " and " +
                            std::to_string(sorted[k].second) + " are duplicates (vertices " +
                            list_ids({v[0], v[1], v[2]}) + ")");
  }
  return Status::ok_status();
}

Status check_manifold_edges(const mesh_detail::EdgeIncidence& incidence) {
  for (int e = 0; e < incidence.edge_count(); ++e) {
    if (incidence.multiplicity(e) <= 2) continue;
    std::vector<int> faces;
    for (int k = 0; k < incidence.multiplicity(e); ++k) {
      faces.push_back(incidence.half_edge(e, k).face);
    }
    const auto& h = incidence.half_edge(e, 0);
    return invalid_argument("non-manifold edge (" + std::to_string(h.lo) + ", " +
                            std::to_string(h.hi) + ") is shared by " +
                            std::to_string(faces.size()) + " faces: " + list_ids(faces));
  }
  return Status::ok_status();
}

void warn_unreferenced_vertices(const TriangleMesh& mesh, MeshReport& report) {
  const std::vector<char> used = vertices_used_by(mesh.faces, mesh.vertex_count());
  std::vector<int> unused;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    if (!used[v]) unused.push_back(v);
  }
  if (unused.empty()) return;
  report.warnings.push_back(
      std::to_string(unused.size()) +
      " vertices are used by no face (they stay where they are and take no part in contact): " +
      list_ids(unused));
}

void count_topology(const TriangleMesh& mesh, MeshReport& report) {
  const MeshTopology topology = build_topology(mesh);
  report.vertex_count = mesh.vertex_count();
  report.face_count = mesh.face_count();
  report.edge_count = static_cast<int>(topology.edges.size());
  report.interior_edge_count = static_cast<int>(topology.hinges.size());
  report.boundary_edge_count = static_cast<int>(topology.boundary_edges.size());
  report.component_count = topology.component_count;
  report.boundary_loop_count = static_cast<int>(topology.boundary_loops.size());
}

}  // namespace

StatusOr<MeshReport> validate_mesh(TriangleMesh& mesh, const MeshValidationOptions& options) {
  MeshReport report;
  MODALFOLD_RETURN_IF_ERROR(check_vertices(mesh));
  MODALFOLD_RETURN_IF_ERROR(check_face_indices(mesh));
  MODALFOLD_RETURN_IF_ERROR(check_mesh_size(mesh));
  MODALFOLD_RETURN_IF_ERROR(check_face_areas(mesh, options, report));
  MODALFOLD_RETURN_IF_ERROR(check_duplicate_faces(mesh));
  const mesh_detail::EdgeIncidence incidence = mesh_detail::build_edge_incidence(mesh.faces);
  MODALFOLD_RETURN_IF_ERROR(check_manifold_edges(incidence));
  StatusOr<int> reoriented = mesh_detail::orient_faces(incidence, mesh.faces);
  if (!reoriented.ok()) return reoriented.status();
  report.reoriented_face_count = *reoriented;
  if (*reoriented > 0)
    report.warnings.push_back("reoriented " + std::to_string(*reoriented) + " faces");
  warn_unreferenced_vertices(mesh, report);
  count_topology(mesh, report);
  return report;
}

}  // namespace modalfold
