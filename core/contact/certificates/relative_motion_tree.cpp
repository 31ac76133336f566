#include "core/contact/certificates/relative_motion_tree.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>

namespace modalfold {
namespace {

/// Faces per leaf: a leaf pair then holds a few dozen primitive pairs, and a node's
/// displacement box stays tight enough to drop its neighbours well above the leaves.
constexpr int kLeafFaces = 4;

/// Largest |a − b| over a in box A and b in box B (per axis the larger of the two spans).
double largest_difference(const Aabb& a, const Aabb& b) {
  const Eigen::Vector3d span = (a.max - b.min).cwiseMax(b.max - a.min);
  return span.norm();
}

/// Smallest |a − b| over a in box A and b in box B.
double gap(const Aabb& a, const Aabb& b) {
  return (a.min - b.max).cwiseMax(b.min - a.max).cwiseMax(0.0).norm();
}

/// The rotation R that best maps the reference's points onto the middle of the path
/// x + t dx (about their centroids, least squares: the Kabsch solution).
Eigen::Matrix3d best_fit_rotation(const ContactMesh& mesh, const Eigen::VectorXd& reference,
                                  const Eigen::VectorXd& x, const Eigen::VectorXd* dx) {
  auto middle = [&](int v) -> Eigen::Vector3d {
    return dx != nullptr ? Eigen::Vector3d(x.segment<3>(3 * v) + 0.5 * dx->segment<3>(3 * v))
                         : Eigen::Vector3d(x.segment<3>(3 * v));
  };
  if (mesh.points.empty()) return Eigen::Matrix3d::Identity();
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
  for (int v : mesh.points) {
    from += reference.segment<3>(3 * v);
    to += middle(v);
  }
  from /= static_cast<double>(mesh.points.size());
  to /= static_cast<double>(mesh.points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (int v : mesh.points)
    covariance += (middle(v) - to) * (reference.segment<3>(3 * v) - from).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
  if (rotation.determinant() < 0.0) {
    Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
    flip(2, 2) = -1.0;
    rotation = svd.matrixU() * flip * svd.matrixV().transpose();
  }
  return rotation;
}

std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b))) << 32) |
         static_cast<std::uint32_t>(std::max(a, b));
}

}  // namespace

RelativeMotionTree::RelativeMotionTree(const ContactMesh& mesh, const Eigen::VectorXd& x) {
  const int face_count = static_cast<int>(mesh.faces.rows());
  if (face_count == 0) return;
  // Owners: the lowest-numbered face of a point's or an edge's star.
  std::vector<int> point_owner(static_cast<size_t>(mesh.vertex_count), -1);
  for (int f = face_count - 1; f >= 0; --f)
    for (int i = 0; i < 3; ++i) point_owner[static_cast<size_t>(mesh.faces(f, i))] = f;
  std::unordered_map<std::uint64_t, int> face_of_edge;
  face_of_edge.reserve(3 * static_cast<size_t>(face_count));
  for (int f = face_count - 1; f >= 0; --f) {
    for (int i = 0; i < 3; ++i)
      face_of_edge[edge_key(mesh.faces(f, i), mesh.faces(f, (i + 1) % 3))] = f;
  }
  std::vector<std::vector<int>> owned_points(static_cast<size_t>(face_count)),
      owned_edges(static_cast<size_t>(face_count));
  for (int v : mesh.points)
    owned_points[static_cast<size_t>(point_owner[static_cast<size_t>(v)])].push_back(v);
  for (size_t e = 0; e < mesh.edges.size(); ++e) {
    const auto it = face_of_edge.find(edge_key(mesh.edges[e][0], mesh.edges[e][1]));
    if (it == face_of_edge.end()) return;
    owned_edges[static_cast<size_t>(it->second)].push_back(static_cast<int>(e));
  }
  std::vector<Eigen::Vector3d> centroids(static_cast<size_t>(face_count));
  for (int f = 0; f < face_count; ++f) {
    centroids[static_cast<size_t>(f)] =
        (x.segment<3>(3 * mesh.faces(f, 0)) + x.segment<3>(3 * mesh.faces(f, 1)) +
         x.segment<3>(3 * mesh.faces(f, 2))) /
        3.0;
  }
  faces_.resize(static_cast<size_t>(face_count));
  for (int f = 0; f < face_count; ++f) faces_[static_cast<size_t>(f)] = f;
  nodes_.reserve(2 * static_cast<size_t>(face_count / kLeafFaces + 1));
  build(0, face_count, centroids, owned_points, owned_edges);
  available_ = true;
}

