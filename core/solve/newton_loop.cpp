#include "core/solve/newton_loop.h"

#include <cmath>

namespace modalfold {

SolveResult run_newton(NewtonProblem& problem, const Eigen::VectorXd& x0, double residual_tolerance,
                       int max_iterations, const NewtonCallback& callback) {
  SolveResult result;
  result.positions = x0;
  Eigen::VectorXd& x = result.positions;
  for (int iteration = 0;; ++iteration) {
    const NewtonMeasures measures = problem.evaluate(x);
    result.energy = measures.energy;
    result.residual = measures.residual;
    result.gradient_norm = measures.gradient_norm;
    result.iterations = iteration;
    if (measures.memory_exceeded) {
      result.status = SolveStatus::kMemoryExceeded;
      return result;
    }
    if (!std::isfinite(result.energy) || !std::isfinite(result.residual)) {
      result.status = SolveStatus::kDiverged;
      return result;
    }
    NewtonIterationInfo info{iteration, result.energy, result.residual, result.gradient_norm, 0.0,
                             0.0};
    if (result.residual <= residual_tolerance) {
      result.stable = problem.settle();
      result.status = SolveStatus::kConverged;
      if (callback && !callback(info)) result.status = SolveStatus::kCancelled;
      return result;
    }
    if (iteration >= max_iterations) {
      result.status = SolveStatus::kMaxIterations;
      return result;
    }
    const NewtonStep step = problem.step(x, result.energy);
    if (step.diverged) {
      result.status = SolveStatus::kDiverged;
      return result;
    }
    info.step_length = step.step_length;
    info.shift = step.shift;
    if (callback && !callback(info)) {
      result.status = SolveStatus::kCancelled;
      return result;
    }
    if (step.stalled) {
      result.status = SolveStatus::kStalled;
      return result;
    }
    if (step.accepted) x = problem.candidate();
  }
}

}  // namespace modalfold
