#pragma once
/// SolverSettings (quality preset + overrides) resolved into core's solver options.

#include <string_view>

#include "core/common/status.h"
#include "core/contact/contact_potential.h"
#include "core/folding/extrapolation.h"
#include "core/modes/linear_modes.h"
#include "core/solve/newton.h"
#include "modalfold/v1/scene.pb.h"

namespace modalfold::scene {

/// Everything a quality preset decides. `modes.count` is left at its default: the caller
/// sets how many modes it wants.
struct QualitySettings {
  NewtonOptions newton;
  ModeOptions modes;
  int extrapolation_steps = 20;  ///< schedule steps when a request leaves them at 0
  /// Smallest adaptive extrapolation sub-step, as a fraction of a nominal step.
  double min_step_fraction = 1.0 / 1024.0;
  /// Contact d̂ as a fraction of the mean edge length, used when the scene leaves
  /// contact.activation_distance at 0 (see contact_options()).
  double contact_activation_fraction = 0.1;
  /// Extrapolation sub-steps may start from the fold on a nested coarser grid (coarse_start.h).
  bool coarse_start = true;
};

/// Applies the preset of `settings.quality` (unspecified = balanced), then every non-zero
/// field of `settings` on top. Expects validate_solver_settings() to have passed.
///
/// The preset table (the only place these numbers live; docs/tradeoff.md measures them):
///
///   setting                              draft    balanced  precise   override
///   Newton tolerance (x force scale)     1e-5     1e-8      1e-10     newton_tolerance
///   Newton max iterations                50       100       200       newton_max_iterations
///   Armijo constant                      1e-4     1e-4      1e-4      armijo
///   backtrack factor                     0.5      0.5       0.5       backtrack
///   line-search steps                    20       40        60        line_search_steps
///   eigen-solver tolerance               1e-6     1e-10     1e-12     eigen_tolerance
///   Krylov size (0 = max(2k+1, k+20))    0        0         0         krylov_size
///   extrapolation steps                  6        20        40        schedule.steps
///   min sub-step fraction                1/64     1/1024    1/4096    min_step_fraction
///   contact d̂ / mean edge length         0.1      0.1       0.05      contact.activation_distance
///
/// Why: draft and precise differ from balanced in how hard the solvers work (tolerances,
/// iteration and backtracking budgets) and in how finely the fold is followed (steps, the
/// smallest sub-step); the line-search constants only decide which steps are acceptable, so
/// they are the same. Balanced has 20 steps, not fewer: a fold can pass a point where several
/// equilibria exist, and the step decides which one it lands on. In the trade-off study the
/// hinge fold of mode 10 with 6 or 10 steps ended 18 % of the side away from the 20-step
/// answer at every resolution, while 20, 40 and 80 steps agree (20x20 sheet); precise takes
/// 40 to stay the finer reference. The Krylov size stays core's rule because the mode count is the
/// caller's: a fixed basis would be too small for many modes and wasteful for few. Precise
/// halves d̂ so that contact gaps are closer to touching. Every preset keeps core's
/// defaults for the rest (1 thread, exact Hessian, lumped mass, shift ladder).
QualitySettings resolve_quality(const v1::SolverSettings& settings);

/// Sets the extrapolation knobs of a quality on `request`: Newton options, smallest sub-step
/// and steps (a caller with its own step count sets it afterwards).
void apply_quality(const QualitySettings& quality, ExtrapolationRequest& request);

/// Contact options of a scene under a quality: the scene's own d̂ when it sets one,
/// otherwise the preset's fraction of the sheet's mean edge length, lowered below the
/// sheet's clearance at rest (default_activation_distance in contact_potential.h).
ContactOptions contact_options(const ContactOptions& scene_contact, const QualitySettings& quality,
                               const Sheet& sheet);

/// Checks ranges of every field; messages name `path` + field, e.g.
/// "solver.newton_tolerance: must be >= 0 (0 = preset), got -1".
Status validate_solver_settings(const v1::SolverSettings& settings, std::string_view path);

/// Wire mass model → core (unspecified = lumped).
MassModel to_core_mass(v1::MassModel mass);
/// Core mass model → wire, never unspecified.
v1::MassModel to_proto_mass(MassModel mass);
/// "lumped" | "none": the key of Session.cached_modes.
const char* mass_model_name(MassModel mass);

}  // namespace modalfold::scene