int RelativeMotionTree::build(int begin, int end, const std::vector<Eigen::Vector3d>& centroids,
                              const std::vector<std::vector<int>>& owned_points,
                              const std::vector<std::vector<int>>& owned_edges) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_[index].face_begin = begin;
  nodes_[index].face_end = end;
  nodes_[index].point_begin = static_cast<int>(points_.size());
  nodes_[index].edge_begin = static_cast<int>(edges_.size());
  if (end - begin <= kLeafFaces) {
    for (int i = begin; i < end; ++i) {
      const auto f = static_cast<size_t>(faces_[static_cast<size_t>(i)]);
      points_.insert(points_.end(), owned_points[f].begin(), owned_points[f].end());
      edges_.insert(edges_.end(), owned_edges[f].begin(), owned_edges[f].end());
    }
  } else {
    Aabb box = Aabb::empty();
    for (int i = begin; i < end; ++i)
      box.grow(centroids[static_cast<size_t>(faces_[static_cast<size_t>(i)])]);
    int axis = 0;
    (box.max - box.min).maxCoeff(&axis);
    const int middle = begin + (end - begin) / 2;
    // Ties broken by face number: the same mesh always gives the same tree.
    std::nth_element(faces_.begin() + begin, faces_.begin() + middle, faces_.begin() + end,
                     [&](int a, int b) {
                       const double ca = centroids[static_cast<size_t>(a)][axis];
                       const double cb = centroids[static_cast<size_t>(b)][axis];
                       return ca < cb || (ca == cb && a < b);
                     });
    const int left = build(begin, middle, centroids, owned_points, owned_edges);
    const int right = build(middle, end, centroids, owned_points, owned_edges);
    nodes_[index].left = left;
    nodes_[index].right = right;
  }
  nodes_[index].point_end = static_cast<int>(points_.size());
  nodes_[index].edge_end = static_cast<int>(edges_.size());
  return index;
}

template <typename Value>
void RelativeMotionTree::fit_boxes(const ContactMesh& mesh, Value&& value,
                                   std::vector<Aabb>& boxes) const {
  boxes.resize(nodes_.size());
  // Children come after their parent: backwards, each node after its children.
  for (size_t n = nodes_.size(); n-- > 0;) {
    const Node& node = nodes_[n];
    Aabb& box = boxes[n];
    box = Aabb::empty();
    if (node.leaf()) {
      for (int i = node.face_begin; i < node.face_end; ++i)
        for (int k = 0; k < 3; ++k) box.grow(value(mesh.faces(faces_[static_cast<size_t>(i)], k)));
    } else {
      box.grow(boxes[static_cast<size_t>(node.left)]);
      box.grow(boxes[static_cast<size_t>(node.right)]);
    }
  }
}

void RelativeMotionTree::set_reference(const ContactMesh& mesh, const Eigen::VectorXd& reference) {
  reference_ = reference;
  fit_boxes(
      mesh, [&](int v) -> Eigen::Vector3d { return reference.segment<3>(3 * v); },
      reference_boxes_);
}

void RelativeMotionTree::fit_displacements(const ContactMesh& mesh, const Eigen::VectorXd& x,
                                           const Eigen::VectorXd* dx) const {
  const auto vertex_count = static_cast<size_t>(mesh.vertex_count);
  // Distances see neither a translation nor a rotation: displacements are taken after
  // turning the state back by the rotation that best fits the path's middle to the
  // reference, so that a sheet turning as a whole does not use up the slack. One rotation
  // for the whole path keeps each displacement affine in t.
  const Eigen::Matrix3d back = best_fit_rotation(mesh, reference_, x, dx).transpose();
  start_.resize(vertex_count);
  end_.resize(vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) {
    const auto i = static_cast<Eigen::Index>(3 * v);
    start_[v] = back * x.segment<3>(i) - reference_.segment<3>(i);
    end_[v] = dx != nullptr ? Eigen::Vector3d(start_[v] + back * dx->segment<3>(i)) : start_[v];
  }
  // Displacement boxes at each end of the path. The ends stay apart: the relative
  // displacement peaks at one end or the other, and a box over both would mix the start of
  // one vertex with the end of another.
  fit_boxes(
      mesh, [&](int v) -> const Eigen::Vector3d& { return start_[static_cast<size_t>(v)]; },
      start_boxes_);
  fit_boxes(
      mesh, [&](int v) -> const Eigen::Vector3d& { return end_[static_cast<size_t>(v)]; },
      end_boxes_);
}

double RelativeMotionTree::node_relative(size_t a, size_t b) const {
  return std::max(largest_difference(start_boxes_[a], start_boxes_[b]),
                  largest_difference(end_boxes_[a], end_boxes_[b]));
}

double RelativeMotionTree::primitive_relative(const int* p, int np, const int* q, int nq) const {
  double largest2 = 0.0;
  for (int i = 0; i < np; ++i) {
    for (int j = 0; j < nq; ++j) {
      const auto a = static_cast<size_t>(p[i]), b = static_cast<size_t>(q[j]);
      largest2 = std::max(
          {largest2, (start_[a] - start_[b]).squaredNorm(), (end_[a] - end_[b]).squaredNorm()});
    }
  }
  return std::sqrt(largest2);
}

