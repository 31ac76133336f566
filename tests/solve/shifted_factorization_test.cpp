#include "core/solve/shifted_factorization.h"

#include <gtest/gtest.h>

#include <vector>

namespace modalfold {
namespace {

using Matrix = SparseCholesky::Matrix;

/// Upper triangle of the tridiagonal matrix with `diagonal` and off-diagonal `off`.
Matrix tridiagonal(const std::vector<double>& diagonal, double off) {
  const int n = static_cast<int>(diagonal.size());
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n; ++i) {
    entries.emplace_back(i, i, diagonal[i]);
    if (i + 1 < n) entries.emplace_back(i, i + 1, off);
  }
  Matrix m(n, n);
  m.setFromTriplets(entries.begin(), entries.end());
  m.makeCompressed();
  return m;
}

TEST(ShiftedFactorization, DefiniteMatrixFactorsUnshifted) {
  const Matrix h = tridiagonal({4.0, 4.0, 4.0, 4.0}, 1.0);
  SparseCholesky cholesky;
  cholesky.analyze(h);
  ShiftLadder ladder;
  EXPECT_EQ(factor_with_diagonal_shift(cholesky, h, NewtonOptions{}, ladder), 0.0);
  EXPECT_EQ(ladder.factorizations, 1);
  EXPECT_EQ(ladder.memory, 0.0);
  EXPECT_TRUE(cholesky.factorized());
}

TEST(ShiftedFactorization, IndefiniteMatrixGetsTheFirstShiftOnTheLadderThatFactors) {
  // Eigenvalues of diag(2, 2, -1, 2): the shift must exceed 1, i.e. relative to the mean
  // |diagonal| 7/4 it must exceed 4/7; the ×10 ladder from 1e-8 first passes that at 1.
  const Matrix h = tridiagonal({2.0, 2.0, -1.0, 2.0}, 0.0);
  SparseCholesky cholesky;
  cholesky.analyze(h);
  NewtonOptions options;
  options.initial_shift = 1e-8;
  ShiftLadder ladder;
  const double shift = factor_with_diagonal_shift(cholesky, h, options, ladder);
  EXPECT_DOUBLE_EQ(shift, 1.75);
  EXPECT_NEAR(ladder.memory, 1.0, 1e-12);
  EXPECT_EQ(ladder.factorizations, 1 + 9);  // unshifted, then 1e-8 ... 1
  // The next indefinite matrix starts a decade below the remembered shift.
  const int before = ladder.factorizations;
  EXPECT_DOUBLE_EQ(factor_with_diagonal_shift(cholesky, h, options, ladder), 1.75);
  EXPECT_EQ(ladder.factorizations - before, 1 + 2);  // unshifted, 0.1, 1
}

TEST(ShiftedFactorization, ReportsFailureBeyondTheLargestShift) {
  const Matrix h = tridiagonal({1.0, -1e9, 1.0}, 0.0);
  SparseCholesky cholesky;
  cholesky.analyze(h);
  NewtonOptions options;
  options.max_shift = 1.0;  // relative to the mean |diagonal| ~3.3e8: not enough
  ShiftLadder ladder;
  EXPECT_LT(factor_with_diagonal_shift(cholesky, h, options, ladder), 0.0);
}

}  // namespace
}  // namespace modalfold
