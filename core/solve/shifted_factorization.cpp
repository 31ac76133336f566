#include "core/solve/shifted_factorization.h"

#include <algorithm>
#include <cmath>

namespace modalfold {

double mean_abs_diagonal(const SparseCholesky::Matrix& upper) {
  // In upper storage a column's diagonal entry, when present, is its last.
  double sum = 0.0;
  const int* outer = upper.outerIndexPtr();
  for (int c = 0; c < upper.outerSize(); ++c) {
    const int last = outer[c + 1] - 1;
    if (last >= outer[c] && upper.innerIndexPtr()[last] == c)
      sum += std::abs(upper.valuePtr()[last]);
  }
  return sum / static_cast<double>(std::max<Eigen::Index>(1, upper.cols()));
}

double factor_with_diagonal_shift(SparseCholesky& cholesky, const SparseCholesky::Matrix& upper,
                                  const NewtonOptions& options, ShiftLadder& ladder) {
  ++ladder.factorizations;
  if (cholesky.factorize(upper, 0.0)) return 0.0;
  const double diagonal_scale = mean_abs_diagonal(upper);
  const double start = std::max(ladder.memory / 10.0, options.initial_shift);
  for (double relative = start; relative <= options.max_shift; relative *= 10.0) {
    ++ladder.factorizations;
    const double shift = relative * diagonal_scale;
    if (cholesky.factorize(upper, shift)) {
      ladder.memory = relative;
      return shift;
    }
  }
  return -1.0;
}

}  // namespace modalfold
