#pragma once
/// Groups of a symmetric matrix's columns that belong together (a mesh vertex's unknowns),
/// for ordering the much smaller graph of the groups instead of the matrix's own
/// (sparse_cholesky.h: set_column_groups).

#include <Eigen/SparseCore>
#include <vector>

#include "core/model/dof_map.h"

namespace modalfold {

struct ColumnGroups {
  std::vector<int> group;  ///< column j's group, in [0, count)
  int count = 0;
};

/// The unknowns of `dofs` grouped by vertex (DOF d is vertex d / 3's): an unknown shared by
/// identified DOFs goes with its first DOF's vertex; an unknown no DOF maps to alone (a free
/// lattice's) is a group of its own.
ColumnGroups vertex_groups(const DofMap& dofs);

/// The graph of the groups as an upper CSC pattern without its diagonal (`outer` of
/// groups + 1 entries, `inner` rows ascending in each column): groups a < b are joined where
/// an entry of `upper` (the upper triangle of a symmetric matrix) joins a column of one to a
/// column of the other.
void group_graph(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& upper,
                 const ColumnGroups& groups, std::vector<int>& outer, std::vector<int>& inner);

/// The column elimination order that takes the groups in `group_order` (a permutation of the
/// groups) and each group's columns in ascending order.
std::vector<int> expand_group_order(const std::vector<int>& group_order,
                                    const ColumnGroups& groups);

}  // namespace modalfold
