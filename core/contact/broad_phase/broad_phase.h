#pragma once
/// Broad phase of self-contact: which point–triangle and edge–edge pairs of a mesh can be
/// close; pairs that share a vertex are never candidates (that also drops edge pairs of a
/// common triangle and a vertex against its own faces). Two structures:
///  * a uniform grid (spatial hash: a counting sort of boxes into cells, O(n) to build, O(1)
///    cells per box of ordinary size): box_candidates(), swept_box_candidates(),
///    mesh_self_intersects(), and ContactBroadPhase's static searches and swept searches of
///    steps that move no vertex far (after removing the common translation);
///  * bounding-volume hierarchies (motion_bvh.h), built once and refitted per query, O(n) to
///    refit and O(n log n) to traverse, which compare moving primitives by their relative
///    motion: ContactBroadPhase's swept searches of long steps, where the grid's absolute
///    swept boxes would overlap widely.
///
/// ContactBroadPhase keeps candidate lists between calls: a build at x keeps the pairs whose
/// distance is at most reach + margin, so at any later state y whose vertices moved at most
/// margin / 2 from x every pair closer than `reach` is a candidate (a pair's distance changes
/// at most twice the largest vertex motion). Motion is measured after removing a common
/// translation (distances do not see one), so a sheet that rises or drifts as a whole does
/// not use up the margin. update() rebuilds only when that motion bound is exceeded. The
/// build also records its clearance, a lower bound on the distance of every pair at the
/// build state (the smallest kept distance, or the radius when none is kept): at a later
/// state no pair is closer than clearance − 2 · motion, which lets the contact term skip
/// all pair work while the sheet is certified far from itself. For a step x → x + dx (continuous
/// collision detection), swept_candidates() gives the pairs that can come within a distance ξ
/// anywhere on the straight path: the kept lists when the motion still allows, otherwise pairs of
/// boxes that bound each primitive at x and at x + dx. A swept search grown by reach + margin also
/// covers the state the step ends in, and adopt() turns it into the next lists without a second
/// search.

#include <Eigen/Core>
#include <array>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#include "core/contact/broad_phase/motion_bvh.h"
#include "core/mesh/triangle_mesh.h"

namespace modalfold {

struct Aabb {
  Eigen::Vector3d min;
  Eigen::Vector3d max;
  /// The box that any grow() replaces (min above max).
  static Aabb empty() {
    const double inf = std::numeric_limits<double>::infinity();
    return {Eigen::Vector3d::Constant(inf), Eigen::Vector3d::Constant(-inf)};
  }
  void grow(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void grow(const Aabb& other) {
    min = min.cwiseMin(other.min);
    max = max.cwiseMax(other.max);
  }
  bool overlaps(const Aabb& other) const {
    return (min.array() <= other.max.array()).all() && (other.min.array() <= max.array()).all();
  }
};

/// All (query, target) index pairs whose boxes overlap, each once, in query order.
std::vector<std::pair<int, int>> overlapping_boxes(const std::vector<Aabb>& queries,
                                                   const std::vector<Aabb>& targets);
/// All pairs i < j of overlapping boxes, each once.
std::vector<std::pair<int, int>> overlapping_boxes(const std::vector<Aabb>& boxes);

struct PointTriangleCandidate {
  int vertex = -1;
  int face = -1;
};
struct EdgeEdgeCandidate {
  int edge0 = -1;  ///< edge0 < edge1, indices into the edge list
  int edge1 = -1;
};
struct ContactCandidates {
  std::vector<PointTriangleCandidate> point_triangle;
  std::vector<EdgeEdgeCandidate> edge_edge;
  size_t size() const { return point_triangle.size() + edge_edge.size(); }
};

/// The primitives of a mesh: #F by 3 faces, unique edges {v0, v1}, and the contact points:
/// the vertices some face uses, ascending (a vertex no face uses is not part of the sheet,
/// which holds it in place, so it is no obstacle either). Built by make_contact_mesh.
struct ContactMesh {
  int vertex_count = 0;
  FaceMatrix faces;
  std::vector<std::array<int, 2>> edges;
  std::vector<int> points;
};
ContactMesh make_contact_mesh(int vertex_count, FaceMatrix faces,
                              std::vector<std::array<int, 2>> edges);

inline std::array<int, 3> face_vertices(const ContactMesh& mesh, int f) {
  return {mesh.faces(f, 0), mesh.faces(f, 1), mesh.faces(f, 2)};
}
/// Pairs that share a vertex are never candidates.
inline bool face_has_vertex(const ContactMesh& mesh, int f, int v) {
  return mesh.faces(f, 0) == v || mesh.faces(f, 1) == v || mesh.faces(f, 2) == v;
}
inline bool edges_share_vertex(const ContactMesh& mesh, int a, int b) {
  const auto& ea = mesh.edges[static_cast<size_t>(a)];
  const auto& eb = mesh.edges[static_cast<size_t>(b)];
  return ea[0] == eb[0] || ea[0] == eb[1] || ea[1] == eb[0] || ea[1] == eb[1];
}

/// Squared distance of a pair at x (3 #V).
double squared_distance(const ContactMesh& mesh, const Eigen::VectorXd& x,
                        const PointTriangleCandidate& pair);
double squared_distance(const ContactMesh& mesh, const Eigen::VectorXd& x,
                        const EdgeEdgeCandidate& pair);

/// The smallest squared distance of the pairs at x (infinity for none).
double smallest_squared_distance(const ContactMesh& mesh, const Eigen::VectorXd& x,
                                 const ContactCandidates& pairs);

/// Pairs whose boxes at x, each grown by `inflation` / 2 on every side, overlap: a superset
/// of the pairs within distance `inflation` at x. x is 3 #V.
ContactCandidates box_candidates(const ContactMesh& mesh, const Eigen::VectorXd& x,
                                 double inflation);
/// Pairs whose boxes bounding x and x + dx, each grown by `inflation` / 2, overlap: a superset
/// of the pairs within `inflation` anywhere on the straight path x + t dx, t in [0, 1].
ContactCandidates swept_box_candidates(const ContactMesh& mesh, const Eigen::VectorXd& x,
                                       const Eigen::VectorXd& dx, double inflation);

/// The pairs of box_candidates (dx == nullptr) or of swept_box_candidates (a common
/// translation of dx removed, which distances do not see) that involve a marked vertex: a
/// point–triangle pair whose point is marked, an edge–edge pair with a marked endpoint.
/// `marked` holds a flag per vertex. Costs one pass over the primitives' boxes and a grid
/// query per marked primitive.
ContactCandidates box_candidates_involving(const ContactMesh& mesh, const Eigen::VectorXd& x,
                                           const Eigen::VectorXd* dx, double inflation,
                                           const std::vector<char>& marked);

/// Which pairs of a swept search by the trees to store: a long step's boxes overlap across
/// the sheet, so its superset holds a fixed fraction of all pairs (quadratic in the mesh:
/// measured ~100 MB at 80x80 and 12 GiB at 320x320 on the first step off a flat sheet), of
/// which the callers use only those that come near on the path. Each function returns
/// whether to keep the pair; a pair it drops must stay farther than every distance the
/// lists are used for on the whole path.
struct SweptPairFilter {
  std::function<bool(const PointTriangleCandidate&)> point_triangle;
  std::function<bool(const EdgeEdgeCandidate&)> edge_edge;
};

class ContactBroadPhase {
 public:
  /// reach, margin [m] > 0.
  ContactBroadPhase(ContactMesh mesh, double reach, double margin);

