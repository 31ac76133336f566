#pragma once
/// Scene boundary conditions → core. Vertex pins (axes "x", "y", "z"; none listed = all
/// three), a hinged edge (every vertex within `clamp_tolerance` of the line through
/// `hinged_edge_from` and `hinged_edge_to` pinned on all axes), a clamped edge (the same
/// vertices of `clamped_edge_from/to`, and the rotation about the line held: a core
/// ClampedEdge), a periodic cell (two lattice vectors) and mirror planes (point + axis
/// normal); core validates the geometry.

#include "core/common/status.h"
#include "core/mesh/triangle_mesh.h"
#include "core/model/sheet_spec.h"
#include "modalfold/v1/scene.pb.h"

namespace modalfold::scene {

/// `mesh` is the scene's reference mesh (after scaling). Errors name the field, e.g.
/// "boundary.pins[3].vertex: 900 out of range (441 vertices)".
StatusOr<BoundaryConditions> to_boundary(const v1::BoundaryConditions& boundary,
                                         const TriangleMesh& mesh);

}  // namespace modalfold::scene
