#pragma once
/// Inverse design (docs/model.md#inverse-design, supplement Sec. 2): find modal coefficients c (and
/// optionally a rigid transform r = [rotation vector, translation]) so that the folded equilibrium
/// x(p) fits a target. Gradient by the adjoint method, optimisation by L-BFGS.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/solve/newton.h"

namespace modalfold {

class Sheet;
struct LinearModes;

/// How a vertex outside the sphere is penalised, with d_i^2 = |y_i - x_s|^2 - r_p^2 and r_p the
/// penalised radius (see SphereObjective::margin).
enum class SpherePenalty {
  /// T_i = max(0, d_i^2)^2 / r_p^2 (default). C^1, as L-BFGS assumes (its curvature pairs and
  /// Wolfe line search presume a differentiable objective); also well behaved when the
  /// target cannot be met (a smooth least-squares problem). Divided by r_p^2 to keep the
  /// paper's units [m^2]. Its gradient vanishes at the surface, so the optimiser approaches
  /// the surface from outside and stops on it (to ~1e-7 r measured): hence the margin.
  kSmooth,
  /// T_i = max(0, d_i^2), the paper's form (supplement Eq. 4). Only C^0: the gradient jumps
  /// from 2 (y_i - x_s) to 0 at the surface. The full-size push up to the surface carries the
  /// vertices across, so feasible targets end at T = 0 exactly (often in fewer iterations);
  /// an infeasible target leaves L-BFGS at a kink, where it may stop on a failed line search.
  kPaper,
};

/// Default inset of the penalised sphere or box (relative): far above where the smooth
/// penalty's optimiser stops (~1e-7 of the radius outside), far below any practical
/// tolerance (0.1 mm on a 10 cm sphere).
inline constexpr double kDefaultTargetMargin = 1e-3;

struct SphereObjective {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double weight = 1.0;
  SpherePenalty penalty = SpherePenalty::kSmooth;
  /// The penalty acts on the radius r_p = (1 - margin) r so that a converged design ends
  /// strictly inside r; inside_fraction always tests the true radius r. In [0, 1).
  double margin = kDefaultTargetMargin;
};
struct BoxObjective {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  double weight = 1.0;
  /// The penalty acts on the box shrunk by margin * (max - min) / 2 on every face (same reason
  /// as SphereObjective::margin); inside_fraction tests the true box. In [0, 1).
  double margin = kDefaultTargetMargin;
};
struct TargetMeshObjective {
  Eigen::VectorXd positions;  ///< 3n, same connectivity as the sheet
  double weight = 1.0;
  /// A vertex counts as on target (inside_fraction) within this distance [m];
  /// 0 = 1 % of the sheet's mean edge length.
  double inside_tolerance = 0.0;
};

struct DesignOptions {
  std::vector<int> modes;  ///< strain-space modes to combine (spectrum indices)
  std::optional<SphereObjective> sphere;
  std::optional<BoxObjective> box;
  std::optional<TargetMeshObjective> target_mesh;
  bool rigid_parameters = false;
  Eigen::VectorXd initial_coefficients;  ///< empty = zeros
  /// 6 values [rotation vector, translation]; empty = identity. Needs rigid_parameters.
  Eigen::VectorXd initial_rigid_parameters;
  int max_iterations = 100;
  double relative_objective_tolerance = 1e-10;  ///< stop: objective <= tol * initial
  double gradient_tolerance = 1e-10;            ///< stop: |grad| <= tol * initial |grad|
  NewtonOptions newton;
};

struct DesignIterationInfo {
  int iteration = 0;
  double objective = 0.0;
  double gradient_norm = 0.0;
  Eigen::VectorXd coefficients;
  Eigen::VectorXd rigid_parameters;  ///< 6 values when rigid parameters are on
  double inside_fraction = 0.0;      ///< fraction of vertices inside the target
  double elapsed_seconds = 0.0;
  int equilibrium_solves = 0;
};

struct DesignOutcome {
  Eigen::VectorXd coefficients;
  Eigen::VectorXd rigid_parameters;
  Eigen::VectorXd positions;  ///< 3n, with the rigid transform applied
  double objective = 0.0;
  double initial_objective = 0.0;
  double inside_fraction = 0.0;
  bool stable = false;  ///< the final equilibrium is a strict local minimum of W
  int iterations = 0;
  int equilibrium_solves = 0;
  int newton_iterations = 0;  ///< over all equilibrium solves
  /// Trial points whose equilibrium did not converge from the current iterate's; the line
  /// search rejected them and shortened the step.
  int failed_equilibria = 0;
  /// "objective_tolerance", "gradient_tolerance", "max_iterations", "already_satisfied"
  /// (initial objective 0) or "line_search_failed" (no step decreased the objective; the
  /// last accepted iterate is returned).
  std::string stop_reason;
  std::vector<DesignIterationInfo> history;
};

/// Validates the targets (finite centre, positive radius, box min < max, target mesh size),
/// then runs L-BFGS. The callback is called for the initial state (iteration 0) and after
/// every iteration; it returns false to cancel (kCancelled, no further iteration runs).
/// `stop_requested`, polled after every Newton iteration of every equilibrium solve (one
/// design iteration may take tens of solves), cancels as well when it returns true: the run
/// stops within one Newton iteration.
/// Note: the flat sheet (c = 0) is a stationary point of any objective whose gradient there
/// lies in the sheet's plane (bending moves vertices along the normal to first order); such
/// a run stops at once with "gradient_tolerance" — start it from small coefficients.
StatusOr<DesignOutcome> run_design(
    const Sheet& sheet, const LinearModes& modes, const DesignOptions& options,
    const std::function<bool(const DesignIterationInfo&)>& on_iteration = {},
    const std::function<bool()>& stop_requested = {});

}  // namespace modalfold
