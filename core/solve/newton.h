#pragma once
/// Static equilibrium by Newton's method on the exact Hessian with a CHOLMOD factorization,
/// a diagonal shift when the Hessian is indefinite, and Armijo backtracking.
/// Convergence is judged on free DOFs, with scale-free measures (see NewtonOptions).

#include <Eigen/Core>
#include <cstdint>
#include <functional>

#include "core/common/status.h"
#include "core/solve/progress.h"

namespace modalfold {

enum class HessianProjection {
  kNone,        ///< exact Hessian (default; keeps quadratic convergence)
  kPerElement,  ///< clamp each indefinite element Hessian to PSD (the reference's choice)
};

enum class NewtonMethod {
  /// The diagonal-shift ladder (shifted_factorization.h) and Armijo backtracking (default).
  kLineSearch,
  /// Trust region on the exact Hessian (trust_region.h; StaticSolver's constructor and
  /// ExtrapolationRequest::newton_method select it): the shifted step (H + μI)p = −g
  /// with ‖p‖ ≈ Δ, a direction of negative curvature where H is indefinite, Δ from the
  /// ratio of actual to predicted decrease, backtracking along a rejected step. Measured
  /// (fold_bench --trust-region): the first steps off the flat 40x40 sheet, modes 6-12, take
  /// 433 iterations against 831, the main job about the same (1500 against 1528), but mode
  /// 6's first step settles in a higher minimum (0.01110 J against 0.01045 J, 6.1 against
  /// 7.0 degrees): hence not the default.
  kTrustRegion,
  /// kLineSearch's step bent along the valley it follows (geodesic_acceleration.h): the
  /// curve x + αp + ½α²a, a the second-order correction of the Newton step p from two extra
  /// gradients and one back-solve, with Armijo backtracking along the curve. Measured
  /// (fold_bench --variant geodesic): the first steps off the flat 40x40 sheet, modes 6-12,
  /// take 408 iterations against 450, to the same minima; the main job 1475 against 1458,
  /// three of its four folds ending on other branches: hence not the default.
  kGeodesicAcceleration,
};

struct NewtonOptions {
  /// Converged when max |free-DOF force| <= tolerance * force_scale, with force_scale the
  /// sheet's characteristic bending force k_b / mean edge length, so the test means the same
  /// for any unit system or modulus.
  double tolerance = 1e-8;
  int max_iterations = 100;
  double armijo = 1e-4;    ///< sufficient-decrease constant
  double backtrack = 0.5;  ///< step shrink factor
  int max_line_search_steps = 40;
  /// Initial diagonal shift, relative to the mean |diagonal| of the Hessian, when the exact
  /// Hessian does not factor; grown x10 until it does, reset every iteration.
  double initial_shift = 1e-8;
  double max_shift = 1e6;
  HessianProjection projection = HessianProjection::kNone;
  /// kLineSearch's step and the continuation's tangent predictor taken along finite
  /// rotations (rotation_following_path.h) where the DOF map allows, not along the straight
  /// line; with it, a shifted step taken whole is lengthened while the energy falls. Off: the
  /// straight line search as before. Measured (fold_bench, off as variant "straight"): the
  /// main job 1457 → 673 Newton iterations, the first steps off the flat 40x40 sheet (modes
  /// 6-12) 446 → 207.
  bool follow_rotations = true;
  int threads = 1;
  /// The most a solve may hold in what only its states decide (solve_memory.h: the factor of
  /// a contact-merged Hessian and contact's Hessian entries), in bytes; 0 = no limit. Over
  /// it, the solve ends kMemoryExceeded before allocating them (StaticSolver says why).
  std::int64_t memory_limit_bytes = 0;
  /// Asked, when what only the states decide needs more than memory_limit_bytes, whether the
  /// solve may hold all it needs (`needed_bytes`, the limit's part included): OK lets it go
  /// on, an error saying why (the server's budget is full) ends it kMemoryExceeded. Unset:
  /// the limit is the most. Called on the solve's thread, at each such evaluation.
  std::function<Status(std::int64_t needed_bytes)> memory_grant;
};

enum class SolveStatus {
  kConverged,
  kStalled,
  kMaxIterations,
  kDiverged,
  kCancelled,
  kMemoryExceeded,  ///< over NewtonOptions::memory_limit_bytes; ends the whole computation
};
const char* solve_status_name(SolveStatus status);

struct SolveResult {
  SolveStatus status = SolveStatus::kStalled;
  Eigen::VectorXd positions;  ///< 3n
  int iterations = 0;
  double energy = 0.0;
  double residual = 0.0;       ///< nondimensional
  double gradient_norm = 0.0;  ///< [N]
  bool stable = false;         ///< exact reduced Hessian at the solution factors unshifted
  bool converged() const { return status == SolveStatus::kConverged; }
};

}  // namespace modalfold
