#pragma once
/// The mesh that contact of a periodic cell acts on (docs/model.md#boundary-conditions): the cell
/// and its 8 neighbouring images, welded along the seams by the periodic identification (a seam
/// vertex is one vertex of the patch however many copies touch it, so primitives that meet across a
/// seam share it and are adjacent, never candidates), and the choice of the pairs that carry
/// barrier terms.
///
/// Which pairs count: the cell's contact energy is that of the infinite tiling per cell, so
/// each class of pairs equal up to a lattice translation counts once. The patch holds several
/// members of most classes (a pair inside the cell has one in every copy; a pair between
/// neighbouring copies is there as (cell, east) and as (west, cell)); the selection keeps
/// the member whose point–triangle triangle lies in the cell, or, for edge–edge, whose
/// first edge belongs to the cell and whose second belongs to the cell or to a copy of the
/// upper half-lattice {(1, 0), (−1, 1), (0, 1), (1, 1)} — so each class exactly once. An edge
/// on a seam is one edge of the patch with two labels (cell edge, copy): it belongs to the
/// copy of the label of the lower cell edge (the same rule in every copy, so translation
/// moves ownership with the edge). Pairs more than one lattice step apart (a cell folded
/// beyond its neighbours) are not modelled.
///
/// Every other pair of the patch is a translate of a selected one (or two lattice steps
/// apart, physical too), so the broad phase, CCD and the distances kAuto watches may use
/// them all: they bound the same steps.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/contact/broad_phase/broad_phase.h"
#include "core/mesh/triangle_mesh.h"
#include "core/model/free_lattice.h"

namespace modalfold {

/// Lattice copy (i, j): positions x + i a0 + j a1.
using LatticeCopy = std::array<int, 2>;

/// The pairs of a periodic patch that carry barrier terms (see above).
class PeriodicPairSelection {
 public:
  PeriodicPairSelection() = default;
  /// Faces [0, central_faces) are the cell's own; edge_owner[e]: the copy edge e belongs to.
  PeriodicPairSelection(int central_faces, std::vector<LatticeCopy> edge_owner);

  /// The selected pairs of `candidates`, in their order.
  ContactCandidates select(const ContactCandidates& candidates) const;
  /// Whether one pair is selected.
  bool selects(const PointTriangleCandidate& pair) const { return pair.face < central_faces_; }
  bool selects(const EdgeEdgeCandidate& pair) const;

 private:
  int central_faces_ = 0;
  std::vector<LatticeCopy> edge_owner_;
};

/// The copies of the cell a patch holds: the cell and its 8 neighbours, so a periodic
/// sheet's contact acts on that many times its faces (the memory estimate counts them).
inline constexpr int kPeriodicPatchCopies = 9;

struct PeriodicPatch {
  /// Patch vertex v takes its position from cell vertex source[v] in lattice copy copy[v];
  /// vertices [0, cell vertex count) are the cell's own, in the cell's order.
  std::vector<int> source;
  std::vector<LatticeCopy> copy;
  ContactMesh mesh;  ///< faces: the cell's first, then the 8 neighbours' copies
  Eigen::VectorXd rest_positions;
  PeriodicPairSelection selection;
};

/// The patch of a periodic cell: `representative[v]` is the vertex v is identified with
/// (itself if none) and `lattice_offset[v]` its offset from it (x_v = x_r + i a0 + j a1);
/// `rest` the cell's rest positions (3n) and lattice.
PeriodicPatch make_periodic_patch(const FaceMatrix& faces, const Eigen::VectorXd& rest,
                                  const std::vector<int>& representative,
                                  const std::vector<std::array<int, 2>>& lattice_offset,
                                  const LatticeVectors& rest_lattice);

}  // namespace modalfold
