#pragma once
/// Sparse Cholesky of a symmetric matrix given by its upper triangle, with CHOLMOD behind a
/// private implementation: symbolic analysis once per pattern, numeric factorization as often
/// as the values change, many solves per factorization. "Not positive definite" is a normal
/// outcome reported to the caller (who may shift and retry), never an error.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/solve/column_groups.h"

namespace modalfold {

enum class CholeskyMethod {
  kAuto,  ///< CHOLMOD's own choice from the analysis (flops per nonzero); deterministic
  kSimplicial,
  kSupernodal,
};

enum class CholeskyOrdering {
  kAuto,  ///< CHOLMOD's default: AMD, and METIS too when AMD's fill is high
  /// METIS nested dissection alone: on a 2-D mesh's graph it fills less than AMD even where
  /// AMD's fill does not trigger CHOLMOD's own METIS trial, at a slower analysis.
  kNestedDissection,
};

class SparseCholesky {
 public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  /// `threads`: the BLAS threads of the supernodal factorization's dense kernels (values
  /// below 1 count as 1). Results are bit-identical for a given count.
  explicit SparseCholesky(CholeskyMethod method = CholeskyMethod::kAuto, int threads = 1,
                          CholeskyOrdering ordering = CholeskyOrdering::kAuto);
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  int threads() const;

  /// Columns that belong together (a mesh vertex's unknowns; empty: none). Where an analysis
  /// orders by nested dissection (kNestedDissection, or kAuto where AMD's factor would fill
  /// much: CHOLMOD's own test for trying METIS), METIS then orders the graph of the groups,
  /// each group's columns eliminated together, instead of the matrix's own graph: a third of
  /// the nodes and a ninth of the edges for a sheet's 3 DOFs per vertex, about the same fill
  /// (0.5 % less to 3 % more), in three quarters of the analysis time, two thirds of it
  /// where METIS alone is asked (a contact solve analyses its changing pattern at nearly
  /// every iteration). kAuto keeps AMD's order where it fills less.
  void set_column_groups(ColumnGroups groups);

  /// Symbolic analysis (fill-reducing ordering) of the pattern of `upper`.
  void analyze(const Matrix& upper);
  /// Symbolic analysis with the caller's fill-reducing order (`order[k]`: the column
  /// eliminated k-th), e.g. one computed for a related pattern; no ordering of its own.
  void analyze(const Matrix& upper, const std::vector<int>& order);
  bool analyzed() const;
  /// After analyze(): the fill-reducing order used, as `order` above; empty before.
  std::vector<int> ordering() const;
  /// Numeric factorization of upper + shift·I. Returns false when that matrix is not
  /// positive definite; the previous factor is then invalid.
  bool factorize(const Matrix& upper, double shift = 0.0);
  bool factorized() const;
  /// Solves with the last successful factorization; all NaN without one (or for a
  /// right-hand side of another size).
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) const;
  Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs) const;
  /// True if CHOLMOD chose (or was told to use) the supernodal factorization.
  bool supernodal() const;
  /// After analyze(): the values the numeric factor will store (a supernodal factor's
  /// relaxed supernodes' explicit zeros included), and its integer indices; 0 before.
  std::int64_t factor_values() const;
  std::int64_t factor_indices() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace modalfold
