#include "core/solve/upper_hessian_entries.h"

namespace modalfold {

Eigen::SparseMatrix<double> symmetric_from_upper(const std::vector<Eigen::Triplet<double>>& upper,
                                                 int n) {
  std::vector<Eigen::Triplet<double>> both;
  both.reserve(2 * upper.size());
  for (const Eigen::Triplet<double>& t : upper) {
    both.push_back(t);
    if (t.row() != t.col()) both.emplace_back(t.col(), t.row(), t.value());
  }
  Eigen::SparseMatrix<double> m(n, n);
  m.setFromTriplets(both.begin(), both.end());
  return m;
}

}  // namespace modalfold
