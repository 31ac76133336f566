#pragma once
/// Nonlinear compliant modes (Duenser et al. 2023), the second baseline of docs/model.md#baselines:
/// x(c) = argmin W(x) subject to aᵀ(x − X) = c with a = M u. Newton on the constraint's
/// tangent space: each step solves the KKT system through the Schur complement of the
/// factored Hessian, so a feasible start stays exactly feasible.

#include <Eigen/Core>

#include "core/model/sheet_assembler.h"
#include "core/solve/newton.h"
#include "core/solve/sparse_cholesky.h"

namespace modalfold {

class Sheet;

class CompliantSolver {
 public:
  /// `constraint` = a (3n).
  CompliantSolver(const Sheet& sheet, const Eigen::VectorXd& constraint,
                  const NewtonOptions& options);

  /// Newton from a feasible x0 with the reference rest strains.
  SolveResult solve(const Eigen::VectorXd& x0, const NewtonCallback& callback = {});

 private:
  const Sheet* sheet_;
  NewtonOptions options_;
  SheetAssembler assembler_;
  SparseCholesky cholesky_;
  Eigen::VectorXd constraint_;  ///< reduced
};

}  // namespace modalfold
