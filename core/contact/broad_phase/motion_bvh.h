#pragma once
/// A bounding-volume hierarchy over mesh primitives for the contact broad phase, built once
/// (median splits of the primitives' reference centroids) and refitted for every query, so
/// its nodes stay patches of the sheet however it folds.
///
/// Queries are over a linear motion x + t dx, t in [0, 1] (dx = 0 for a static query). Two
/// sets of primitives A and B can only come within ξ if, in some common moving frame, the
/// boxes swept by A and B overlap when grown by ξ / 2 each. The frame moves with
/// w = (mean displacement of A + mean displacement of B) / 2: a point p + t dp of A lies in
/// hull(box_A(x), box_A(x + dx) − w) in that frame (p + t (dp − w) is a convex combination
/// of p and p + dp − w), and likewise for B, and distances do not depend on the frame. So
/// parts of the sheet that move together are compared by their relative motion only, and a
/// long step (a continuation predictor, an early Newton step) does not make every swept box
/// overlap its neighbours' as absolute swept boxes would.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <utility>
#include <vector>

namespace modalfold {

class PrimitiveTree {
 public:
  /// A primitive: up to three vertex indices (−1 for unused slots: points, edges, faces).
  using Item = std::array<int, 3>;

  PrimitiveTree() = default;
  /// Builds over `items` from the reference positions (3 #V).
  PrimitiveTree(std::vector<Item> items, const Eigen::VectorXd& reference);

  const std::vector<Item>& items() const { return items_; }
  bool empty() const { return items_.empty(); }

  /// Boxes at x and at x + dx (dx == nullptr: a static query) and mean displacements.
  void refit(const Eigen::VectorXd& x, const Eigen::VectorXd* dx);

  /// Calls emit(a, b) for every item a of `first` and b of `second` whose motion boxes (as
  /// refitted) grown by inflation / 2 overlap in their common frame; with `self` (first and
  /// second the same tree) each unordered pair a < b once. `skip(a, b)`, tested first, drops
  /// pairs (adjacent primitives) before any box test.
  template <typename Skip, typename Emit>
  static void pairs(const PrimitiveTree& first, const PrimitiveTree& second, bool self,
                    double inflation, Skip&& skip, Emit&& emit);

 private:
  struct Box {
    double lo[3], hi[3];
  };
  struct Node {
    Box hull;          ///< hull(box at x, box at x + dx − motion): the swept box in its own frame
    double motion[3];  ///< mean displacement
    int first = 0, count = 0;  ///< leaf: items order_[first, first + count)
    int left = -1, right = -1;
    bool leaf() const { return left < 0; }
  };
  int build(int first, int count, const std::vector<Eigen::Vector3d>& centroids);
  void refit_node(int n);
  /// Whether a and b (nodes or items) can come within 2 half. In the common frame
  /// w = (wa + wb) / 2 a point of a sweeps hull_a(wa) shifted by t (wa − w) = t δ,
  /// δ = (wa − wb) / 2, t in [0, 1] (and b likewise by −t δ), so growing each own-frame
  /// hull by the segment [0, ±δ] bounds both.
  static bool near(const Box& a, const double* wa, const Box& b, const double* wb, bool moving,
                   double half) {
    const double reach = 2.0 * half;
    for (int k = 0; k < 3; ++k) {
      double alo = a.lo[k], ahi = a.hi[k], blo = b.lo[k], bhi = b.hi[k];
      if (moving) {
        const double d = 0.5 * (wa[k] - wb[k]);
        if (d > 0.0) {
          ahi += d, blo -= d;
        } else {
          alo += d, bhi -= d;
        }
      }
      if (alo > bhi + reach || blo > ahi + reach) return false;
    }
    return true;
  }

  std::vector<Item> items_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
  std::vector<Box> item_hull_;
  std::vector<std::array<double, 3>> item_motion_;
  bool moving_ = false;
};

template <typename Skip, typename Emit>
void PrimitiveTree::pairs(const PrimitiveTree& first, const PrimitiveTree& second, bool self,
                          double inflation, Skip&& skip, Emit&& emit) {
  if (first.empty() || second.empty()) return;
  const double half = 0.5 * inflation;
  const bool moving = first.moving_ || second.moving_;
  auto item_pair = [&](int a, int b) {
    if (self && a >= b) {
      if (a == b) return;
      std::swap(a, b);
    }
    if (skip(a, b)) return;
    if (near(first.item_hull_[a], first.item_motion_[a].data(), second.item_hull_[b],
             second.item_motion_[b].data(), moving, half)) {
      emit(a, b);
    }
  };
  // Node pairs still to test; with `self`, a pair (n, n) means "pairs within node n".
  std::vector<std::pair<int, int>> stack;
  stack.reserve(256);
  stack.emplace_back(0, 0);
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    const Node& a = first.nodes_[i];
    const Node& b = second.nodes_[j];
    if (self && i == j) {
      if (a.leaf()) {
        for (int p = 0; p < a.count; ++p)
          for (int q = p + 1; q < a.count; ++q)
            item_pair(first.order_[a.first + p], first.order_[a.first + q]);
      } else {
        stack.emplace_back(a.left, a.left);
        stack.emplace_back(a.right, a.right);
        stack.emplace_back(a.left, a.right);
      }
      continue;
    }
    if (!near(a.hull, a.motion, b.hull, b.motion, moving, half)) continue;
    if (a.leaf() && b.leaf()) {
      for (int p = 0; p < a.count; ++p)
        for (int q = 0; q < b.count; ++q)
          item_pair(first.order_[a.first + p], second.order_[b.first + q]);
    } else if (b.leaf() || (!a.leaf() && a.count >= b.count)) {
      stack.emplace_back(a.left, j);
      stack.emplace_back(a.right, j);
    } else {
      stack.emplace_back(i, b.left);
      stack.emplace_back(i, b.right);
    }
  }
}

}  // namespace modalfold
