#pragma once
/// The reduced Hessian of the sheet plus an extra term's (contact's) entries: one upper
/// CSC matrix whose pattern is the sheet's pattern united with the reduced positions
/// (Pᵀ H P, row <= col) of the extra entries.
///
/// The extra term emits the upper triangle of its Hessian in full-DOF triplets
/// (extra_potential.h, upper_hessian_entries.h), in a deterministic order, the same order
/// whenever its stencils are the same. The merge remembers the triplets' (row, col) sequence
/// and, for each, the value slots it adds into: while the sequence repeats (the same contact
/// stencils, at any state), a merge is a copy of the sheet's values and a scatter-add, with
/// no triplet list of the sheet's Hessian, no sort and no allocation; the pattern is built
/// again only when the sequence changes. Values are summed in the order a triplet assembly of
/// [sheet entries, then each extra triplet's reduced images] sums them (bit-identical to
/// Eigen's setFromTriplets on that list); against Pᵀ H P of the full symmetric H, equal up to
/// that summation order.

#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "core/model/dof_map.h"

namespace modalfold {

class MergedHessian {
 public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  using Triplet = Eigen::Triplet<double>;

  /// sheet + Pᵀ extra P (upper triangle). `sheet` is reduced and upper; its pattern must be
  /// the same at every call (the assembler's); `extra` is the upper triangle of a symmetric
  /// matrix in full-DOF indices (an off-diagonal triplet stands for its mirror too).
  const Matrix& merge(const Matrix& sheet, const std::vector<Triplet>& extra, const DofMap& dofs);

  const Matrix& matrix() const { return merged_; }
  /// How many times a merge built the pattern (the first merge and every change of the
  /// extra triplets' sequence).
  int pattern_builds() const { return pattern_builds_; }

 private:
  bool same_sequence(const std::vector<Triplet>& extra) const;
  void build_pattern(const Matrix& sheet, const std::vector<Triplet>& extra, const DofMap& dofs);
  /// The extra triplets reduced to free DOFs (Pᵀ H P, row <= col), in triplet order, into
  /// contributions_ (their slots still unset): one buffer per contribution, not a second
  /// one for the build, which would hold 16 B more per contact entry.
  void reduce_extra(const std::vector<Triplet>& extra, const DofMap& dofs);
  /// The reduced contributions ordered by column (a stable counting sort), `n` columns.
  void sort_by_column(int n);

  /// One reduced contribution of an extra triplet: value slot += weight × triplet value.
  struct Contribution {
    std::int32_t triplet;
    std::int32_t slot;
    double weight;
  };

  Matrix merged_;
  std::vector<std::int64_t> sequence_;  ///< the extra triplets' (row, col), packed
  std::vector<Contribution> contributions_;
  std::vector<std::int32_t> sheet_slots_;  ///< the sheet's value k goes to slot sheet_slots_[k]
  int pattern_builds_ = 0;
  /// Work space of build_pattern, kept for its capacity.
  std::vector<std::int32_t> column_start_, by_column_, row_slot_, row_mark_, new_rows_;
  std::vector<int> outer_, inner_;
  std::vector<std::int32_t> reduced_row_, reduced_col_;
};

}  // namespace modalfold
