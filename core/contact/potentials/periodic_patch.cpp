#include "core/contact/potentials/periodic_patch.h"

#include <iterator>
#include <map>
#include <tuple>
#include <utility>

#include "core/mesh/mesh_topology.h"

namespace modalfold {
namespace {

/// The cell first, then its 8 neighbours.
constexpr LatticeCopy kCopies[] = {{0, 0}, {-1, -1}, {0, -1}, {1, -1}, {-1, 0},
                                   {1, 0}, {-1, 1},  {0, 1},  {1, 1}};
static_assert(std::size(kCopies) == kPeriodicPatchCopies);

LatticeCopy plus(const LatticeCopy& a, const LatticeCopy& b) { return {a[0] + b[0], a[1] + b[1]}; }
LatticeCopy minus(const LatticeCopy& a, const LatticeCopy& b) { return {a[0] - b[0], a[1] - b[1]}; }

/// The upper half-lattice: exactly one of d and −d for every d ≠ 0.
bool upper(const LatticeCopy& d) { return d[1] > 0 || (d[1] == 0 && d[0] > 0); }

/// A point of the tiling: a representative vertex at a lattice position.
using TilingVertex = std::pair<int, LatticeCopy>;

/// An edge's class under translation (endpoints in (representative, position) order: the
/// first's representative, the second's, the second's position relative to the first) and
/// the first endpoint's position.
std::pair<std::tuple<int, int, LatticeCopy>, LatticeCopy> edge_class(TilingVertex a,
                                                                     TilingVertex b) {
  if (b < a) std::swap(a, b);
  return {{a.first, b.first, minus(b.second, a.second)}, a.second};
}

}  // namespace

PeriodicPairSelection::PeriodicPairSelection(int central_faces, std::vector<LatticeCopy> edge_owner)
    : central_faces_(central_faces), edge_owner_(std::move(edge_owner)) {}

bool PeriodicPairSelection::selects(const EdgeEdgeCandidate& pair) const {
  const LatticeCopy& a = edge_owner_[static_cast<size_t>(pair.edge0)];
  const LatticeCopy& b = edge_owner_[static_cast<size_t>(pair.edge1)];
  constexpr LatticeCopy kCell = {0, 0};
  return (a == kCell && (b == kCell || upper(b))) || (b == kCell && upper(a));
}

ContactCandidates PeriodicPairSelection::select(const ContactCandidates& candidates) const {
  ContactCandidates out;
  for (const auto& pair : candidates.point_triangle) {
    if (selects(pair)) out.point_triangle.push_back(pair);
  }
  for (const auto& pair : candidates.edge_edge) {
    if (selects(pair)) out.edge_edge.push_back(pair);
  }
  return out;
}

PeriodicPatch make_periodic_patch(const FaceMatrix& faces, const Eigen::VectorXd& rest,
                                  const std::vector<int>& representative,
                                  const std::vector<std::array<int, 2>>& lattice_offset,
                                  const LatticeVectors& rest_lattice) {
  const int n = static_cast<int>(representative.size());
  PeriodicPatch patch;
  std::map<TilingVertex, int> index;
  std::vector<int> cell_to_patch(static_cast<size_t>(n) * std::size(kCopies));
  for (size_t c = 0; c < std::size(kCopies); ++c) {
    for (int v = 0; v < n; ++v) {
      const TilingVertex key{representative[v], plus(lattice_offset[v], kCopies[c])};
      const auto [it, added] = index.emplace(key, static_cast<int>(patch.source.size()));
      if (added) {
        patch.source.push_back(v);
        patch.copy.push_back(kCopies[c]);
      }
      cell_to_patch[c * n + v] = it->second;
    }
  }
  const int patch_vertices = static_cast<int>(patch.source.size());
  TriangleMesh mesh;
  mesh.vertices.resize(patch_vertices, 3);
  patch.rest_positions.resize(3 * patch_vertices);
  for (int p = 0; p < patch_vertices; ++p) {
    const LatticeCopy& c = patch.copy[p];
    const Eigen::Vector3d x =
        rest.segment<3>(3 * patch.source[p]) + c[0] * rest_lattice[0] + c[1] * rest_lattice[1];
    patch.rest_positions.segment<3>(3 * p) = x;
    mesh.vertices.row(p) = x.transpose();
  }
  const Eigen::Index f = faces.rows();
  mesh.faces.resize(f * static_cast<Eigen::Index>(std::size(kCopies)), 3);
  for (size_t c = 0; c < std::size(kCopies); ++c) {
    for (Eigen::Index k = 0; k < f; ++k) {
      for (int corner = 0; corner < 3; ++corner) {
        mesh.faces(static_cast<Eigen::Index>(c) * f + k, corner) =
            cell_to_patch[c * n + faces(k, corner)];
      }
    }
  }
  const MeshTopology topology = build_topology(mesh);
  // Where the lowest-numbered cell edge of each class sits in the cell: its first endpoint's
  // position. The cell's edges are the patch's first copy's; sorted, so the first seen is lowest.
  const MeshTopology cell_topology = [&] {
    TriangleMesh cell;
    cell.vertices = mesh.vertices.topRows(n);
    cell.faces = faces;
    return build_topology(cell);
  }();
  auto tiling_vertex = [&](int p) {
    return TilingVertex{representative[patch.source[p]],
                        plus(lattice_offset[patch.source[p]], patch.copy[p])};
  };
  std::map<std::tuple<int, int, LatticeCopy>, LatticeCopy> class_anchor;
  for (const auto& e : cell_topology.edges) {
    const auto [key, anchor] = edge_class(tiling_vertex(e[0]), tiling_vertex(e[1]));
    class_anchor.emplace(key, anchor);
  }
  std::vector<LatticeCopy> edge_owner;
  edge_owner.reserve(topology.edges.size());
  for (const auto& e : topology.edges) {
    const auto [key, anchor] = edge_class(tiling_vertex(e[0]), tiling_vertex(e[1]));
    edge_owner.push_back(minus(anchor, class_anchor.at(key)));
  }
  patch.selection = PeriodicPairSelection(static_cast<int>(f), std::move(edge_owner));
  patch.mesh = make_contact_mesh(patch_vertices, mesh.faces, topology.edges);
  return patch;
}

}  // namespace modalfold
