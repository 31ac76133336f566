#pragma once
/// The diagonal-shift ladder of Newton's method on an indefinite exact Hessian: factor
/// H unshifted (keeps Newton quadratic wherever H is definite), else H + μI with μ relative
/// to the mean |diagonal| of H (its units, N/m), grown ×10 from NewtonOptions::initial_shift
/// up to max_shift.

#include "core/solve/newton.h"
#include "core/solve/sparse_cholesky.h"

namespace modalfold {

/// The ladder's state across the iterations of one solve.
struct ShiftLadder {
  /// Relative shift that last factored an indefinite Hessian (0: none yet). The next
  /// indefinite Hessian starts one decade below it instead of at the bottom, because every
  /// failed attempt costs a whole numeric factorization.
  double memory = 0.0;
  int factorizations = 0;
};

/// Mean |diagonal| of `upper` (upper storage): the scale of a relative shift [N/m].
double mean_abs_diagonal(const SparseCholesky::Matrix& upper);

/// Factors `upper` (+ μI) into `cholesky`, which must have analysed its pattern. Returns the
/// absolute shift μ used (0 when it factored unshifted), or −1 when even max_shift failed.
double factor_with_diagonal_shift(SparseCholesky& cholesky, const SparseCholesky::Matrix& upper,
                                  const NewtonOptions& options, ShiftLadder& ladder);

}  // namespace modalfold
