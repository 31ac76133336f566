#include "core/contact/broad_phase/motion_bvh.h"

#include <algorithm>

namespace modalfold {
namespace {

/// Items per leaf: small enough that leaf pairs test few item pairs, large enough to keep
/// the tree shallow.
constexpr int kLeafSize = 4;

}  // namespace

PrimitiveTree::PrimitiveTree(std::vector<Item> items, const Eigen::VectorXd& reference)
    : items_(std::move(items)) {
  const int n = static_cast<int>(items_.size());
  order_.resize(n);
  std::vector<Eigen::Vector3d> centroids(n);
  for (int i = 0; i < n; ++i) {
    order_[i] = i;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    int k = 0;
    for (int v : items_[i]) {
      if (v < 0) continue;
      c += reference.segment<3>(3 * v);
      ++k;
    }
    centroids[i] = c / std::max(1, k);
  }
  item_hull_.resize(n);
  item_motion_.assign(n, {0.0, 0.0, 0.0});
  if (n > 0) {
    nodes_.reserve(2 * (n / kLeafSize + 1));
    build(0, n, centroids);
  }
}

int PrimitiveTree::build(int first, int count, const std::vector<Eigen::Vector3d>& centroids) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_[index].first = first;
  nodes_[index].count = count;
  if (count <= kLeafSize) return index;
  Eigen::Vector3d lo = centroids[order_[first]], hi = lo;
  for (int i = first; i < first + count; ++i) {
    lo = lo.cwiseMin(centroids[order_[i]]);
    hi = hi.cwiseMax(centroids[order_[i]]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half,
                   order_.begin() + first + count,
                   [&](int a, int b) { return centroids[a][axis] < centroids[b][axis]; });
  const int left = build(first, half, centroids);
  const int right = build(first + half, count - half, centroids);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

void PrimitiveTree::refit(const Eigen::VectorXd& x, const Eigen::VectorXd* dx) {
  moving_ = dx != nullptr;
  const int n = static_cast<int>(items_.size());
  for (int i = 0; i < n; ++i) {
    Box start{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
    Box end = start;
    double motion[3] = {0.0, 0.0, 0.0};
    int count = 0;
    for (int v : items_[i]) {
      if (v < 0) continue;
      ++count;
      for (int k = 0; k < 3; ++k) {
        const double p = x[3 * v + k];
        start.lo[k] = std::min(start.lo[k], p);
        start.hi[k] = std::max(start.hi[k], p);
        if (moving_) {
          const double d = (*dx)[3 * v + k];
          end.lo[k] = std::min(end.lo[k], p + d);
          end.hi[k] = std::max(end.hi[k], p + d);
          motion[k] += d;
        }
      }
    }
    double w[3];
    for (int k = 0; k < 3; ++k) w[k] = moving_ ? motion[k] / count : 0.0;
    Box hull = start;
    if (moving_) {
      for (int k = 0; k < 3; ++k) {
        hull.lo[k] = std::min(hull.lo[k], end.lo[k] - w[k]);
        hull.hi[k] = std::max(hull.hi[k], end.hi[k] - w[k]);
      }
    }
    item_hull_[i] = hull;
    for (int k = 0; k < 3; ++k) item_motion_[i][k] = w[k];
  }
  if (!nodes_.empty()) refit_node(0);
}

void PrimitiveTree::refit_node(int n) {
  // A node's own-frame hull must hold each item's points p + t (dp − w_node) =
  // [p + t (dp − w_item)] + t (w_item − w_node): the item's hull grown by [0, w_item − w_node].
  Node& node = nodes_[n];
  auto grow = [](Box& into, const Box& b, const double* shift) {
    for (int k = 0; k < 3; ++k) {
      into.lo[k] = std::min(into.lo[k], b.lo[k] + std::min(0.0, shift[k]));
      into.hi[k] = std::max(into.hi[k], b.hi[k] + std::max(0.0, shift[k]));
    }
  };
  if (node.leaf()) {
    for (int k = 0; k < 3; ++k) node.motion[k] = 0.0;
    for (int i = node.first; i < node.first + node.count; ++i) {
      for (int k = 0; k < 3; ++k) node.motion[k] += item_motion_[order_[i]][k];
    }
    for (int k = 0; k < 3; ++k) node.motion[k] /= node.count;
    node.hull = {{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
    for (int i = node.first; i < node.first + node.count; ++i) {
      const int item = order_[i];
      double shift[3];
      for (int k = 0; k < 3; ++k) shift[k] = item_motion_[item][k] - node.motion[k];
      grow(node.hull, item_hull_[item], shift);
    }
    return;
  }
  refit_node(node.left);
  refit_node(node.right);
  const Node& l = nodes_[node.left];
  const Node& r = nodes_[node.right];
  for (int k = 0; k < 3; ++k)
    node.motion[k] = (l.count * l.motion[k] + r.count * r.motion[k]) / node.count;
  node.hull = {{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
  double shift[3];
  for (int k = 0; k < 3; ++k) shift[k] = l.motion[k] - node.motion[k];
  grow(node.hull, l.hull, shift);
  for (int k = 0; k < 3; ++k) shift[k] = r.motion[k] - node.motion[k];
  grow(node.hull, r.hull, shift);
}

}  // namespace modalfold