  const ContactMesh& mesh() const { return mesh_; }
  double reach() const { return reach_; }
  double margin() const { return margin_; }
  /// The margin of the builds from now on (> 0); the kept lists keep their radius.
  void set_margin(double margin) { margin_ = margin; }

  /// Makes the candidates cover every pair within `reach` at x (a search at x if needed);
  /// true if it searched.
  bool update(const Eigen::VectorXd& x);
  /// Takes over a superset of the pairs within `superset_radius` (>= reach) at x, found by
  /// another search (a swept one ending near x): keeps its pairs within
  /// min(superset_radius, reach + margin) at x as the new lists, as a build at x would.
  void adopt(const ContactCandidates& superset, const Eigen::VectorXd& x, double superset_radius);
  /// Candidates of the last build, each with its distance at that build at most radius().
  const ContactCandidates& candidates() const { return candidates_; }
  /// The lists hold every pair within radius() at the build state (reach + margin after a
  /// search, possibly less after adopt()).
  double radius() const { return radius_; }
  bool built() const { return built_; }
  int builds() const { return builds_; }
  int searches() const { return searches_; }

  /// Lower bound on every pair's distance at the build state (see above).
  double clearance() const { return clearance_; }

  /// Largest vertex motion from the last build after removing a common translation:
  /// max_v |y_v − x_v − c| for a fixed c (infinity before the first build).
  double motion_since_build(const Eigen::VectorXd& y) const;
  /// The same bound for every state of the path x + t dx, t in [0, 1] (infinity before the
  /// first build).
  double path_motion_since_build(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const;
  /// Whether the candidates cover every pair within `distance` at y.
  bool covers(const Eigen::VectorXd& y, double distance) const;
  /// The same for every state of the path x + t dx, t in [0, 1].
  bool covers_path(const Eigen::VectorXd& x, const Eigen::VectorXd& dx, double distance) const;
  /// The state of the last build (empty before the first).
  const Eigen::VectorXd& build_state() const { return x_build_; }

  /// Candidates for the path x + t dx, t in [0, 1]: every pair whose distance can drop to
  /// `needed` or below on the path is included. Returns the kept lists when the motion
  /// allows; otherwise fills `storage` by a swept box search with boxes grown by
  /// `inflation` (>= needed), which then covers every pair within `inflation` on the path.
  /// `keep` (optional) filters the pairs of a search by the trees before they are stored.
  const ContactCandidates& swept_candidates(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                                            double needed, double inflation,
                                            ContactCandidates& storage,
                                            const SweptPairFilter* keep = nullptr) const;

 private:
  void keep_within(const ContactCandidates& superset, const Eigen::VectorXd& x, double radius);
  /// Pairs that can come within `inflation` on x + t dx (dx == nullptr: at x): by the grid,
  /// or by the trees for steps that move the sheet far (see kGridSweptMotion).
  ContactCandidates search(const Eigen::VectorXd& x, const Eigen::VectorXd* dx, double inflation,
                           const SweptPairFilter* keep = nullptr) const;
  ContactCandidates tree_search(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                                double inflation, const SweptPairFilter* keep) const;

  ContactMesh mesh_;
  mutable PrimitiveTree vertex_tree_, edge_tree_, face_tree_;  ///< built at the first search
  mutable bool trees_built_ = false;
  mutable double typical_edge_length_ = 0.0;  ///< mean edge length at the first search [m]
  double reach_;
  double margin_;
  double radius_ = 0.0;
  double clearance_ = 0.0;
  bool built_ = false;
  int builds_ = 0;
  mutable int searches_ = 0;
  Eigen::VectorXd x_build_;
  ContactCandidates candidates_;
};

}  // namespace modalfold
