#pragma once
/// The design objective as a function of the parameters p = [c (m), r (6, if rigid)]
/// (docs/model.md#inverse-design, supplement Sec. 2, Eqs. 4–7): rest strains rest0 + sum_i c_i
/// eps_i, the equilibrium x(c) by Newton, the placement y = R(omega)(x_c - x̄_c) + x̄_c + t of the
/// fold x_c (x centred at the origin on a free sheet, see placement_of; x itself when pins or
/// mirror planes hold the sheet in place), the objective T(y), and dT/dp by the adjoint method:
///
///   b = restrict(dT/dx)            (free DOFs; fixed ones do not move with c)
///   H lambda = b                   one solve, with the factor Newton left at x(c)
///   dT/dc_i = -lambda . (d grad W / d rest · eps_i),   dT/dr from rigid_transform_pullback.
///
/// Holds the solver (factorization, pattern) and the warm start between evaluations.
/// The gradient is exact for the exact Hessian (NewtonOptions::projection = kNone, the
/// default); with per-element PSD projection it is an approximation.

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "core/design/design_job.h"
#include "core/solve/newton.h"
#include "core/solve/static_solver.h"

namespace modalfold {

class Sheet;
struct LinearModes;

struct DesignEvaluation {
  bool solved = false;  ///< the equilibrium converged (else nothing below is valid)
  SolveStatus solve_status = SolveStatus::kStalled;
  bool stable = false;  ///< x is a strict local minimum of W
  double objective = 0.0;
  Eigen::VectorXd gradient;     ///< dT/dp, parameter_count() values (empty if not asked)
  Eigen::VectorXd equilibrium;  ///< x(c), 3n
  Eigen::VectorXd positions;    ///< y, 3n
  double inside_fraction = 0.0;
};

class DesignProblem {
 public:
  /// `options` must have passed validate_design_options(); the problem keeps a reference to
  /// the sheet and to the options' objectives (both must outlive it).
  DesignProblem(const Sheet& sheet, const LinearModes& modes, const DesignOptions& options);
  DesignProblem(const DesignProblem&) = delete;
  DesignProblem& operator=(const DesignProblem&) = delete;

  int coefficient_count() const { return static_cast<int>(directions_.size()); }
  int parameter_count() const { return coefficient_count() + (options_->rigid_parameters ? 6 : 0); }
  /// Rest-strain direction eps_i of the i-th chosen mode (strain_count values).
  const Eigen::VectorXd& direction(int i) const { return directions_[i]; }
  /// max_e |grad theta_e . u_i| [rad per unit c_i]: how fast mode i folds the sheet.
  double fold_rate(int i) const { return fold_rates_[i]; }
  /// Distance [m] within which a vertex is on the target mesh.
  double target_tolerance() const { return target_tolerance_; }

  /// Rest strains rest0 + sum_i c_i eps_i.
  Eigen::VectorXd rest_strains(const Eigen::VectorXd& coefficients) const;

  /// Objective (and gradient) at p. The equilibrium starts from the warm start, so the design
  /// follows one branch of equilibria by continuation (no retry from the flat sheet: that is
  /// farther away, and would jump between branches). A failed solve is reported as
  /// solved = false, never as an error: the caller treats it as "step too long".
  DesignEvaluation evaluate(const Eigen::VectorXd& parameters, bool with_gradient = true);

  /// Starting positions (3n) of later solves; initially the reference positions.
  void set_warm_start(const Eigen::VectorXd& positions) { warm_start_ = positions; }
  /// Polled after every Newton iteration: true stops the solve (solve_status kCancelled,
  /// solved = false) and every later evaluation before it starts.
  void set_stop_requested(std::function<bool()> stop_requested) {
    stop_requested_ = std::move(stop_requested);
  }
  /// Whether an evaluation was stopped by stop_requested.
  bool stopped() const { return stopped_; }
  int equilibrium_solves() const { return equilibrium_solves_; }
  int newton_iterations() const { return newton_iterations_; }
  /// Evaluations that returned solved = false.
  int failed_evaluations() const { return failed_evaluations_; }

 private:
  /// lambda = H^-1 b at the last solve's state. Uses the solver's factor when the state is
  /// stable; at a saddle that factor is shifted, so the exact indefinite H is factored by LDL^T.
  Eigen::VectorXd adjoint_solve(const Eigen::VectorXd& x, const Eigen::VectorXd& rest,
                                const Eigen::VectorXd& rhs, bool stable);
  /// The fold x as the objective sees it (before the rigid placement): centred at the origin
  /// when the solver holds a central triangle only to remove rigid motion (a free sheet),
  /// as extrapolation reports its states; as solved when pins or mirror planes place it.
  Eigen::VectorXd placement_of(const Eigen::VectorXd& x) const;
  /// Whether the caller asks to stop now.
  bool stop_now() const { return stop_requested_ && stop_requested_(); }

  const Sheet* sheet_;
  const DesignOptions* options_;
  StaticSolver solver_;
  std::vector<Eigen::VectorXd> directions_;
  std::vector<double> fold_rates_;
  double target_tolerance_ = 0.0;
  bool centres_fold_ = false;  ///< see placement_of()
  Eigen::VectorXd warm_start_;
  std::function<bool()> stop_requested_;
  bool stopped_ = false;
  int equilibrium_solves_ = 0;
  int newton_iterations_ = 0;
  int failed_evaluations_ = 0;
};

}  // namespace modalfold
