#pragma once
/// The defaults and limits of a run, written once for the CLI, the scene library and the
/// server: what a scene's RunPlan (scene.proto) or a request leaves at 0, and the largest
/// values they accept. The fold-angle limits are core's (core/modes/strain_space_mode.h).

#include "core/modes/strain_space_mode.h"

namespace modalfold::scene {

/// RunPlan.mode_count = 0: linear modes computed, rigid ones included. Also the fewest modes
/// the server computes on demand, so that a later request for a nearby mode finds them.
inline constexpr int kDefaultModeCount = 20;
/// RunPlan.fold_modes empty: the first this many flexible modes are folded.
inline constexpr int kDefaultFoldModes = 4;
/// RunPlan.max_fold_angle_deg = 0 and a Schedule without an end: the measured largest fold
/// angle of the last step [deg].
inline constexpr double kDefaultMaxFoldAngleDeg = 90.0;
/// RunPlan.steps = 0: steps of each fold of a run.
inline constexpr int kDefaultRunSteps = 10;
/// Largest RunPlan.steps and Schedule.steps: far beyond any useful schedule, small enough
/// that a typo cannot ask for a day of solves.
inline constexpr int kMaxSteps = 10000;
/// RunPlan and Schedule fold_angle_tolerance_deg = 0: how close the last step's measured
/// angle must come to the angle asked [deg].
inline constexpr double kDefaultFoldAngleToleranceDeg = 0.5;
/// DesignSpec.max_iterations = 0, and its largest value.
inline constexpr int kDefaultDesignIterations = 100;
inline constexpr int kMaxDesignIterations = 100000;

}  // namespace modalfold::scene
