#include "core/solve/merged_hessian.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/model/dof_map.h"

namespace modalfold {
namespace {

using MergedMatrix = MergedHessian::Matrix;
using Triplet = MergedHessian::Triplet;

constexpr int kFullDofs = 15;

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

/// Symmetric full-DOF entries on the DOF pairs `pairs`, values from `seed`.
std::vector<Triplet> extra_entries(const std::vector<std::pair<int, int>>& pairs, double seed) {
  std::vector<Triplet> out;
  int k = 0;
  for (const auto& [a, b] : pairs) {
    const double v = std::sin(seed + 0.37 * k++);
    out.emplace_back(a, b, v);
    if (a != b) out.emplace_back(b, a, v);
  }
  return out;
}

/// The reference: one triplet list of the sheet's entries and then Pᵀ extra P (upper).
MergedMatrix triplet_assembly(const MergedMatrix& sheet, const std::vector<Triplet>& extra,
                              const DofMap& dofs) {
  std::vector<Triplet> all;
  for (int c = 0; c < sheet.outerSize(); ++c)
    for (MergedMatrix::InnerIterator it(sheet, c); it; ++it)
      all.emplace_back(it.row(), it.col(), it.value());
  for (const Triplet& t : extra)
    for (const DofEntry& r : dofs.entries(t.row()))
      for (const DofEntry& q : dofs.entries(t.col()))
        if (r.index <= q.index) all.emplace_back(r.index, q.index, r.weight * q.weight * t.value());
  MergedMatrix m(sheet.rows(), sheet.cols());
  m.setFromTriplets(all.begin(), all.end());
  m.makeCompressed();
  return m;
}

void expect_bit_identical(const MergedMatrix& a, const MergedMatrix& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.nonZeros(), b.nonZeros());
  EXPECT_EQ(0,
            std::memcmp(a.outerIndexPtr(), b.outerIndexPtr(), sizeof(int) * (a.outerSize() + 1)));
  EXPECT_EQ(0, std::memcmp(a.innerIndexPtr(), b.innerIndexPtr(), sizeof(int) * a.nonZeros()));
  EXPECT_EQ(0, std::memcmp(a.valuePtr(), b.valuePtr(), sizeof(double) * a.nonZeros()));
}

const std::vector<std::pair<int, int>> kPairs = {{0, 5},  {1, 9},   {5, 0},  {2, 2}, {3, 8},
                                                 {4, 14}, {12, 13}, {6, 10}, {0, 5}};

TEST(MergedHessian, MatchesATripletAssemblyBitForBit) {
  const DofMap dofs = test_dofs();
  const MergedMatrix sheet = sheet_matrix(dofs.free_count(), 0.3);
  const std::vector<Triplet> extra = extra_entries(kPairs, 1.1);
  MergedHessian merged;
  expect_bit_identical(merged.merge(sheet, extra, dofs), triplet_assembly(sheet, extra, dofs));
  EXPECT_EQ(merged.pattern_builds(), 1);
}

TEST(MergedHessian, KeepsItsPatternWhileTheEntriesRepeatAndRebuildsForANewPair) {
  const DofMap dofs = test_dofs();
  MergedHessian merged;
  (void)merged.merge(sheet_matrix(dofs.free_count(), 0.3), extra_entries(kPairs, 1.1), dofs);
  // The same stencils at another state: new values, the same pattern, no new build.
  const MergedMatrix sheet = sheet_matrix(dofs.free_count(), 2.0);
  const std::vector<Triplet> extra = extra_entries(kPairs, -0.4);
  expect_bit_identical(merged.merge(sheet, extra, dofs), triplet_assembly(sheet, extra, dofs));
  EXPECT_EQ(merged.pattern_builds(), 1);
  // A pair no entry covered before: the pattern is built again and holds it.
  std::vector<std::pair<int, int>> more = kPairs;
  more.emplace_back(1, 13);
  const std::vector<Triplet> grown = extra_entries(more, 0.8);
  const MergedMatrix& m = merged.merge(sheet, grown, dofs);
  EXPECT_EQ(merged.pattern_builds(), 2);
  expect_bit_identical(m, triplet_assembly(sheet, grown, dofs));
  const int row = dofs.reduced_index(1), col = dofs.reduced_index(13);
  EXPECT_NE(m.coeff(std::min(row, col), std::max(row, col)), 0.0);
  // Back to the first stencils: built again, without the dropped pair.
  expect_bit_identical(merged.merge(sheet, extra, dofs), triplet_assembly(sheet, extra, dofs));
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
