#pragma once
/// Static equilibrium of a sheet for given rest strains: x* = argmin W(x; rest), over the
/// sheet's free DOFs (pins or rigid-motion elimination held at their current values).
/// Owns the assembler and the factorization, so the pattern is analysed once and the last
/// Hessian's factor can serve sensitivities (dx/dc = −H⁻¹ ∂f/∂c) without refactoring.

#include <Eigen/Core>
#include <optional>

#include "core/model/sheet_assembler.h"
#include "core/solve/extra_potential.h"
#include "core/solve/merged_hessian.h"
#include "core/solve/newton.h"
#include "core/solve/newton_loop.h"
#include "core/solve/rotation_following_path.h"
#include "core/solve/shifted_factorization.h"
#include "core/solve/sparse_cholesky.h"

namespace modalfold {

class Sheet;

/// Forces below this fraction of the membrane force scale are round-off of the membrane
/// stresses (a few hundred ulps); on very thin sheets the bending-relative tolerance can ask
/// for less than that, and the floor keeps such a request attainable.
inline constexpr double kRoundOffFloor = 1e-13;
/// That floor as a residual (force / the sheet's force scale): solves converge at
/// max(tolerance, this).
double round_off_residual_floor(const Sheet& sheet);

class StaticSolver {
 public:
  StaticSolver(const Sheet& sheet, const NewtonOptions& options,
               NewtonMethod method = NewtonMethod::kLineSearch);

  const NewtonOptions& options() const { return options_; }

  /// Adds a state-dependent term (contact) to every later solve; nullptr removes it. Not owned.
  void set_extra_potential(ExtraPotential* potential) { extra_ = potential; }
  ExtraPotential* extra_potential() const { return extra_; }
  const SheetAssembler& assembler() const { return assembler_; }

  /// Newton from x0 (3n). The result's `stable` says whether the exact reduced Hessian at the
  /// solution is positive definite; afterwards factor() holds that Hessian's factorization
  /// (or a shifted one when the solution is a saddle).
  /// `max_iterations` > 0 overrides the options' limit for this solve only.
  SolveResult solve(const Eigen::VectorXd& x0, const Eigen::VectorXd& rest_strains,
                    const NewtonCallback& callback = {}, int max_iterations = 0);

  /// dx/dc for rest strains moving along `direction`, at the state of the last solve (3n,
  /// zero on fixed DOFs): dx/dc = −H⁻¹ (d∇W/d rest · direction).
  Eigen::VectorXd rest_strain_sensitivity(const Eigen::VectorXd& x,
                                          const Eigen::VectorXd& direction);

  /// The point at `alpha` along the full step `step` (3n) from x: through finite rotations
  /// where options().follow_rotations holds and the DOF map allows (rotation_following_path.h),
  /// else x + alpha·step.
  void follow_step(const Eigen::VectorXd& x, const Eigen::VectorXd& step, double alpha,
                   Eigen::VectorXd& out);
  /// True when follow_step leaves the straight line.
  bool follows_rotations();

  /// Solves H y = rhs (reduced) with the factorization of the last solve's final Hessian.
  Eigen::VectorXd solve_last_hessian(const Eigen::VectorXd& rhs) const;

  /// After a solve that returned an unstable state: a unit direction (3n) of negative
  /// curvature of the reduced Hessian and its Rayleigh quotient, by inverse iteration on the
  /// shifted factorization. Returns false if no negative curvature is found.
  bool negative_curvature_direction(Eigen::VectorXd& direction, double& curvature);

  int factorizations() const { return ladder_.factorizations; }

  /// Why the last solve ended kMemoryExceeded (kResourceExhausted, naming the factor, the
  /// contact entries and the limit); OK otherwise.
  const Status& memory_failure() const { return memory_failure_; }

 private:
  /// Elastic evaluation plus the extra potential when it is active; the Hessian returned is
  /// the elastic pattern's or, with the extra term, a combined matrix (re-analysed when its
  /// pattern changes). With the extra term's entries or the new factor over the memory
  /// limit, memory_failure_ says so and the Hessian is not to be factored.
  const SparseUpper& evaluate_total(const Eigen::VectorXd& x, const Eigen::VectorXd& rest,
                                    bool derivatives, Evaluation& out);
  double total_energy(const Eigen::VectorXd& x, const Eigen::VectorXd& rest);
  /// The free-DOF force at `state` (elastic + extra), kept in trial_evaluation_.
  const Eigen::VectorXd& total_gradient(const Eigen::VectorXd& state, const Eigen::VectorXd& rest);
  /// Whether the force at `candidate` (elastic + extra) is below `max_force` (max |component|).
  bool reduces_force(const Eigen::VectorXd& candidate, const Eigen::VectorXd& rest,
                     double max_force);

  /// The solve's Newton problem (newton_loop.h) over this solver's state.
  class Iteration;
  /// One iteration's step from x (energy, gradient in evaluation_, `hessian`); an accepted
  /// step leaves the new state in candidate_.
  NewtonStep line_search_step(const Eigen::VectorXd& x, const Eigen::VectorXd& rest,
                              const SparseUpper& hessian, double energy);
  NewtonStep trust_region_step(const Eigen::VectorXd& x, const Eigen::VectorXd& rest,
                               const SparseUpper& hessian, double energy);

  const Sheet* sheet_;
  NewtonOptions options_;
  NewtonMethod method_;
  SheetAssembler assembler_;
  SparseCholesky cholesky_;
  Evaluation evaluation_;
  ExtraPotential* extra_ = nullptr;
  MergedHessian combined_;  ///< elastic + extra Hessian, when the extra term is active
  /// The extra term's Hessian entries, kept between iterations so that their capacity is
  /// reused (tens of MB once many contacts are active: fresh pages cost more than filling).
  std::vector<Eigen::Triplet<double>> extra_entries_;
  std::vector<int> analysed_outer_, analysed_inner_;
  const SparseUpper* current_hessian_ = nullptr;
  Status memory_failure_;  ///< of the last evaluation (solve_memory.h)
  double last_shift_ = 0.0;
  ShiftLadder ladder_;  ///< its memory is reset by every solve
  Evaluation trial_evaluation_;
  Eigen::VectorXd candidate_;
  /// Built at the first use (follow_step): most solvers of a sheet never need it.
  std::optional<RotationFollowingPath> rotation_path_;
  /// The trust region: its radius [m] (Euclidean, free DOFs) carries across iterations and
  /// solves (continuation sub-steps ask similar steps), as does the last indefinite
  /// Hessian's shift, where the next indefinite one starts its search.
  double initial_radius_;
  double radius_;
  double region_shift_ = 0.0;
};

}  // namespace modalfold
