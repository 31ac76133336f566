#pragma once
/// Which pairs a kept candidate list can miss after the sheet has moved. The broad phase's
/// lists (broad_phase.h) hold every pair within a radius r at their build state x_b; a pair
/// left out was farther than r there. At a later state x_b + u its distance is at least r
/// minus the largest relative displacement |u_p − u_q| of a vertex p of one primitive against
/// a vertex q of the other (every point of a primitive is a convex combination of its
/// vertices). A sheet that bends smoothly moves neighbouring primitives nearly together,
/// however far it moves as a whole, so their relative displacement stays far below the
/// uniform bound 2 max |u| that makes the broad phase search again. The lists then still hold
/// every pair within ξ, except pairs whose relative displacement reaches r − ξ and that were
/// within ξ plus it at x_b: this tree finds those.
///
/// Along a straight path u(t) = u0 + t (u1 − u0), t in [0, 1], a relative displacement is
/// affine in t and peaks at an end, so bounds over both ends hold on the whole path.
/// Distances see no rigid motion, so the displacements are taken after turning the state back
/// by the rotation that best fits it to x_b (one for the whole path, which keeps them affine):
/// a sheet that turns as a whole uses up no slack.
///
/// The tree: clusters of faces by median splits of the face centroids at construction (so
/// that nodes stay patches of the sheet however it folds), each point and edge owned by the
/// lowest-numbered face of its star, so that every pair of primitives belongs to one pair of
/// leaves. A node carries the box of its vertices at x_b and the boxes of their displacements
/// at each end of the path. A pair of nodes (or a node with itself) is dropped when the
/// displacement boxes bound the relative displacement below r − ξ, or when the gap of the
/// reference boxes exceeds ξ plus that bound; the leaves left are tested per primitive pair
/// with the same two bounds, and last with the pair's exact distance at x_b.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/contact/broad_phase/broad_phase.h"

namespace modalfold {

class RelativeMotionTree {
 public:
  RelativeMotionTree() = default;
  /// Clusters the faces by their centroids at x (3 #V).
  RelativeMotionTree(const ContactMesh& mesh, const Eigen::VectorXd& x);

  /// False when some edge lies on no face (it would belong to no leaf): pairs_beyond() then
  /// always returns nullopt.
  bool available() const { return available_; }

  /// The state x_b the displacements are measured from: refits the reference boxes.
  void set_reference(const ContactMesh& mesh, const Eigen::VectorXd& reference);

  /// Pairs sharing no vertex that can be within `distance` at x (dx == nullptr) or anywhere
  /// on x + t dx, t in [0, 1], unless they were farther than `radius` at the reference: every
  /// pair farther than `radius` there that comes within `distance` is listed (others may be).
  /// nullopt when the search would take more than `max_visits` node or primitive pair tests
  /// (a motion too far from rigid for the tree to pay), or when the tree is not available.
  std::optional<ContactCandidates> pairs_beyond(const ContactMesh& mesh, const Eigen::VectorXd& x,
                                                const Eigen::VectorXd* dx, double radius,
                                                double distance, size_t max_visits) const;

 private:
  struct Node {
    int left = -1, right = -1;
    int face_begin = 0, face_end = 0;    ///< into faces_
    int point_begin = 0, point_end = 0;  ///< into points_
    int edge_begin = 0, edge_end = 0;    ///< into edges_
    bool leaf() const { return left < 0; }
  };
  int build(int begin, int end, const std::vector<Eigen::Vector3d>& centroids,
            const std::vector<std::vector<int>>& owned_points,
            const std::vector<std::vector<int>>& owned_edges);

  bool available_ = false;
  std::vector<Node> nodes_;  ///< a parent before its children
  std::vector<int> faces_, points_, edges_;
  /// Per node, the box of value(v) over the vertices of its faces (value: vertex → point).
  template <typename Value>
  void fit_boxes(const ContactMesh& mesh, Value&& value, std::vector<Aabb>& boxes) const;

  /// One pairs_beyond query: what it lists and how many node and primitive pair tests it
  /// made. A pair left out of the lists stays beyond `distance` when its relative
  /// displacement is below `slack` = radius − distance (it started beyond `radius`), or when
  /// its reference gap exceeds `distance` plus that displacement.
  struct Search {
    const ContactMesh& mesh;
    double slack = 0.0;
    double distance = 0.0;
    ContactCandidates out;
    size_t visits = 0;
    bool dropped(double relative, double reference_gap) const {
      return relative < slack || reference_gap - relative > distance;
    }
  };
  /// Fills start_, end_ and their boxes: each vertex's displacement from the reference at
  /// both ends of the path, with the path's best-fit rotation taken out.
  void fit_displacements(const ContactMesh& mesh, const Eigen::VectorXd& x,
                         const Eigen::VectorXd* dx) const;
  /// Bound on the relative displacement of any vertex of node a and any of node b.
  double node_relative(size_t a, size_t b) const;
  /// Largest relative displacement between the vertices p[0..np) and q[0..nq).
  double primitive_relative(const int* p, int np, const int* q, int nq) const;
  /// Box of the vertices p[0..np) at the reference.
  Aabb reference_box(const int* p, int np) const;
  void point_face(Search& search, int v, int f) const;
  void edge_edge(Search& search, int a, int b) const;
  /// The primitive pairs between leaves a and b (self: a's pairs among its own primitives).
  void leaf_pairs(Search& search, const Node& a, const Node& b, bool self) const;
  /// Walks the pairs of nodes from the root; false when it took more than max_visits tests.
  bool descend(Search& search, size_t max_visits) const;

  Eigen::VectorXd reference_;
  std::vector<Aabb> reference_boxes_;  ///< per node, its vertices at the reference state
  /// Scratch of pairs_beyond: displacements per vertex and their boxes per node, at each end.
  mutable std::vector<Eigen::Vector3d> start_, end_;
  mutable std::vector<Aabb> start_boxes_, end_boxes_;
};

}  // namespace modalfold
