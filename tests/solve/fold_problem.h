#pragma once
/// A small sheet folded by moving its rest angles along a strain-space mode: the equilibrium
/// the sheet solvers' tests compare methods on.

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "core/modes/strain_space_mode.h"
#include "core/solve/static_solver.h"
#include "support/sheets.h"

namespace modalfold::testing {

struct FoldProblem {
  Sheet sheet;
  Eigen::VectorXd rest;
  /// The flat sheet plus the linear mode (far from equilibrium: the membrane stretched).
  Eigen::VectorXd start;
  /// The flat sheet itself (the first step of a fold).
  Eigen::VectorXd flat;

  explicit FoldProblem(double fold_deg, int cells = 8, int mode = 0)
      : sheet(make_sheet(square_mesh(cells))) {
    const LinearModes modes = modes_of(sheet, 8 + mode);
    const Eigen::VectorXd u = modes.vectors.col(modes.rigid_mode_count + mode);
    const double rate = hinge_angle_rate(sheet, u).cwiseAbs().maxCoeff();
    const double c = fold_deg * (std::numbers::pi / 180.0) / rate;
    rest = sheet.reference_rest_strains() + c * strain_space_mode(sheet, u);
    flat = sheet.reference_positions();
    start = flat + c * u;
  }
};

/// `follow_rotations` false: kLineSearch along the straight step, the baseline the curved
/// steps were measured against.
inline SolveResult solve_with(const FoldProblem& problem, NewtonMethod method,
                              const Eigen::VectorXd& start, bool follow_rotations = true) {
  NewtonOptions options;
  options.max_iterations = 200;
  options.follow_rotations = follow_rotations;
  StaticSolver solver(problem.sheet, options, method);
  return solver.solve(start, problem.rest);
}

}  // namespace modalfold::testing
