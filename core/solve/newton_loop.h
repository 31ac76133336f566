#pragma once
/// The Newton iteration shared by the static and the compliant solvers: evaluate, test
/// convergence, step, report. What differs between them (the force that must vanish, how the
/// step is found, what "stable" means at the solution) is a NewtonProblem's to say.

#include <Eigen/Core>

#include "core/solve/newton.h"
#include "core/solve/progress.h"

namespace modalfold {

/// The state at one iterate, as the convergence test and the progress report see it.
struct NewtonMeasures {
  double energy = 0.0;         ///< [J]
  double residual = 0.0;       ///< nondimensional: max force component / force scale
  double gradient_norm = 0.0;  ///< [N]
  /// The evaluation would need more memory than the solve may hold: the solve ends
  /// kMemoryExceeded at once.
  bool memory_exceeded = false;
};

/// One step's outcome; an accepted step's new state is the problem's candidate().
struct NewtonStep {
  bool accepted = false;
  bool stalled = false;
  bool diverged = false;  ///< the Hessian could not be factored, however shifted
  double step_length = 0.0;
  double shift = 0.0;
};

/// What a solver supplies to run_newton. Calls come in a fixed order each iteration:
/// evaluate(x), then settle() if converged, otherwise step(x, energy).
class NewtonProblem {
 public:
  virtual ~NewtonProblem() = default;
  /// Evaluates at x (keeping whatever step() needs: gradient, Hessian).
  virtual NewtonMeasures evaluate(const Eigen::VectorXd& x) = 0;
  /// At the converged x: whether the exact Hessian there is positive definite (the solver
  /// keeps that factorization for what follows the solve).
  virtual bool settle() = 0;
  /// One step from the last evaluated x, whose energy is `energy`.
  virtual NewtonStep step(const Eigen::VectorXd& x, double energy) = 0;
  /// The state an accepted step reached.
  virtual const Eigen::VectorXd& candidate() const = 0;
};

/// Newton from x0 until the residual is at most `residual_tolerance` (converged), the
/// iteration limit is reached, a step stalls or diverges, a measure turns non-finite, an
/// evaluation exceeds the solve's memory (kMemoryExceeded), or
/// the callback returns false (cancelled; it is called once per iteration that converged or
/// stepped).
SolveResult run_newton(NewtonProblem& problem, const Eigen::VectorXd& x0, double residual_tolerance,
                       int max_iterations, const NewtonCallback& callback);

}  // namespace modalfold
