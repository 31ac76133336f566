#include "core/model/dof_map.h"

#include <numeric>

namespace modalfold {

DofMap DofMap::all_free(int dof_count) { return with_fixed(dof_count, {}); }

DofMap DofMap::with_fixed(int dof_count, const std::vector<int>& fixed_dofs) {
  std::vector<int> representative(dof_count);
  std::iota(representative.begin(), representative.end(), 0);
  return identified(representative, fixed_dofs);
}

DofMap DofMap::identified(const std::vector<int>& representative,
                          const std::vector<int>& fixed_dofs) {
  DofMap map;
  const int n = static_cast<int>(representative.size());
  map.representative_ = representative;
  std::vector<bool> fixed(n, false);
  for (int dof : fixed_dofs) fixed[representative[dof]] = true;
  map.reduced_index_.assign(n, -1);
  for (int dof = 0; dof < n; ++dof) {
    if (representative[dof] == dof && !fixed[dof]) map.reduced_index_[dof] = map.free_count_++;
  }
  for (int dof = 0; dof < n; ++dof) {
    if (representative[dof] != dof) {
      map.has_identified_ = true;
      map.reduced_index_[dof] = map.reduced_index_[representative[dof]];
    }
  }
  map.build_entries(nullptr);
  return map;
}

DofMap DofMap::with_free_lattice(const std::vector<int>& representative,
                                 const std::vector<std::array<int, 2>>& lattice_offset,
                                 const std::vector<int>& fixed_dofs, const FreeLattice& lattice) {
  DofMap map = identified(representative, fixed_dofs);
  map.lattice_ = lattice;
  map.free_count_ += FreeLattice::kUnknowns;
  map.build_entries(&lattice_offset);
  return map;
}

void DofMap::build_entries(const std::vector<std::array<int, 2>>* lattice_offset) {
  const int first_lattice = lattice_index();
  for (auto& row : lattice_rows_) row.clear();
  if (lattice_) {
    for (int k = 0; k < 2; ++k) {
      for (int axis = 0; axis < 3; ++axis) {
        for (int u = 0; u < FreeLattice::kUnknowns; ++u) {
          const double w = lattice_->weight(k, axis, u);
          if (w != 0.0) lattice_rows_[3 * k + axis].push_back({first_lattice + u, w});
        }
      }
    }
  }
  entry_offsets_.assign(1, 0);
  entries_.clear();
  for (int dof = 0; dof < dof_count(); ++dof) {
    if (reduced_index_[dof] >= 0) entries_.push_back({reduced_index_[dof], 1.0});
    if (lattice_offset != nullptr) {
      const std::array<int, 2>& offset = (*lattice_offset)[dof / 3];
      for (int k = 0; k < 2; ++k) {
        if (offset[k] == 0) continue;
        for (const DofEntry& e : lattice_rows_[3 * k + dof % 3])
          entries_.push_back({e.index, offset[k] * e.weight});
      }
    }
    entry_offsets_.push_back(static_cast<int>(entries_.size()));
  }
}

Eigen::VectorXd DofMap::restrict_vector(const Eigen::VectorXd& full) const {
  Eigen::VectorXd reduced(free_count_);
  for (int dof = 0; dof < dof_count(); ++dof) {
    if (reduced_index_[dof] >= 0 && representative_[dof] == dof)
      reduced[reduced_index_[dof]] = full[dof];
  }
  if (lattice_) {
    // The gauge basis is orthonormal, so each lattice unknown is a projection.
    const LatticeVectors d = lattice_->read(full);
    const int first = lattice_index();
    reduced[first] = lattice_->basis[0].dot(d[0]);
    reduced[first + 1] = lattice_->basis[0].dot(d[1]);
    reduced[first + 2] = lattice_->basis[1].dot(d[1]);
  }
  return reduced;
}

Eigen::VectorXd DofMap::restrict_sum(const Eigen::VectorXd& full) const {
  Eigen::VectorXd reduced = Eigen::VectorXd::Zero(free_count_);
  if (!lattice_) {
    for (int dof = 0; dof < dof_count(); ++dof) {
      if (reduced_index_[dof] >= 0) reduced[reduced_index_[dof]] += full[dof];
    }
    return reduced;
  }
  for (int dof = 0; dof < dof_count(); ++dof) {
    for (const DofEntry& e : entries(dof)) reduced[e.index] += e.weight * full[dof];
  }
  return reduced;
}

void DofMap::add_reduced(const Eigen::VectorXd& reduced, Eigen::VectorXd& full) const {
  if (!lattice_) {
    for (int dof = 0; dof < dof_count(); ++dof) {
      if (reduced_index_[dof] >= 0) full[dof] += reduced[reduced_index_[dof]];
    }
    return;
  }
  for (int dof = 0; dof < dof_count(); ++dof) {
    double increment = 0.0;
    for (const DofEntry& e : entries(dof)) increment += e.weight * reduced[e.index];
    full[dof] += increment;
  }
}

Eigen::VectorXd DofMap::expand(const Eigen::VectorXd& reduced) const {
  Eigen::VectorXd full = Eigen::VectorXd::Zero(dof_count());
  add_reduced(reduced, full);
  return full;
}

}  // namespace modalfold
