#include "core/model/boundary_setup.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <string>

namespace modalfold {
namespace {

/// Positional tolerance for matching periodic partners and finding on-plane vertices,
/// relative to the mean edge length: far below any edge, far above coordinate round-off.
constexpr double kRelativeMatchTolerance = 1e-6;
/// A mirror normal counts as a coordinate axis when its largest component is this close to 1.
constexpr double kAxisTolerance = 1e-9;
constexpr int kMaxMirrorPlanes = 4;
/// Unmatched vertices listed in an error message before "...".
constexpr int kListedVertices = 10;
constexpr double kWholeShare = 1.0;
constexpr double kMirrorShare = 0.5;

struct BoundaryEdge {
  int a, b;  ///< directed counter-clockwise in `face`
  int flap;  ///< the face's third vertex
  int face;
  int corner;  ///< corner of `face` opposite the edge
};

std::vector<BoundaryEdge> boundary_edges(const TriangleMesh& mesh, const MeshTopology& topology) {
  std::vector<BoundaryEdge> edges;
  for (int e : topology.boundary_edges) {
    const int f =
        topology.edge_faces[e][0] >= 0 ? topology.edge_faces[e][0] : topology.edge_faces[e][1];
    for (int i = 0; i < 3; ++i) {
      if (topology.face_edges[f][i] == e) {
        edges.push_back(
            {mesh.faces(f, (i + 1) % 3), mesh.faces(f, (i + 2) % 3), mesh.faces(f, i), f, i});
      }
    }
  }
  return edges;
}

Eigen::Vector3d position(const TriangleMesh& mesh, int v) {
  return mesh.vertices.row(v).transpose();
}

int find_root(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

int add_image(std::vector<VertexImage>& images, const Eigen::Matrix3d& linear,
              const Eigen::Vector3d& offset,
              const std::optional<std::array<int, 2>>& lattice_offset = std::nullopt) {
  for (size_t i = 1; i < images.size(); ++i) {
    if ((images[i].linear - linear).norm() == 0.0 &&
        (images[i].offset - offset).norm() <= 1e-15 * (1.0 + offset.norm())) {
      return static_cast<int>(i);
    }
  }
  VertexImage image{linear, offset, linear.isIdentity(0.0)};
  if (lattice_offset) {
    image.follows_lattice = true;
    image.lattice_offset = *lattice_offset;
  }
  images.push_back(image);
  return static_cast<int>(images.size() - 1);
}

/// The integer lattice offset (i, j) of a translation d ≈ i L0 + j L1 (least squares, rounded).
std::array<int, 2> lattice_offset_of(const Eigen::Vector3d& d, const Eigen::Vector3d& L0,
                                     const Eigen::Vector3d& L1) {
  Eigen::Matrix<double, 3, 2> basis;
  basis << L0, L1;
  const Eigen::Vector2d c = (basis.transpose() * basis).ldlt().solve(basis.transpose() * d);
  return {static_cast<int>(std::lround(c[0])), static_cast<int>(std::lround(c[1]))};
}

/// The free lattice's reading (two partner pairs with independent offsets) and gauge basis;
/// none when the partners' offsets do not span the lattice.
std::optional<FreeLattice> make_free_lattice(const Eigen::Vector3d& L0, const Eigen::Vector3d& L1,
                                             const std::vector<int>& root,
                                             const std::vector<std::array<int, 2>>& offset) {
  FreeLattice lattice;
  int found = 0;
  for (int v = 0; v < static_cast<int>(root.size()) && found < 2; ++v) {
    if (offset[v] == std::array<int, 2>{0, 0}) continue;
    if (found == 1) {
      const std::array<int, 2>& first = offset[lattice.partner[0]];
      if (first[0] * offset[v][1] - first[1] * offset[v][0] == 0) continue;
    }
    lattice.representative[found] = root[v];
    lattice.partner[found] = v;
    ++found;
  }
  if (found < 2) return std::nullopt;
  Eigen::Matrix2d columns;  // columns: the two pairs' offsets
  columns << offset[lattice.partner[0]][0], offset[lattice.partner[1]][0],
      offset[lattice.partner[0]][1], offset[lattice.partner[1]][1];
  lattice.reading = columns.inverse();
  lattice.basis[0] = L0.normalized();
  lattice.basis[1] = (L1 - L1.dot(lattice.basis[0]) * lattice.basis[0]).normalized();
  return lattice;
}

std::string vector_text(const Eigen::Vector3d& v) {
  return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) +
         ")";
}

Status check_lattice(const PeriodicBoundary& periodic) {
  const Eigen::Vector3d L0 = periodic.lattice_vector_0, L1 = periodic.lattice_vector_1;
  if (!L0.allFinite() || !L1.allFinite() || L0.norm() == 0.0 || L1.norm() == 0.0) {
    return invalid_argument("boundary.periodic: lattice vectors must be finite and non-zero, got " +
                            vector_text(L0) + " and " + vector_text(L1));
  }
  if (L0.cross(L1).norm() <= 1e-9 * L0.norm() * L1.norm()) {
    return invalid_argument("boundary.periodic: lattice vectors are parallel: " + vector_text(L0) +
                            " and " + vector_text(L1));
  }
  if (!(std::isfinite(periodic.tolerance) && periodic.tolerance >= 0.0)) {
    return invalid_argument("boundary.periodic.tolerance: must be >= 0, got " +
                            std::to_string(periodic.tolerance));
  }
  return {};
}

/// The vertices of the boundary edges, sorted, each once.
std::vector<int> boundary_vertices(const std::vector<BoundaryEdge>& edges) {
  std::vector<int> boundary;
  for (const auto& e : edges) {
    boundary.push_back(e.a);
    boundary.push_back(e.b);
  }
  std::sort(boundary.begin(), boundary.end());
  boundary.erase(std::unique(boundary.begin(), boundary.end()), boundary.end());
  return boundary;
}

/// Per vertex, the lowest vertex it is identified with by lattice translations (itself
/// inside the cell); an error listing the boundary vertices without a partner.
StatusOr<std::vector<int>> periodic_roots(const TriangleMesh& mesh,
                                          const PeriodicBoundary& periodic,
                                          const std::vector<int>& boundary, double tolerance) {
  const Eigen::Vector3d L0 = periodic.lattice_vector_0, L1 = periodic.lattice_vector_1;
  const int n = mesh.vertex_count();
  const Eigen::Vector3d translations[] = {L0, L1, L0 + L1, L0 - L1};
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<bool> matched(n, false);
  for (size_t i = 0; i < boundary.size(); ++i) {
    for (size_t j = i + 1; j < boundary.size(); ++j) {
      const Eigen::Vector3d d = position(mesh, boundary[j]) - position(mesh, boundary[i]);
      for (const auto& t : translations) {
        if ((d - t).norm() <= tolerance || (d + t).norm() <= tolerance) {
          matched[boundary[i]] = matched[boundary[j]] = true;
          const int ri = find_root(parent, boundary[i]), rj = find_root(parent, boundary[j]);
          parent[std::max(ri, rj)] = std::min(ri, rj);
        }
      }
    }
  }
  std::vector<int> unmatched;
  for (int v : boundary) {
    if (!matched[v]) unmatched.push_back(v);
  }
  if (!unmatched.empty()) {
    std::string list;
    for (size_t k = 0; k < unmatched.size() && k < kListedVertices; ++k)
      list += (k ? ", " : "") + std::to_string(unmatched[k]);
    if (unmatched.size() > kListedVertices) list += ", ...";
    return invalid_argument("boundary.periodic: " + std::to_string(unmatched.size()) +
                            " boundary vertices have no partner under the lattice vectors (" +
                            list + ")");
  }
  std::vector<int> root(n);
  for (int v = 0; v < n; ++v) root[v] = find_root(parent, v);
  return root;
}

/// Pairs boundary edges across the seams: edge a→b of one face meets the translated copy of
/// p→q of another face with p ~ b and q ~ a (opposite direction, as in any consistently
/// oriented tiling). Each pair's flaps see each other's translated image, and one hinge per
/// pair joins them; an error names an edge without a partner.
Status pair_seam_edges(const TriangleMesh& mesh, const PeriodicBoundary& periodic,
                       const std::vector<BoundaryEdge>& edges, const std::vector<int>& root,
                       double tolerance, BoundarySetup& out) {
  const Eigen::Vector3d L0 = periodic.lattice_vector_0, L1 = periodic.lattice_vector_1;
  const int n = mesh.vertex_count();
  std::vector<bool> paired(edges.size(), false);
  for (size_t i = 0; i < edges.size(); ++i) {
    for (size_t j = 0; j < edges.size(); ++j) {
      if (i == j) continue;
      const BoundaryEdge& e = edges[i];
      const BoundaryEdge& o = edges[j];
      if (root[o.a] != root[e.b] || root[o.b] != root[e.a]) continue;
      const Eigen::Vector3d shift = position(mesh, e.b) - position(mesh, o.a);
      if ((position(mesh, e.a) - position(mesh, o.b) - shift).norm() > tolerance ||
          shift.norm() <= tolerance)
        continue;
      paired[i] = true;
      const int image = add_image(
          out.images, Eigen::Matrix3d::Identity(), shift,
          periodic.free_lattice ? std::optional(lattice_offset_of(shift, L0, L1)) : std::nullopt);
      out.face_flaps[e.face][e.corner] = o.flap + n * image;
      if (i < j) {
        out.extra_hinges.push_back({e.a, e.b, e.flap, o.flap + n * image});
        out.extra_hinge_shares.push_back(kWholeShare);
      }
    }
  }
  for (size_t i = 0; i < edges.size(); ++i) {
    if (!paired[i]) {
      return invalid_argument(
          "boundary.periodic: boundary edge (" + std::to_string(edges[i].a) + ", " +
          std::to_string(edges[i].b) +
          ") has no partner edge (the opposite boundaries are not discretised alike)");
    }
  }
  return {};
}

Status setup_periodic(const TriangleMesh& mesh, const PeriodicBoundary& periodic,
                      double mean_edge_length, const std::vector<BoundaryEdge>& edges,
                      BoundarySetup& out) {
  MODALFOLD_RETURN_IF_ERROR(check_lattice(periodic));
  const double tolerance =
      periodic.tolerance > 0.0 ? periodic.tolerance : kRelativeMatchTolerance * mean_edge_length;
  const StatusOr<std::vector<int>> roots =
      periodic_roots(mesh, periodic, boundary_vertices(edges), tolerance);
  if (!roots.ok()) return roots.status();
  const std::vector<int>& root = *roots;
  const Eigen::Vector3d L0 = periodic.lattice_vector_0, L1 = periodic.lattice_vector_1;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    for (int a = 0; a < 3; ++a) out.representative[3 * v + a] = 3 * root[v] + a;
    out.lattice_offset[v] = lattice_offset_of(position(mesh, v) - position(mesh, root[v]), L0, L1);
  }
  if (periodic.free_lattice) {
    out.free_lattice = make_free_lattice(L0, L1, root, out.lattice_offset);
    if (!out.free_lattice) {
      return invalid_argument(
          "boundary.periodic.free_lattice: the partners do not span both lattice vectors");
    }
  }
  return pair_seam_edges(mesh, periodic, edges, root, tolerance, out);
}

Status setup_mirror(const TriangleMesh& mesh, const MirrorPlane& plane, int index,
                    double mean_edge_length, const std::vector<BoundaryEdge>& edges,
                    BoundarySetup& out) {
  const std::string field = "boundary.mirror_planes[" + std::to_string(index) + "]";
  if (!plane.point.allFinite() || !plane.normal.allFinite() || plane.normal.norm() == 0.0) {
    return invalid_argument(field + ": point and normal must be finite and the normal non-zero");
  }
  const Eigen::Vector3d normal = plane.normal.normalized();
  int axis;
  if (normal.cwiseAbs().maxCoeff(&axis) < 1.0 - kAxisTolerance) {
    return invalid_argument(
        field +
        ".normal: must be a coordinate axis (vertices on the plane slide in it by "
        "holding one Cartesian DOF), got " +
        vector_text(plane.normal));
  }
  const double tolerance = kRelativeMatchTolerance * mean_edge_length;
  const int n = mesh.vertex_count();
  Eigen::VectorXd distance(n);
  for (int v = 0; v < n; ++v) distance[v] = normal.dot(position(mesh, v) - plane.point);
  for (int f = 0; f < mesh.face_count(); ++f) {
    double lo = 0.0, hi = 0.0;
    for (int k = 0; k < 3; ++k) {
      lo = std::min(lo, distance[mesh.faces(f, k)]);
      hi = std::max(hi, distance[mesh.faces(f, k)]);
    }
    if (lo < -tolerance && hi > tolerance)
      return invalid_argument(field + ": the plane cuts face " + std::to_string(f));
  }
  if (distance.minCoeff() < -tolerance && distance.maxCoeff() > tolerance) {
    return invalid_argument(
        field + ": the sheet lies on both sides of the plane (it must be one part of the whole)");
  }
  int on_plane = 0;
  for (int v = 0; v < n; ++v) {
    if (std::abs(distance[v]) <= tolerance) {
      out.fixed_dofs.push_back(3 * v + axis);
      ++on_plane;
    }
  }
  if (on_plane == 0) return invalid_argument(field + ": no vertex lies on the plane");
  const Eigen::Matrix3d reflection =
      Eigen::Matrix3d::Identity() - 2.0 * normal * normal.transpose();
  const int image = add_image(out.images, reflection, 2.0 * normal.dot(plane.point) * normal);
  for (const auto& e : edges) {
    if (std::abs(distance[e.a]) <= tolerance && std::abs(distance[e.b]) <= tolerance) {
      out.extra_hinges.push_back({e.a, e.b, e.flap, e.flap + n * image});
      out.extra_hinge_shares.push_back(kMirrorShare);
      out.face_flaps[e.face][e.corner] = e.flap + n * image;
    }
  }
  return {};
}

/// The reflection across the plane through edge a→b that holds the normal of its face (a, b,
/// flap) at rest: the clamp's mirror (see boundary_setup.h).
std::pair<Eigen::Matrix3d, Eigen::Vector3d> clamp_reflection(const TriangleMesh& mesh,
                                                             const BoundaryEdge& e) {
  const Eigen::Vector3d a = position(mesh, e.a), along = position(mesh, e.b) - a;
  const Eigen::Vector3d normal = along.cross(position(mesh, e.flap) - a);
  const Eigen::Vector3d across = along.cross(normal).normalized();
  return {Eigen::Matrix3d::Identity() - 2.0 * across * across.transpose(),
          2.0 * across.dot(a) * across};
}

Status setup_clamp(const TriangleMesh& mesh, const MeshTopology& topology, const ClampedEdge& clamp,
                   int index, const std::vector<BoundaryEdge>& edges, BoundarySetup& out) {
  // The scene has one clamped edge (boundary.clamped_edge_from/to); further ones are numbered.
  const std::string field = "boundary.clamped_edge_from/to" +
                            (index > 0 ? " (clamp " + std::to_string(index) + ")" : std::string());
  const int n = mesh.vertex_count();
  std::vector<bool> on_edge(n, false);
  for (int v : clamp.vertices) {
    if (v < 0 || v >= n) {
      return invalid_argument(field + ": vertex " + std::to_string(v) + " out of range (" +
                              std::to_string(n) + " vertices)");
    }
    on_edge[v] = true;
    for (int a = 0; a < 3; ++a) out.fixed_dofs.push_back(3 * v + a);
  }
  for (size_t k = 0; k < topology.edges.size(); ++k) {
    const auto& edge = topology.edges[k];
    if (on_edge[edge[0]] && on_edge[edge[1]] && topology.edge_faces[k][0] >= 0 &&
        topology.edge_faces[k][1] >= 0) {
      return invalid_argument(
          field + ": edge (" + std::to_string(edge[0]) + ", " + std::to_string(edge[1]) +
          ") has faces on both sides; a clamp holds a boundary edge of the sheet");
    }
  }
  // Reflections of a straight edge on a flat sheet agree up to round-off: one image for them.
  constexpr double kSameReflection = 1e-12;
  std::vector<std::pair<Eigen::Matrix3d, Eigen::Vector3d>> reflections;
  std::vector<int> reflection_images;
  int held = 0;
  for (const auto& e : edges) {
    if (!on_edge[e.a] || !on_edge[e.b]) continue;
    if (out.face_flaps[e.face][e.corner] >= 0) {
      return invalid_argument(field + ": edge (" + std::to_string(e.a) + ", " +
                              std::to_string(e.b) + ") lies on a periodic seam or a mirror plane");
    }
    const auto reflection = clamp_reflection(mesh, e);
    int image = -1;
    for (size_t r = 0; r < reflections.size() && image < 0; ++r) {
      const double scale = 1.0 + reflection.second.norm();
      if ((reflections[r].first - reflection.first).norm() <= kSameReflection &&
          (reflections[r].second - reflection.second).norm() <= kSameReflection * scale) {
        image = reflection_images[r];
      }
    }
    if (image < 0) {
      image = add_image(out.images, reflection.first, reflection.second);
      reflections.push_back(reflection);
      reflection_images.push_back(image);
    }
    out.extra_hinges.push_back({e.a, e.b, e.flap, e.flap + n * image});
    out.extra_hinge_shares.push_back(kMirrorShare);
    out.face_flaps[e.face][e.corner] = e.flap + n * image;
    ++held;
  }
  if (held == 0) {
    return invalid_argument(
        field + ": no boundary edge of the sheet joins two of its " +
        std::to_string(clamp.vertices.size()) +
        " vertices (a clamp holds the rotation about an edge; pins hold points)");
  }
  return {};
}

/// A free lattice moves every seam vertex with it: a mirror plane or a pin there would fight it.
Status check_free_lattice(const BoundaryConditions& boundary, const BoundarySetup& out) {
  if (!boundary.mirror_planes.empty()) {
    return invalid_argument(
        "boundary.periodic.free_lattice: not supported with mirror_planes (a mirror plane "
        "holds the lattice)");
  }
  std::vector<int> class_size(out.lattice_offset.size(), 0);
  for (size_t v = 0; v < out.lattice_offset.size(); ++v)
    ++class_size[out.representative[3 * v] / 3];
  std::vector<int> held;
  for (const VertexPin& pin : boundary.pins) held.push_back(pin.vertex);
  for (const ClampedEdge& clamp : boundary.clamped_edges)
    held.insert(held.end(), clamp.vertices.begin(), clamp.vertices.end());
  for (const int v : held) {
    if (class_size[out.representative[3 * v] / 3] > 1) {
      return invalid_argument(
          "boundary.periodic.free_lattice: pinned vertex " + std::to_string(v) +
          " lies on the periodic seam, which moves with the lattice; pin interior "
          "vertices only");
    }
  }
  return {};
}

}  // namespace