Aabb RelativeMotionTree::reference_box(const int* p, int np) const {
  Aabb box = Aabb::empty();
  for (int i = 0; i < np; ++i) box.grow(reference_.segment<3>(3 * p[i]));
  return box;
}

void RelativeMotionTree::point_face(Search& search, int v, int f) const {
  ++search.visits;
  const ContactMesh& mesh = search.mesh;
  if (face_has_vertex(mesh, f, v)) return;
  const std::array<int, 3> corners = face_vertices(mesh, f);
  const double relative = primitive_relative(&v, 1, corners.data(), 3);
  if (relative < search.slack) return;
  if (search.dropped(relative, gap(reference_box(&v, 1), reference_box(corners.data(), 3)))) return;
  const PointTriangleCandidate pair{v, f};
  if (search.dropped(relative, std::sqrt(squared_distance(mesh, reference_, pair)))) return;
  search.out.point_triangle.push_back(pair);
}

void RelativeMotionTree::edge_edge(Search& search, int a, int b) const {
  ++search.visits;
  const ContactMesh& mesh = search.mesh;
  if (edges_share_vertex(mesh, a, b)) return;
  const auto& ea = mesh.edges[static_cast<size_t>(a)];
  const auto& eb = mesh.edges[static_cast<size_t>(b)];
  const double relative = primitive_relative(ea.data(), 2, eb.data(), 2);
  if (relative < search.slack) return;
  if (search.dropped(relative, gap(reference_box(ea.data(), 2), reference_box(eb.data(), 2))))
    return;
  const EdgeEdgeCandidate pair{std::min(a, b), std::max(a, b)};
  if (search.dropped(relative, std::sqrt(squared_distance(mesh, reference_, pair)))) return;
  search.out.edge_edge.push_back(pair);
}

void RelativeMotionTree::leaf_pairs(Search& search, const Node& a, const Node& b, bool self) const {
  for (int i = a.point_begin; i < a.point_end; ++i)
    for (int j = b.face_begin; j < b.face_end; ++j)
      point_face(search, points_[static_cast<size_t>(i)], faces_[static_cast<size_t>(j)]);
  if (!self) {
    for (int i = b.point_begin; i < b.point_end; ++i)
      for (int j = a.face_begin; j < a.face_end; ++j)
        point_face(search, points_[static_cast<size_t>(i)], faces_[static_cast<size_t>(j)]);
  }
  for (int i = a.edge_begin; i < a.edge_end; ++i)
    for (int j = self ? i + 1 : b.edge_begin; j < b.edge_end; ++j)
      edge_edge(search, edges_[static_cast<size_t>(i)], edges_[static_cast<size_t>(j)]);
}

bool RelativeMotionTree::descend(Search& search, size_t max_visits) const {
  // Pairs of nodes to examine; first == second: the node's pairs among its own primitives.
  std::vector<std::pair<int, int>> stack{{0, 0}};
  while (!stack.empty()) {
    if (++search.visits > max_visits) return false;
    const auto [ia, ib] = stack.back();
    stack.pop_back();
    const Node& a = nodes_[static_cast<size_t>(ia)];
    const Node& b = nodes_[static_cast<size_t>(ib)];
    const double relative = node_relative(static_cast<size_t>(ia), static_cast<size_t>(ib));
    if (ia == ib) {
      if (relative < search.slack) continue;
      if (a.leaf()) {
        leaf_pairs(search, a, a, true);
      } else {
        stack.push_back({a.left, a.left});
        stack.push_back({a.right, a.right});
        stack.push_back({a.left, a.right});
      }
      continue;
    }
    if (search.dropped(relative, gap(reference_boxes_[static_cast<size_t>(ia)],
                                     reference_boxes_[static_cast<size_t>(ib)])))
      continue;
    if (a.leaf() && b.leaf()) {
      leaf_pairs(search, a, b, false);
      continue;
    }
    // Split the node with more faces (the other if it is a leaf).
    const bool split_a =
        !a.leaf() && (b.leaf() || a.face_end - a.face_begin >= b.face_end - b.face_begin);
    if (split_a) {
      stack.push_back({a.left, ib});
      stack.push_back({a.right, ib});
    } else {
      stack.push_back({ia, b.left});
      stack.push_back({ia, b.right});
    }
  }
  return search.visits <= max_visits;
}

std::optional<ContactCandidates> RelativeMotionTree::pairs_beyond(const ContactMesh& mesh,
                                                                  const Eigen::VectorXd& x,
                                                                  const Eigen::VectorXd* dx,
                                                                  double radius, double distance,
                                                                  size_t max_visits) const {
  if (!available_ || reference_.size() != x.size()) return std::nullopt;
  fit_displacements(mesh, x, dx);
  Search search{mesh, radius - distance, distance, {}, 0};
  if (!descend(search, max_visits)) return std::nullopt;
  return std::move(search.out);
}

}  // namespace modalfold
