#pragma once
/// Progress reporting and cancellation shared by every long computation in core.
/// A callback returns false to ask the computation to stop; the computation then returns
/// a kCancelled status at the next check (within one Newton or Lanczos iteration).

#include <functional>

namespace modalfold {

/// One Newton iteration of a static solve.
struct NewtonIterationInfo {
  int iteration = 0;
  double energy = 0.0;         ///< [J]
  double residual = 0.0;       ///< nondimensional: max free-DOF force / force scale
  double gradient_norm = 0.0;  ///< Euclidean norm of the free-DOF gradient [N]
  double step_length = 0.0;    ///< line-search factor accepted
  double shift = 0.0;          ///< diagonal shift added to factor the Hessian (0 if none)
  /// Whose iteration it is: 0 the fold's own grid; k >= 1 the k-th nested coarser grid of a
  /// coarse start (docs/model.md#coarse-starts), whose energy is that grid's fold's.
  int coarse_level = 0;
};

using NewtonCallback = std::function<bool(const NewtonIterationInfo&)>;

/// Coarse phases of a mode computation.
enum class ModePhase { kAssemble, kFactorize, kEigensolve, kDone };
struct ModeProgress {
  ModePhase phase = ModePhase::kAssemble;
  int iterations = 0;  ///< restarts of the eigen solver so far (kEigensolve)
};
using ModeCallback = std::function<bool(const ModeProgress&)>;

}  // namespace modalfold
