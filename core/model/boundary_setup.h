#pragma once
/// Turns boundary conditions into what the assembly needs (docs/model.md#boundary-conditions):
/// vertex images for stencils that reach across a periodic or mirror boundary, the extra hinges
/// there, the shape-operator flaps across them, and the DOF identification / fixing.
///
/// A clamped edge holds the rotation about it by the mirror construction: a clamp is the
/// symmetry plane of a sheet extended by its own reflection (w = 0 and, by symmetry,
/// ∂w/∂n = 0 on the line), so each boundary edge on it gets the flap reflected across the
/// plane through the edge and its face's rest normal, exactly as a mirror plane's edges do
/// (the hinge at half weight, the other half being the reflection's; the shape operator of
/// the boundary face with that flap), while every vertex on the line is held on all three
/// axes. Both bending models then see the clamp through their own elements; pinning the next
/// row's out-of-plane DOF instead would hold a whole strip of cells flat (the support moves
/// in by one cell, a first-order error). The reflection plane
/// holds the sheet's tangent plane, so the hinge angle there is the fold against the sheet's
/// mirror image: twice the angle to the clamping wall.

#include <array>
#include <optional>
#include <vector>

#include "core/common/status.h"
#include "core/mesh/mesh_topology.h"
#include "core/model/free_lattice.h"
#include "core/model/sheet_elements.h"
#include "core/model/sheet_spec.h"

namespace modalfold {

struct BoundarySetup {
  std::vector<VertexImage> images = {VertexImage{}};
  /// Hinges across periodic or mirror boundaries, as vertex codes (sheet_elements.h).
  std::vector<std::array<int, 4>> extra_hinges;
  /// Share of each extra hinge's energy that belongs to this part: 1 across a periodic seam
  /// (one hinge per identified edge pair), ½ on a mirror plane or a clamped edge (the hinge
  /// is shared with the mirror image, which holds the other half).
  std::vector<double> extra_hinge_shares;
  /// face_flaps of the topology completed across those boundaries (vertex codes, -1 if none).
  std::vector<std::array<int, 3>> face_flaps;
  /// Per DOF: the DOF it is identified with (itself if independent).
  std::vector<int> representative;
  /// Per vertex: its lattice offset (i, j) from its representative vertex, x_v = x_r + i a0 + j a1.
  std::vector<std::array<int, 2>> lattice_offset;
  /// Set when the periodic lattice is free (PeriodicBoundary::free_lattice).
  std::optional<FreeLattice> free_lattice;
  /// Pins, clamped vertices, the plane-normal DOFs of vertices on mirror planes, and every DOF of a
  /// vertex no face uses (no stiffness or mass holds it: it stays where it is).
  std::vector<int> fixed_dofs;
};

/// Validates and builds. Errors name the field: "boundary.periodic: 3 boundary vertices have
/// no partner (12, 57, 90)", "boundary.mirror_planes[1]: cuts face 17", ...
StatusOr<BoundarySetup> setup_boundary(const TriangleMesh& mesh, const MeshTopology& topology,
                                       const BoundaryConditions& boundary, double mean_edge_length);

}  // namespace modalfold
