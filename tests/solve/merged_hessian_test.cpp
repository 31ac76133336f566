#include "core/solve/merged_hessian.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/model/dof_map.h"
#include "core/solve/upper_hessian_entries.h"

namespace modalfold {
namespace {

using MergedMatrix = MergedHessian::Matrix;
using Triplet = MergedHessian::Triplet;

constexpr int kFullDofs = 15;
/// Relative rounding allowed between two summation orders of a few terms of order one.
constexpr double kRounding = 1e-14;

/// 15 DOFs, three fixed (12 unknowns), and DOF 14 identified with DOF 0 (so that some
/// full upper entries map below the reduced diagonal).
DofMap test_dofs() {
  std::vector<int> representative(kFullDofs);
  for (int d = 0; d < kFullDofs; ++d) representative[d] = d;
  representative[14] = 0;
  return DofMap::identified(representative, {3, 7, 11});
}

/// A banded upper "sheet" matrix over the unknowns, values from `seed`.
MergedMatrix sheet_matrix(int n, double seed) {
  std::vector<Triplet> entries;
  for (int j = 0; j < n; ++j) {
    entries.emplace_back(j, j, 4.0 + std::sin(seed + j));
    if (j > 0) entries.emplace_back(j - 1, j, std::cos(seed * j));
  }
  MergedMatrix m(n, n);
  m.setFromTriplets(entries.begin(), entries.end());
  m.makeCompressed();
  return m;
}

/// Upper-form full-DOF entries (extra_potential.h) on the DOF pairs `pairs`, each as
/// (min, max), values from `seed`.
std::vector<Triplet> extra_entries(const std::vector<std::pair<int, int>>& pairs, double seed) {
  std::vector<Triplet> out;
  int k = 0;
  for (const auto& [a, b] : pairs)
    out.emplace_back(std::min(a, b), std::max(a, b), std::sin(seed + 0.37 * k++));
  return out;
}

/// The same entries in both triangles: the full symmetric matrix they stand for.
std::vector<Triplet> both_triangles(const std::vector<Triplet>& upper) {
  std::vector<Triplet> out;
  for (const Triplet& t : upper) {
    out.push_back(t);
    if (t.row() != t.col()) out.emplace_back(t.col(), t.row(), t.value());
  }
  return out;
}

/// The reference: one triplet list of the sheet's entries and then Pᵀ H P (its upper
/// triangle) of H given in both triangles, `full`, by setFromTriplets.
MergedMatrix reference_of_full(const MergedMatrix& sheet, const std::vector<Triplet>& full,
                               const DofMap& dofs) {
  std::vector<Triplet> all;
  for (int c = 0; c < sheet.outerSize(); ++c)
    for (MergedMatrix::InnerIterator it(sheet, c); it; ++it)
      all.emplace_back(it.row(), it.col(), it.value());
  for (const Triplet& t : full)
    for (const DofEntry& r : dofs.entries(t.row()))
      for (const DofEntry& q : dofs.entries(t.col()))
        if (r.index <= q.index) all.emplace_back(r.index, q.index, r.weight * q.weight * t.value());
  MergedMatrix m(sheet.rows(), sheet.cols());
  m.setFromTriplets(all.begin(), all.end());
  m.makeCompressed();
  return m;
}

/// The same for the full symmetric H that upper-form entries stand for.
MergedMatrix full_reference(const MergedMatrix& sheet, const std::vector<Triplet>& upper,
                            const DofMap& dofs) {
  return reference_of_full(sheet, both_triangles(upper), dofs);
}

/// Whether a and b have the same size and sparsity pattern.
::testing::AssertionResult same_pattern(const MergedMatrix& a, const MergedMatrix& b) {
  if (a.rows() != b.rows() || a.nonZeros() != b.nonZeros())
    return ::testing::AssertionFailure() << "sizes differ";
  if (std::memcmp(a.outerIndexPtr(), b.outerIndexPtr(), sizeof(int) * (a.outerSize() + 1)) != 0 ||
      std::memcmp(a.innerIndexPtr(), b.innerIndexPtr(), sizeof(int) * a.nonZeros()) != 0)
    return ::testing::AssertionFailure() << "patterns differ";
  return ::testing::AssertionSuccess();
}

void expect_bit_identical(const MergedMatrix& a, const MergedMatrix& b) {
  ASSERT_TRUE(same_pattern(a, b));
  EXPECT_EQ(0, std::memcmp(a.valuePtr(), b.valuePtr(), sizeof(double) * a.nonZeros()));
}

/// The same pattern and the same values up to the summation order's rounding.
void expect_equal_to_rounding(const MergedMatrix& a, const MergedMatrix& b) {
  ASSERT_TRUE(same_pattern(a, b));
  for (Eigen::Index k = 0; k < a.nonZeros(); ++k) {
    EXPECT_NEAR(a.valuePtr()[k], b.valuePtr()[k], kRounding * (1.0 + std::abs(b.valuePtr()[k])))
        << k;
  }
}

/// A k-vertex stencil's symmetric 3k × 3k block (values from `seed`) in full-DOF triplets:
/// its upper triangle as a contact term emits it (block (i, j) where vertex i's index is
/// the smaller, the upper half of the diagonal blocks), or both triangles.
std::vector<Triplet> stencil_entries(const std::vector<int>& vertices, double seed, bool upper) {
  const int n = static_cast<int>(vertices.size());
  auto value = [&](int p, int q) {
    return std::sin(seed + 0.7 * std::min(p, q) + 1.3 * std::max(p, q));
  };
  std::vector<Triplet> out;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (upper && vertices[i] > vertices[j]) continue;
      for (int a = 0; a < 3; ++a) {
        for (int b = upper && i == j ? a : 0; b < 3; ++b)
          out.emplace_back(3 * vertices[i] + a, 3 * vertices[j] + b, value(3 * i + a, 3 * j + b));
      }
    }
  }
  return out;
}