StatusOr<BoundarySetup> setup_boundary(const TriangleMesh& mesh, const MeshTopology& topology,
                                       const BoundaryConditions& boundary,
                                       double mean_edge_length) {
  BoundarySetup out;
  const int n = mesh.vertex_count();
  out.representative.resize(3 * static_cast<size_t>(n));
  std::iota(out.representative.begin(), out.representative.end(), 0);
  out.lattice_offset.assign(n, {0, 0});
  out.face_flaps = topology.face_flaps;
  for (size_t i = 0; i < boundary.pins.size(); ++i) {
    const VertexPin& pin = boundary.pins[i];
    if (pin.vertex < 0 || pin.vertex >= n) {
      return invalid_argument("boundary.pins[" + std::to_string(i) +
                              "].vertex: " + std::to_string(pin.vertex) + " out of range (" +
                              std::to_string(n) + " vertices)");
    }
    if (!pin.axis[0] && !pin.axis[1] && !pin.axis[2]) {
      return invalid_argument("boundary.pins[" + std::to_string(i) + "].axes: no axis selected");
    }
    for (int a = 0; a < 3; ++a) {
      if (pin.axis[a]) out.fixed_dofs.push_back(3 * pin.vertex + a);
    }
  }
  // A vertex no face uses carries no stiffness and no mass: it would be a free null mode of
  // the stiffness (and a zero of the mass). It is not part of the sheet, so it stays put.
  const std::vector<char> used = vertices_used_by(mesh.faces, n);
  for (int v = 0; v < n; ++v) {
    if (used[static_cast<size_t>(v)]) continue;
    for (int a = 0; a < 3; ++a) out.fixed_dofs.push_back(3 * v + a);
  }
  if (boundary.mirror_planes.size() > kMaxMirrorPlanes) {
    return invalid_argument("boundary.mirror_planes: at most 4 planes, got " +
                            std::to_string(boundary.mirror_planes.size()));
  }
  const std::vector<BoundaryEdge> edges = boundary_edges(mesh, topology);
  if (boundary.periodic) {
    MODALFOLD_RETURN_IF_ERROR(
        setup_periodic(mesh, *boundary.periodic, mean_edge_length, edges, out));
    if (out.free_lattice) MODALFOLD_RETURN_IF_ERROR(check_free_lattice(boundary, out));
  }
  for (size_t k = 0; k < boundary.mirror_planes.size(); ++k) {
    MODALFOLD_RETURN_IF_ERROR(setup_mirror(mesh, boundary.mirror_planes[k], static_cast<int>(k),
                                           mean_edge_length, edges, out));
  }
  // After the seams and planes: a clamp's edge must not be one of theirs.
  for (size_t k = 0; k < boundary.clamped_edges.size(); ++k) {
    MODALFOLD_RETURN_IF_ERROR(
        setup_clamp(mesh, topology, boundary.clamped_edges[k], static_cast<int>(k), edges, out));
  }
  std::sort(out.fixed_dofs.begin(), out.fixed_dofs.end());
  out.fixed_dofs.erase(std::unique(out.fixed_dofs.begin(), out.fixed_dofs.end()),
                       out.fixed_dofs.end());
  return out;
}

}  // namespace modalfold
