#pragma once
/// Connectivity derived once from a TriangleMesh: edges, interior hinges, per-triangle
/// edge neighbours, boundary edges and loops, connected components.
/// Requires a validated, consistently oriented, edge-manifold mesh (see mesh_validation.h).

#include <array>
#include <vector>

#include "core/mesh/triangle_mesh.h"

namespace modalfold {

/// An interior edge and its two flaps. face0 = (edge_v0, edge_v1, flap0) and
/// face1 = (edge_v1, edge_v0, flap1) are both counter-clockwise, so the signed dihedral
/// angle of the hinge does not depend on which face is called 0.
struct Hinge {
  int edge_v0 = -1;
  int edge_v1 = -1;
  int flap0 = -1;
  int flap1 = -1;
  int face0 = -1;
  int face1 = -1;
  int edge = -1;  ///< index into MeshTopology::edges
};

struct MeshTopology {
  /// Unique undirected edges, each stored as {min vertex, max vertex}, sorted.
  std::vector<std::array<int, 2>> edges;
  /// The (one or two) faces of each edge; -1 where a boundary edge has only one.
  std::vector<std::array<int, 2>> edge_faces;
  /// Hinge index of each edge, -1 for boundary edges.
  std::vector<int> edge_hinge;
  /// Interior edges with their flaps, in edge order.
  std::vector<Hinge> hinges;
  /// face_edges[f][i]: the edge opposite corner i of face f, i.e. (faces(f,(i+1)%3),
  /// faces(f,(i+2)%3)).
  std::vector<std::array<int, 3>> face_edges;
  /// face_neighbours[f][i]: the face across edge face_edges[f][i], -1 on the boundary.
  std::vector<std::array<int, 3>> face_neighbours;
  /// face_flaps[f][i]: the vertex of face_neighbours[f][i] not on the shared edge, or -1.
  std::vector<std::array<int, 3>> face_flaps;
  /// Boundary edges (edge indices), and closed boundary loops as ordered vertex lists.
  std::vector<int> boundary_edges;
  std::vector<std::vector<int>> boundary_loops;
  /// Connected component of each face (0-based) and their count.
  std::vector<int> face_component;
  int component_count = 0;
};

/// Builds the topology. Precondition: mesh passed validate_mesh() (consistent orientation,
/// at most two faces per edge); violations are programmer errors and assert.
MeshTopology build_topology(const TriangleMesh& mesh);

}  // namespace modalfold