const std::vector<std::pair<int, int>> kPairs = {{0, 5},  {1, 9},   {5, 0},  {2, 2}, {3, 8},
                                                 {4, 14}, {12, 13}, {6, 10}, {0, 5}};

TEST(MergedHessian, UpperOnlyEntriesOnAPlainDofMapEqualTheFullMatrix) {
  const DofMap dofs = DofMap::with_fixed(kFullDofs, {3, 7, 11});
  const MergedMatrix sheet = sheet_matrix(dofs.free_count(), 0.3);
  const std::vector<Triplet> extra = extra_entries(kPairs, 1.1);
  MergedHessian merged;
  expect_equal_to_rounding(merged.merge(sheet, extra, dofs), full_reference(sheet, extra, dofs));
  EXPECT_EQ(merged.pattern_builds(), 1);
}

TEST(MergedHessian, AnEntryPairOnOneUnknownCountsTwiceOnTheDiagonal) {
  const DofMap dofs = test_dofs();  // DOF 14 is DOF 0's unknown
  const MergedMatrix sheet = sheet_matrix(dofs.free_count(), 0.3);
  const double v = 0.625;
  MergedHessian merged;
  const MergedMatrix& m = merged.merge(sheet, {Triplet(0, 14, v)}, dofs);
  // H_{0,14} and H_{14,0} both land on the unknown's diagonal.
  const int q = dofs.reduced_index(0);
  EXPECT_EQ(m.coeff(q, q), sheet.coeff(q, q) + 2.0 * v);
  const std::vector<Triplet> extra = extra_entries(kPairs, 1.1);
  expect_equal_to_rounding(merged.merge(sheet, extra, dofs), full_reference(sheet, extra, dofs));
}

