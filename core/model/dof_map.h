#pragma once
/// Map from the 3n position DOFs to the unknowns q of a solve: x = x_fixed + P q.
///
/// Each DOF is free (an index in q), fixed (held at its current value), or identified with
/// another DOF. With a fixed lattice, periodic partners share one unknown: they move by the
/// same increments, so the offset between them — a lattice vector — stays what it was. With
/// a free lattice (free_lattice.h), the last 3 unknowns are the lattice's and a partner p of
/// r with lattice offset (i, j) moves by dx_p = dx_r + i da0 + j da1: a seam DOF has several
/// (unknown, weight) entries, every other DOF one of weight 1.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <vector>

#include "core/model/free_lattice.h"

namespace modalfold {

/// One column of a row of P: unknown `index` with `weight`.
struct DofEntry {
  int index = -1;
  double weight = 1.0;
};

class DofMap {
 public:
  /// Every DOF free (modes at rest).
  static DofMap all_free(int dof_count);
  /// The listed DOFs fixed, the rest free in increasing order.
  static DofMap with_fixed(int dof_count, const std::vector<int>& fixed_dofs);
  /// General form: representative[d] is the DOF that d is identified with (d itself when
  /// independent; a representative must be its own representative). Fixing a representative
  /// fixes its whole class.
  static DofMap identified(const std::vector<int>& representative,
                           const std::vector<int>& fixed_dofs);
  /// Identified DOFs plus the 3 lattice unknowns, last: `lattice_offset[v]` is vertex v's
  /// offset (i, j) from its representative vertex. Fixing a representative fixes its class up
  /// to the lattice: its partners still move with the lattice.
  static DofMap with_free_lattice(const std::vector<int>& representative,
                                  const std::vector<std::array<int, 2>>& lattice_offset,
                                  const std::vector<int>& fixed_dofs, const FreeLattice& lattice);

  int dof_count() const { return static_cast<int>(reduced_index_.size()); }
  int free_count() const { return free_count_; }
  /// Reduced index of a DOF's representative, or -1 if fixed. On a free-lattice map a seam
  /// DOF has more entries (entries()).
  int reduced_index(int dof) const { return reduced_index_[dof]; }
  bool has_identified_dofs() const { return has_identified_; }
  /// True when some DOF has an entry other than one of weight 1 (a free lattice).
  bool is_weighted() const { return lattice_.has_value(); }
  /// Row `dof` of P.
  std::span<const DofEntry> entries(int dof) const {
    return {entries_.data() + entry_offsets_[dof], entries_.data() + entry_offsets_[dof + 1]};
  }
  /// The free lattice, when the map has one.
  const std::optional<FreeLattice>& free_lattice() const { return lattice_; }
  /// Index of the first lattice unknown (free_count() − 3), or -1 without a free lattice.
  int lattice_index() const { return lattice_ ? free_count_ - FreeLattice::kUnknowns : -1; }
  /// Row of P for component `axis` of lattice vector k (empty without a free lattice).
  std::span<const DofEntry> lattice_entries(int k, int axis) const {
    const std::vector<DofEntry>& row = lattice_rows_[3 * k + axis];
    return {row.data(), row.data() + row.size()};
  }

  /// Left inverse of P: each unknown's value from its representative DOF (for fields and
  /// positions); the lattice unknowns from the lattice increment read off the partners.
  Eigen::VectorXd restrict_vector(const Eigen::VectorXd& full) const;
  /// Pᵀ v (for forces, gradients and masses).
  Eigen::VectorXd restrict_sum(const Eigen::VectorXd& full) const;
  /// full + P·reduced (fixed DOFs unchanged, identified DOFs get the same increment plus
  /// their lattice offset's share).
  void add_reduced(const Eigen::VectorXd& reduced, Eigen::VectorXd& full) const;
  Eigen::VectorXd expand(const Eigen::VectorXd& reduced) const;

 private:
  void build_entries(const std::vector<std::array<int, 2>>* lattice_offset);

  std::vector<int> reduced_index_;
  std::vector<int> representative_;
  std::vector<int> entry_offsets_;
  std::vector<DofEntry> entries_;
  std::optional<FreeLattice> lattice_;
  std::array<std::vector<DofEntry>, 6> lattice_rows_;
  int free_count_ = 0;
  bool has_identified_ = false;
};

}  // namespace modalfold
