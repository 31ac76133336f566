#pragma once
/// Checks a mesh before anything is built on it, and repairs the one defect that has an
/// unambiguous fix (face orientation). Choices:
///  * Errors (INVALID_ARGUMENT, naming the element): no vertices or no faces; a non-finite
///    coordinate; a face index out of range; a face with a repeated vertex; a face whose
///    area is near zero relative to the mean face area; two faces with the same vertex
///    set; an edge shared by more than two faces; a component that cannot be oriented
///    (Möbius strip). Checks run in that order and the first failure is returned.
///  * Fixed, with a warning: inconsistently oriented faces. Each connected component is
///    walked breadth-first from its lowest-numbered face, whose orientation is kept, and
///    faces disagreeing with their neighbour are flipped (two indices swapped). A whole
///    component oriented clockwise is consistent and left alone.
///  * Warnings only: vertices no face uses (kept, so indices stay valid; the sheet holds
///    them in place and leaves them out of contact, see boundary_setup.h), and faces small
///    relative to the mean but above the error threshold.
/// Vertices touched by two fans ("bow-ties") are accepted: topology handles them.

#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/mesh/triangle_mesh.h"

namespace modalfold {

struct MeshValidationOptions {
  /// Faces with area <= min_relative_area * (mean face area) are errors. Relative, so
  /// the verdict does not depend on units. At 1e-12 the third vertex lies ~1e-12 edge
  /// lengths off the opposite edge, and the face's normal (from a cross product whose
  /// round-off is ~1e-16 of the edge lengths squared) is wrong by ~1e-4 and worse below:
  /// its bending and membrane terms would be noise.
  double min_relative_area = 1e-12;
  /// Faces below warn_relative_area * (mean face area) are reported as a warning: the
  /// spread of element stiffness and mass, hence the conditioning of K and M, grows
  /// roughly as the inverse of this ratio, and graded meshes meant for simulation rarely
  /// go below a millionth.
  double warn_relative_area = 1e-6;
  /// Faces whose smallest altitude is at most min_aspect_ratio times their longest edge are
  /// errors, whatever their area: a needle's membrane stiffness grows as the inverse square
  /// of this ratio and swamps K's round-off. Measured on a needle beside three ordinary
  /// faces: at 1e-7 the six rigid eigenvalues are still 1e-8 of the first flexible one; at
  /// 1e-8 none is found (every "rigid" eigenvalue is ~1e3 1/s², round-off), silently.
  double min_aspect_ratio = 1e-6;
};

struct MeshReport {
  int vertex_count = 0;
  int face_count = 0;
  int edge_count = 0;
  int interior_edge_count = 0;  ///< edges with two faces (the hinges)
  int boundary_edge_count = 0;  ///< edges with one face
  int component_count = 0;      ///< connected through edges
  int boundary_loop_count = 0;
  int reoriented_face_count = 0;
  std::vector<std::string> warnings;
};

/// Validates `mesh` (#V by 3, #F by 3) and reorients its faces in place where their
/// orientation disagrees with their component's first face; on success the mesh is a
/// valid input for build_topology(). O(F log F).
StatusOr<MeshReport> validate_mesh(TriangleMesh& mesh, const MeshValidationOptions& options = {});

}  // namespace modalfold