TEST(MergedHessian, AnEntryWhoseUnknownsComeOutReversedIsSwapped) {
  const DofMap dofs = test_dofs();
  const MergedMatrix sheet = sheet_matrix(dofs.free_count(), 0.3);
  // Full (4, 14): DOF 14 is DOF 0's unknown, below DOF 4's.
  const int r = dofs.reduced_index(4), c = dofs.reduced_index(14);
  ASSERT_GT(r, c) << "premise: the reduced indices come out reversed";
  const double v = -0.375;
  MergedHessian merged;
  const MergedMatrix& m = merged.merge(sheet, {Triplet(4, 14, v)}, dofs);
  EXPECT_EQ(m.coeff(c, r), sheet.coeff(c, r) + v);
  EXPECT_EQ(m.coeff(r, c), 0.0);  // upper storage: nothing below the diagonal
}

TEST(MergedHessian, AStencilAcrossIdentifiedVerticesEqualsItsFullBlock) {
  // Vertex 4 is vertex 0 (a periodic pair): a stencil of vertices 1, 2 and 4 reduces in
  // reversed order (vertex 4's unknowns come first), one of vertices 0, 1 and 4 holds a pair
  // of vertices on the same unknowns.
  std::vector<int> representative(kFullDofs);
  for (int d = 0; d < kFullDofs; ++d) representative[d] = d < 12 ? d : d - 12;
  const DofMap dofs = DofMap::identified(representative, {});
  const MergedMatrix sheet = sheet_matrix(dofs.free_count(), 0.8);
  for (const std::vector<int>& stencil : {std::vector<int>{1, 2, 4}, std::vector<int>{0, 1, 4}}) {
    MergedHessian merged;
    const std::vector<Triplet> emitted = stencil_entries(stencil, 0.4, true);
    EXPECT_EQ(emitted.size(), upper_triangle_entries(3 * stencil.size()));
    expect_equal_to_rounding(merged.merge(sheet, emitted, dofs),
                             reference_of_full(sheet, stencil_entries(stencil, 0.4, false), dofs));
  }
}

TEST(MergedHessian, KeepsItsPatternWhileTheEntriesRepeatAndRebuildsForANewPair) {
  const DofMap dofs = test_dofs();
  MergedHessian merged;
  (void)merged.merge(sheet_matrix(dofs.free_count(), 0.3), extra_entries(kPairs, 1.1), dofs);
  // The same stencils at another state: new values, the same pattern, no new build, and the
  // same bits as a fresh merge of them.
  const MergedMatrix sheet = sheet_matrix(dofs.free_count(), 2.0);
  const std::vector<Triplet> extra = extra_entries(kPairs, -0.4);
  MergedHessian fresh;
  expect_bit_identical(merged.merge(sheet, extra, dofs), fresh.merge(sheet, extra, dofs));
  expect_equal_to_rounding(merged.matrix(), full_reference(sheet, extra, dofs));
  EXPECT_EQ(merged.pattern_builds(), 1);
  // A pair no entry covered before: the pattern is built again and holds it.
  std::vector<std::pair<int, int>> more = kPairs;
  more.emplace_back(1, 13);
  const std::vector<Triplet> grown = extra_entries(more, 0.8);
  const MergedMatrix& m = merged.merge(sheet, grown, dofs);
  EXPECT_EQ(merged.pattern_builds(), 2);
  expect_equal_to_rounding(m, full_reference(sheet, grown, dofs));
  const int row = dofs.reduced_index(1), col = dofs.reduced_index(13);
  EXPECT_NE(m.coeff(std::min(row, col), std::max(row, col)), 0.0);
  // Back to the first stencils: built again, without the dropped pair.
  expect_equal_to_rounding(merged.merge(sheet, extra, dofs), full_reference(sheet, extra, dofs));
  EXPECT_EQ(merged.pattern_builds(), 3);
}

TEST(MergedHessian, WithoutExtraEntriesIsTheSheetMatrix) {
  const DofMap dofs = test_dofs();
  const MergedMatrix sheet = sheet_matrix(dofs.free_count(), 0.9);
  MergedHessian merged;
  expect_bit_identical(merged.merge(sheet, {}, dofs), sheet);
}

}  // namespace
}  // namespace modalfold
