#pragma once
/// The form in which an extra term (ExtraPotential) hands over its Hessian: the upper
/// triangle in full-DOF indices. A triplet (i, j, v) with i < j stands for both H_ij = v and
/// H_ji = v; a triplet (i, i, v) for H_ii = v; repeated triplets add up. A k-vertex stencil's
/// 3k × 3k block is 3k (3k + 1) / 2 triplets instead of the 9k² of both triangles (78 of 144
/// for a point–triangle or edge–edge pair), and those entries are most of what contact costs a
/// solve's memory (docs/contact.md, "Memory of a fold with contact").

#include <Eigen/SparseCore>
#include <algorithm>
#include <cstddef>
#include <vector>

namespace modalfold {

/// Entries of the upper triangle (diagonal included) of a symmetric n × n block.
constexpr std::size_t upper_triangle_entries(std::size_t n) { return n * (n + 1) / 2; }

/// Where an upper-form entry lands when its two indices are mapped to new ones, r and c (a
/// reduction x = P q, or a periodic image's sources): the upper position of the image and how
/// many times the entry's value (times its weights) counts there. An off-diagonal entry
/// (`mirrored`) stands for (i, j) and (j, i): its image counts once at (min, max), or twice on
/// the diagonal when both indices map to one (identified DOFs). A diagonal entry's images are
/// taken over every ordered pair (r, c) of its index's images, so only those with r <= c count.
struct UpperImage {
  int row = 0;
  int col = 0;
  int count = 0;  ///< 0 (dropped), 1 or 2
};

constexpr UpperImage upper_image(int r, int c, bool mirrored) {
  if (!mirrored) return {r, c, r <= c ? 1 : 0};
  if (r == c) return {r, c, 2};
  return {std::min(r, c), std::max(r, c), 1};
}

/// The n × n symmetric matrix that upper-form entries stand for, both triangles: the
/// reference of checks and tests.
Eigen::SparseMatrix<double> symmetric_from_upper(const std::vector<Eigen::Triplet<double>>& upper,
                                                 int n);

}  // namespace modalfold
