#include "core/solve/column_groups.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "core/model/dof_map.h"

namespace modalfold {
namespace {

using PatternMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

TEST(ColumnGroups, AVertexsFreeDofsAreOneGroupAndAFixedDofIsNone) {
  // Three vertices; vertex 0 fully fixed, vertex 1's z fixed.
  const DofMap dofs = DofMap::with_fixed(9, {0, 1, 2, 5});
  const ColumnGroups groups = vertex_groups(dofs);
  ASSERT_EQ(groups.group.size(), 5u);
  EXPECT_EQ(groups.count, 2);
  EXPECT_EQ(groups.group, (std::vector<int>{0, 0, 1, 1, 1}));
}

TEST(ColumnGroups, AnIdentifiedUnknownGoesWithItsFirstDofsVertex) {
  // Four vertices; vertex 3 is vertex 0's periodic partner (all three DOFs identified).
  std::vector<int> representative(12);
  std::iota(representative.begin(), representative.end(), 0);
  for (int a = 0; a < 3; ++a) representative[9 + a] = a;
  const DofMap dofs = DofMap::identified(representative, {});
  const ColumnGroups groups = vertex_groups(dofs);
  ASSERT_EQ(groups.group.size(), 9u);
  EXPECT_EQ(groups.count, 3);
  for (int d = 0; d < 12; ++d)
    EXPECT_EQ(groups.group[static_cast<size_t>(dofs.reduced_index(d))], d < 9 ? d / 3 : 0) << d;
}

/// An upper pattern from (row, col) pairs, row <= col, with every diagonal entry.
PatternMatrix upper_pattern(int n, const std::vector<std::pair<int, int>>& entries) {
  std::vector<Eigen::Triplet<double>> triplets;
  for (int j = 0; j < n; ++j) triplets.emplace_back(j, j, 1.0);
  for (const auto& [i, j] : entries) triplets.emplace_back(i, j, 1.0);
  PatternMatrix m(n, n);
  m.setFromTriplets(triplets.begin(), triplets.end());
  m.makeCompressed();
  return m;
}

TEST(ColumnGroups, TheGroupGraphJoinsGroupsOnceWhateverTheirColumnsOrder) {
  // Groups of columns {0, 3}, {1, 2}, {4}: an entry within a group adds nothing, entries
  // (0, 1) and (2, 3) both join groups 0 and 1, and (3, 4) joins 0 and 2; column 3 belongs
  // to group 0, so the entry (2, 3), stored in column 3, lands in group 1's column.
  const ColumnGroups groups{{0, 1, 1, 0, 2}, 3};
  const PatternMatrix upper = upper_pattern(5, {{0, 3}, {1, 2}, {0, 1}, {2, 3}, {3, 4}});
  std::vector<int> outer, inner;
  group_graph(upper, groups, outer, inner);
  EXPECT_EQ(outer, (std::vector<int>{0, 0, 1, 2}));
  EXPECT_EQ(inner, (std::vector<int>{0, 0}));
}

TEST(ColumnGroups, TheExpandedOrderTakesEachGroupsColumnsTogetherAscending) {
  const ColumnGroups groups{{2, 0, 1, 0, 2, 1}, 3};
  EXPECT_EQ(expand_group_order({1, 2, 0}, groups), (std::vector<int>{2, 5, 0, 4, 1, 3}));
}

}  // namespace
}  // namespace modalfold
