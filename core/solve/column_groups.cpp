#include "core/solve/column_groups.h"

#include <algorithm>
#include <cstddef>

namespace modalfold {
namespace {

constexpr int kDofsPerVertex = 3;

/// Prefix sums of `count` (count[g + 1] holds group g's size on entry): group g's range.
void accumulate(std::vector<int>& count) {
  for (size_t g = 1; g < count.size(); ++g) count[g] += count[g - 1];
}

}  // namespace

ColumnGroups vertex_groups(const DofMap& dofs) {
  ColumnGroups groups;
  groups.group.assign(static_cast<size_t>(dofs.free_count()), -1);
  std::vector<int> vertex_group(static_cast<size_t>(dofs.dof_count() / kDofsPerVertex + 1), -1);
  for (int d = 0; d < dofs.dof_count(); ++d) {
    const int unknown = dofs.reduced_index(d);
    if (unknown < 0 || groups.group[static_cast<size_t>(unknown)] >= 0) continue;
    int& g = vertex_group[static_cast<size_t>(d / kDofsPerVertex)];
    if (g < 0) g = groups.count++;
    groups.group[static_cast<size_t>(unknown)] = g;
  }
  for (int& g : groups.group)
    if (g < 0) g = groups.count++;
  return groups;
}

void group_graph(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& upper,
                 const ColumnGroups& groups, std::vector<int>& outer, std::vector<int>& inner) {
  const int n = static_cast<int>(upper.cols());
  const int* column_start = upper.outerIndexPtr();
  const int* row = upper.innerIndexPtr();
  const std::vector<int>& group = groups.group;
  // An entry joining groups a < b belongs in column b of the upper graph: bucket the
  // entries by their larger group (counting sort), then keep each bucket's distinct rows.
  std::vector<int> bucket(static_cast<size_t>(groups.count) + 1, 0);
  for (int j = 0; j < n; ++j) {
    for (int p = column_start[j]; p < column_start[j + 1]; ++p) {
      const int a = group[static_cast<size_t>(row[p])], b = group[static_cast<size_t>(j)];
      if (a != b) ++bucket[static_cast<size_t>(std::max(a, b)) + 1];
    }
  }
  accumulate(bucket);
  std::vector<int> smaller(static_cast<size_t>(bucket.back()));
  std::vector<int> cursor(bucket.begin(), bucket.end() - 1);
  for (int j = 0; j < n; ++j) {
    for (int p = column_start[j]; p < column_start[j + 1]; ++p) {
      const int a = group[static_cast<size_t>(row[p])], b = group[static_cast<size_t>(j)];
      if (a != b) smaller[static_cast<size_t>(cursor[std::max(a, b)]++)] = std::min(a, b);
    }
  }
  std::vector<int> seen(static_cast<size_t>(groups.count), -1);
  outer.assign(static_cast<size_t>(groups.count) + 1, 0);
  inner.clear();
  for (int g = 0; g < groups.count; ++g) {
    const size_t first = inner.size();
    for (int q = bucket[g]; q < bucket[g + 1]; ++q) {
      const int a = smaller[static_cast<size_t>(q)];
      if (seen[static_cast<size_t>(a)] == g) continue;
      seen[static_cast<size_t>(a)] = g;
      inner.push_back(a);
    }
    std::sort(inner.begin() + static_cast<std::ptrdiff_t>(first), inner.end());
    outer[static_cast<size_t>(g) + 1] = static_cast<int>(inner.size());
  }
}

std::vector<int> expand_group_order(const std::vector<int>& group_order,
                                    const ColumnGroups& groups) {
  const size_t n = groups.group.size();
  std::vector<int> start(static_cast<size_t>(groups.count) + 1, 0);
  for (int g : groups.group) ++start[static_cast<size_t>(g) + 1];
  accumulate(start);
  std::vector<int> members(n);
  std::vector<int> cursor(start.begin(), start.end() - 1);
  for (size_t j = 0; j < n; ++j)
    members[static_cast<size_t>(cursor[static_cast<size_t>(groups.group[j])]++)] =
        static_cast<int>(j);
  std::vector<int> order;
  order.reserve(n);
  for (int g : group_order) {
    for (int q = start[static_cast<size_t>(g)]; q < start[static_cast<size_t>(g) + 1]; ++q)
      order.push_back(members[static_cast<size_t>(q)]);
  }
  return order;
}

}  // namespace modalfold
