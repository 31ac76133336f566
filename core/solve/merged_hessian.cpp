#include "core/solve/merged_hessian.h"

#include <algorithm>

#include "core/solve/upper_hessian_entries.h"

namespace modalfold {
namespace {

std::int64_t packed(const Eigen::Triplet<double>& t) {
  return (static_cast<std::int64_t>(t.row()) << 32) | static_cast<std::uint32_t>(t.col());
}

}  // namespace

bool MergedHessian::same_sequence(const std::vector<Triplet>& extra) const {
  if (extra.size() != sequence_.size()) return false;
  for (size_t k = 0; k < extra.size(); ++k) {
    if (packed(extra[k]) != sequence_[k]) return false;
  }
  return true;
}

const MergedHessian::Matrix& MergedHessian::merge(const Matrix& sheet,
                                                  const std::vector<Triplet>& extra,
                                                  const DofMap& dofs) {
  const bool same_sheet = merged_.rows() == sheet.rows() &&
                          sheet_slots_.size() == static_cast<size_t>(sheet.nonZeros());
  if (pattern_builds_ == 0 || !same_sheet || !same_sequence(extra))
    build_pattern(sheet, extra, dofs);
  double* values = merged_.valuePtr();
  std::fill(values, values + merged_.nonZeros(), 0.0);
  const double* sheet_values = sheet.valuePtr();
  for (size_t k = 0; k < sheet_slots_.size(); ++k) values[sheet_slots_[k]] = sheet_values[k];
  for (const Contribution& c : contributions_)
    values[c.slot] += c.weight * extra[static_cast<size_t>(c.triplet)].value();
  return merged_;
}

void MergedHessian::reduce_extra(const std::vector<Triplet>& extra, const DofMap& dofs) {
  // The reduced contributions Pᵀ H P with row <= col, in triplet order. The triplets are the
  // upper triangle of a symmetric H (extra_potential.h): an off-diagonal one stands for its
  // mirror too, so its image is swapped into the upper triangle where the reduced indices
  // come out reversed, and counts twice where both DOFs are one unknown.
  contributions_.clear();
  reduced_row_.clear();
  reduced_col_.clear();
  // At most one contribution per triplet unless a free lattice's seam DOFs have several.
  contributions_.reserve(extra.size());
  reduced_row_.reserve(extra.size());
  reduced_col_.reserve(extra.size());
  sequence_.resize(extra.size());
  for (size_t k = 0; k < extra.size(); ++k) {
    const Triplet& t = extra[k];
    sequence_[k] = packed(t);
    const bool mirrored = t.row() != t.col();
    for (const DofEntry& r : dofs.entries(t.row())) {
      for (const DofEntry& q : dofs.entries(t.col())) {
        const UpperImage image = upper_image(r.index, q.index, mirrored);
        if (image.count == 0) continue;
        contributions_.push_back(
            {static_cast<std::int32_t>(k), -1, image.count * r.weight * q.weight});
        reduced_row_.push_back(image.row);
        reduced_col_.push_back(image.col);
      }
    }
  }
}

void MergedHessian::sort_by_column(int n) {
  // Contributions by column (a stable counting sort).
  column_start_.assign(static_cast<size_t>(n) + 1, 0);
  for (std::int32_t c : reduced_col_) ++column_start_[static_cast<size_t>(c) + 1];
  for (int j = 0; j < n; ++j) column_start_[j + 1] += column_start_[j];
  new_rows_.assign(column_start_.begin(), column_start_.end() - 1);  // fill cursors
  by_column_.resize(contributions_.size());
  for (size_t i = 0; i < contributions_.size(); ++i)
    by_column_[static_cast<size_t>(new_rows_[reduced_col_[i]]++)] = static_cast<std::int32_t>(i);
}

void MergedHessian::build_pattern(const Matrix& sheet, const std::vector<Triplet>& extra,
                                  const DofMap& dofs) {
  ++pattern_builds_;
  const int n = static_cast<int>(sheet.cols());
  reduce_extra(extra, dofs);
  sort_by_column(n);

  // Each column's rows: the sheet's, then the extra's that the sheet lacks, merged in order.
  const int* sheet_outer = sheet.outerIndexPtr();
  const int* sheet_inner = sheet.innerIndexPtr();
  row_mark_.assign(static_cast<size_t>(n), -1);
  row_slot_.resize(static_cast<size_t>(n));
  sheet_slots_.resize(static_cast<size_t>(sheet.nonZeros()));
  std::vector<int>& outer = outer_;
  std::vector<int>& inner = inner_;
  outer.assign(static_cast<size_t>(n) + 1, 0);
  inner.clear();
  inner.reserve(static_cast<size_t>(sheet.nonZeros()) + contributions_.size());
  for (int j = 0; j < n; ++j) {
    for (int p = sheet_outer[j]; p < sheet_outer[j + 1]; ++p) row_mark_[sheet_inner[p]] = j;
    new_rows_.clear();
    for (std::int32_t b = column_start_[j]; b < column_start_[j + 1]; ++b) {
      const std::int32_t row = reduced_row_[static_cast<size_t>(by_column_[b])];
      if (row_mark_[row] != j) {
        row_mark_[row] = j;
        new_rows_.push_back(row);
      }
    }
    std::sort(new_rows_.begin(), new_rows_.end());
    int p = sheet_outer[j];
    size_t e = 0;
    while (p < sheet_outer[j + 1] || e < new_rows_.size()) {
      const bool from_sheet =
          e == new_rows_.size() || (p < sheet_outer[j + 1] && sheet_inner[p] < new_rows_[e]);
      const int row = from_sheet ? sheet_inner[p] : new_rows_[e];
      const int slot = static_cast<int>(inner.size());
      if (from_sheet)
        sheet_slots_[static_cast<size_t>(p++)] = slot;
      else
        ++e;
      row_slot_[row] = slot;
      inner.push_back(row);
    }
    outer[static_cast<size_t>(j) + 1] = static_cast<int>(inner.size());
    for (std::int32_t b = column_start_[j]; b < column_start_[j + 1]; ++b) {
      Contribution& c = contributions_[static_cast<size_t>(by_column_[b])];
      c.slot = row_slot_[reduced_row_[static_cast<size_t>(by_column_[b])]];
    }
  }

  merged_.resize(n, n);
  merged_.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), merged_.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), merged_.innerIndexPtr());
}

}  // namespace modalfold
