#pragma once
/// The cases of the speed/accuracy study, each run in its own process (forked_run.h):
/// (a) the 20 smallest modes and (b) mode 10 extrapolated to the state of a 90° maximum
/// fold angle on the coarsest sheet (kFoldTargetResolution), of the square sheet at one resolution,
/// bending model and quality preset; (c) the modes of the same sheet simply supported, against
/// analytic plate theory (plate_theory.h); plus the per-resolution timings of the building blocks
/// for the scaling table.

#include <Eigen/Core>
#include <string>

#include "bench/tradeoff/forked_run.h"
#include "bench/tradeoff/plate_theory.h"
#include "core/model/sheet_spec.h"
#include "modalfold/v1/scene.pb.h"

namespace modalfold::bench {

inline constexpr double kSheetSize = 0.2;      ///< side of the square sheet [m], as examples/
inline constexpr int kModeCount = 20;          ///< modes of case (a), rigid ones included
inline constexpr int kFoldMode = 10;           ///< mode of case (b), index in the full spectrum
inline constexpr double kFoldAngleDeg = 90.0;  ///< end of case (b)'s schedule, on the sheet below
/// Case (b) ends at one physical state on every mesh: the mass-norm amplitude at which mode
/// kFoldMode's linearised fold angle reaches kFoldAngleDeg on this (the study's coarsest)
/// sheet. A fold angle is a per-hinge quantity: for one smooth shape it halves with each
/// refinement, so "90° on every mesh" would compare ever tighter folds, not one fold
/// resolved ever better. The coarsest mesh sets it because it must still represent the state.
inline constexpr int kFoldTargetResolution = 10;
inline constexpr int kPlateModes = 10;  ///< flexible modes of case (c) compared

struct CaseKey {
  int resolution = 10;  ///< cells per side
  BendingModel bending = BendingModel::kHinge;
  v1::Quality quality = v1::QUALITY_BALANCED;
  /// Contact d̂ over the mean edge length for the fold; 0 = the preset's. d̂ is part of the
  /// energy, so a solver reference for another preset's fold must use that preset's d̂.
  double contact_activation_fraction = 0.0;
};

/// The d̂ fraction `key`'s fold uses (its own, or its preset's).
double contact_fraction_of(const CaseKey& key);

std::string bending_name(BendingModel bending);
std::string quality_name(v1::Quality quality);

/// Mode case result. vectors: 3n by kModeCount, each column of Euclidean norm 1.
struct ModesCase {
  bool ok = false;
  std::string error;
  double seconds = 0.0;       ///< process CPU time of compute_linear_modes
  double wall_seconds = 0.0;  ///< wall time of the same run
  double peak_mib = 0.0;
  int rigid_count = 0;
  int restarts = 0;
  Eigen::VectorXd eigenvalues;
  Eigen::MatrixXd vectors;
};

/// Extrapolation case result. positions: the last step's, centred (3n).
struct FoldCase {
  bool ok = false;
  std::string error;
  double seconds = 0.0;       ///< process CPU time of extrapolate() only (its modes come before)
  double wall_seconds = 0.0;  ///< wall time of the same run
  double peak_mib = 0.0;      ///< the whole process: sheet, its modes, the extrapolation
  bool completed = false;
  int newton_iterations = 0;
  int steps = 0;
  double max_in_plane_strain = 0.0;
  double max_fold_angle_deg = 0.0;
  Eigen::VectorXd positions;
};

/// Simply supported case result: the first kPlateModes flexible eigenvalues against the
/// analytic plate (plate_theory.h), mode by mode in eigenvalue order.
struct PlateCase {
  bool ok = false;
  std::string error;
  double seconds = 0.0;
  int rigid_count = 0;              ///< 0 expected: the pins hold every DOF on the boundary
  Eigen::VectorXd relative_error;   ///< signed (λ_h − λ) / λ, kPlateModes entries
  Eigen::VectorXd subspace_mac;     ///< against the analytic degenerate group's shapes
  double max_pair_splitting = 0.0;  ///< largest relative spread of an analytic pair
};

/// The analytic modes case (c) compares with (the paper's material, the square sheet).
std::vector<PlateMode> plate_reference();

/// Building blocks of one (resolution, bending) pair at the balanced preset [s each].
struct BlockTimes {
  bool ok = false;
  std::string error;
  double assembly = 0.0;       ///< energy + gradient + exact Hessian of a bent state
  double factorization = 0.0;  ///< numeric Cholesky of the rest-state Hessian
  double newton_iteration = 0.0;
};

ModesCase run_modes_case(const CaseKey& key);
FoldCase run_fold_case(const CaseKey& key);
PlateCase run_plate_case(const CaseKey& key);
BlockTimes run_block_times(int resolution, BendingModel bending);

}  // namespace modalfold::bench
