#pragma once
/// Modal folding (docs/model.md#extrapolation): change the rest strains along a blend of
/// strain-space modes, rest(c) = rest0 + c sum_i w_i eps_i, and follow the equilibrium x(c) =
/// argmin W(x; rest(c)) by continuation with a tangent predictor. Baselines on the same schedule:
/// linear extrapolation X + c u and nonlinear compliant modes (min W s.t. u^T M (x - X) = c).

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "core/common/status.h"
#include "core/contact/contact_potential.h"
#include "core/model/energy_split.h"
#include "core/model/free_lattice.h"
#include "core/solve/newton.h"
#include "core/solve/progress.h"

namespace modalfold {

class Sheet;
struct LinearModes;

enum class ExtrapolationMethod { kStrainSpace, kLinear, kCompliant };

struct ModeWeight {
  int mode = 0;  ///< index in the full spectrum, rigid modes included (docs/model.md#linear-modes)
  double weight = 1.0;
};

struct ExtrapolationRequest {
  std::vector<ModeWeight> modes;
  ExtrapolationMethod method = ExtrapolationMethod::kStrainSpace;
  /// Exactly one of the three ends the schedule: the largest coefficient; the measured
  /// largest fold angle max_e |theta_e(x)| of the last step in degrees, in (0, 180), with the
  /// steps spread evenly in measured angle (each placed by a bracketed secant search on c);
  /// or the largest linearised fold angle max_e |c (grad theta_e . u)| in degrees, with the
  /// steps spread evenly in c. The coefficient ends apply to every method; the measured
  /// angle to the strain-space and linear ones.
  std::optional<double> max_coefficient;
  std::optional<double> max_fold_angle_deg;
  std::optional<double> max_linearised_fold_angle_deg;
  /// How close the last step's measured angle must come to max_fold_angle_deg [deg], > 0.
  double fold_angle_tolerance_deg = 0.5;
  int steps = 10;
  /// Adaptive step control: halve a step whose solve fails, grow after easy steps.
  bool adaptive = true;
  double min_step_fraction = 1.0 / 1024.0;  ///< smallest step, as a fraction of a nominal step
  bool tangent_predictor = true;
  /// Whether sub-steps from a flat reference state start along the tangent too. Off the flat
  /// sheet the tangent is the linear mode, whose membrane stretch grows with the square of
  /// its amplitude and which Newton then spends most of its iterations removing; from the
  /// flat sheet itself the first step is 3.4x cheaper (measured, fold_bench: the first steps
  /// of modes 6-12 on the 40x40 sheet take 453 Newton iterations against 831, same minima).
  bool tangent_predictor_off_flat = false;
  /// Start each sub-step's solve from the same fold on the nested grid of half the cells
  /// where the sheet is a free regular grid large enough (coarse_start.h,
  /// docs/model.md#coarse-starts), until a solve from it does not converge.
  bool coarse_start = true;
  /// Escape saddle points along the direction of negative curvature (docs/model.md#stability).
  bool escape_saddles = true;
  /// Where the equilibrium branch ends (a limit point: no sub-step, however small, converges
  /// within the iteration limit), follow the descent to the next branch with a larger budget
  /// instead of failing; the step is marked `snapped`. Needs `adaptive`.
  bool snap_through = true;
  /// A sub-step at most this fraction of a nominal step whose solve still runs out of
  /// iterations is taken for a snap-through (the branch ends within it), in (0, 1]: smaller
  /// tells a snap from a too-long step more surely. A larger sub-step whose solve runs out of
  /// iterations is retried at this fraction at once (sub_step_retry.h).
  double snap_step_fraction = 1.0 / 8.0;
  NewtonOptions newton;
  /// The static solves' Newton method (the compliant method keeps its line search).
  NewtonMethod newton_method = NewtonMethod::kLineSearch;
  /// Self-contact (strain-space method): auto switches the barrier on only when needed.
  ContactOptions contact;
  /// Positions are kept in every step record when true (memory: 24 n bytes per step).
  bool keep_positions = true;
};

struct StepRecord {
  int step = 0;  ///< 1-based
  double coefficient = 0.0;
  EnergySplit energy;
  double max_in_plane_strain = 0.0;
  double displacement_norm = 0.0;   ///< ||x - X|| after both are centred at their centroid [m]
  double max_fold_angle_deg = 0.0;  ///< max |theta_e| over hinges of x
  /// The measured angle this step aimed at (a max_fold_angle_deg schedule); 0 otherwise.
  double aimed_fold_angle_deg = 0.0;
  int newton_iterations = 0;
  /// Newton iterations on the coarser grids of coarse starts (each a quarter or less of a
  /// fine one's unknowns), not counted in newton_iterations.
  int coarse_newton_iterations = 0;
  double residual = 0.0;       ///< nondimensional (NewtonOptions), 0 for linear
  double gradient_norm = 0.0;  ///< ||grad W|| on free DOFs [N]
  bool converged = false;
  bool stable = false;          ///< strict local minimum (reduced Hessian positive definite)
  bool escaped_saddle = false;  ///< a saddle was found and left for a lower minimum
  bool snapped = false;         ///< the branch ended here: the state snapped through to another
  bool contact_active = false;
  double min_distance = 0.0;  ///< closest non-adjacent primitive pair, if contact ran
  double seconds = 0.0;
  /// Of `seconds`, the wall time spent inside the contact term (its updates, energies,
  /// derivatives and step bounds); 0 without contact.
  double contact_seconds = 0.0;
  Eigen::VectorXd positions;  ///< 3n, centred at the centroid; empty unless kept
  /// The periodic lattice of this step (changes only under a free lattice); none without
  /// periodic conditions.
  std::optional<LatticeVectors> lattice_vectors;
};

struct ExtrapolationCallbacks {
  NewtonCallback on_iteration;                     ///< false cancels
  std::function<bool(const StepRecord&)> on_step;  ///< false cancels
};

struct ExtrapolationResult {
  std::vector<StepRecord> steps;
  Eigen::VectorXd rest_strain_direction;  ///< sum_i w_i eps_i
  double coefficient_per_degree = 0.0;    ///< schedule conversion used
  int total_newton_iterations = 0;
  int total_coarse_newton_iterations = 0;  ///< of coarse starts (StepRecord)
  bool completed = false;                  ///< reached the end of the schedule
  Status failure;                          ///< why it stopped early, when !completed
};

/// The request's own rules, which need neither the sheet nor its modes: at least one mode,
/// each listed once with a finite non-zero weight, exactly one schedule end, each end, the
/// tolerance, the step count and the smallest sub-step in range. Messages name the field
/// after `prefix` (`modes[1].mode: 7 listed twice (also modes[0])`). The service checks a
/// request with it before any work; extrapolate() checks it again, with the mode indices.
Status validate_extrapolation_request(const ExtrapolationRequest& request,
                                      std::string_view prefix = {});

/// Runs the request. Invalid mode indices or schedule → kInvalidArgument; cancellation →
/// kCancelled. A numerical failure part-way is NOT an error: the result holds the steps that
/// succeeded, completed = false and the failure status.
StatusOr<ExtrapolationResult> extrapolate(const Sheet& sheet, const LinearModes& modes,
                                          const ExtrapolationRequest& request,
                                          const ExtrapolationCallbacks& callbacks = {});

}  // namespace modalfold
