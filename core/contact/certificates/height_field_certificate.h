#pragma once
/// A proof, without any pair search, that a sheet is far from itself: while the whole sheet is
/// a height field over some plane, a lower bound on the distance of every pair of primitives
/// that share no vertex follows from each vertex's own star. kAuto uses it to skip the broad
/// phase and CCD on the gently folded states that make up most of an extrapolation.
///
/// The argument, for a mesh that is a topological disk (connected, one boundary loop, Euler
/// characteristic 1) and consistently oriented, projected orthogonally on a plane with unit
/// normal n (the area-weighted mean normal):
///  1. Every face projects with positive orientation, every interior vertex's star winds
///     once around it and every boundary vertex's fan spans less than a full turn: the
///     projection is a local homeomorphism that preserves orientation. Its boundary loop
///     projects to a simple polygon. A local homeomorphism of a disk that is injective on the
///     boundary is injective (a point's preimages number the boundary's winding around it,
///     0 or 1), so the projection embeds the sheet in the plane.
///  2. In that embedding, the disk about a vertex v with radius r_v = the distance from v to
///     its link (the edges opposite v in its faces; for a boundary vertex also to every
///     boundary edge not at v) lies in v's star, so every edge or face without v is at least
///     r_v from v. Two disjoint segments in a plane are as far apart as the nearest of their
///     four endpoint–segment distances. So every point–triangle and edge–edge pair sharing
///     no vertex is at least r = min_v r_v apart in the plane, and projection only shortens
///     distances: r bounds their distance in space.
/// Along a straight path x + t dx (n fixed) the signed projected areas are quadratic in t and
/// checked exactly; a vertex–segment distance changes no faster than the projected relative
/// motion m of the three vertices, so it stays above the better of d(0) − m t and
/// d(1) − m (1 − t). Windings and fan turns are checked at t = 0: they change only where a
/// face degenerates or a boundary vertex meets a boundary edge, and both are excluded on the
/// whole path by the areas and distances.
///
/// The two parts are separable: where the projection embeds the sheet but squeezes some
/// stars below the distance (steep or compressed parts), the bound still holds for every pair
/// that has no such thin vertex as its point or edge endpoint (embeds()), and only the thin
/// vertices' pairs are left to a query.
///
/// Cost: O(#F + #boundary) per call, no allocation beyond per-vertex scratch. A sheet folded
/// over itself (some face seen from behind) is not embedded, and the caller searches as
/// before.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/contact/broad_phase/broad_phase.h"

namespace modalfold {

class HeightFieldCertificate {
 public:
  explicit HeightFieldCertificate(const ContactMesh& mesh);

  /// False when the mesh is not a consistently oriented topological disk: certifies() then
  /// always returns false.
  bool available() const { return available_; }

  /// Whether every point–triangle and edge–edge pair sharing no vertex is farther apart
  /// than `distance` [m] at x (3 #V).
  bool certifies(const Eigen::VectorXd& x, double distance) const;
  /// The same for every state of the path x + t dx, t in [0, 1].
  bool certifies(const Eigen::VectorXd& x, const Eigen::VectorXd& dx, double distance) const;

  /// The partial proof, for a sheet that the projection still embeds but where some stars
  /// come within `distance` in it (steep or squeezed parts): true when the projection
  /// embeds the sheet (on the whole path; dx == nullptr for the state x) and at most
  /// `max_thin` vertices are thin, which are then listed in `thin`. Every pair sharing no
  /// vertex is farther apart than `distance` unless it has a thin vertex as its point
  /// (point–triangle) or as an endpoint of either edge (edge–edge): a vertex's bound r_v
  /// covers its pairs as a point or an endpoint.
  bool embeds(const Eigen::VectorXd& x, const Eigen::VectorXd* dx, double distance, size_t max_thin,
              std::vector<int>& thin) const;

 private:
  /// Shared by the entry points: dx == nullptr for a single state; thin == nullptr to fail
  /// at the first thin vertex.
  bool examine(const Eigen::VectorXd& x, const Eigen::VectorXd* dx, double distance,
               size_t max_thin, std::vector<int>* thin) const;

  FaceMatrix faces_;
  int vertex_count_ = 0;
  bool available_ = false;
  std::vector<char> on_boundary_;             ///< per vertex
  std::vector<int> interior_;                 ///< vertices of some face, not on the boundary
  std::vector<std::array<int, 2>> boundary_;  ///< boundary edges, oriented as in their face
};

}  // namespace modalfold
