#pragma once
/// Linear vibration modes of a sheet at its rest state (docs/model.md#linear-modes): the smallest
/// eigenpairs of K u = lambda M u (lumped mass) or K u = lambda u (mass-free, as the
/// reference implementation does), by Spectra's shift-invert Lanczos with a CHOLMOD
/// factorization of K - sigma M. Rigid modes are counted from the spectrum, never assumed.
/// A flat sheet's out-of-plane and in-plane motions decouple at rest; each block is then
/// solved alone (ModeOptions::split_decoupled); the in-plane block's rigid motions are built
/// directly where its flexible modes are proven stiffer than every wanted one.

#include <Eigen/Core>
#include <vector>

#include "core/common/status.h"
#include "core/solve/progress.h"

namespace modalfold {

class Sheet;

enum class MassModel {
  kLumped,  ///< K u = lambda M u with M lumped (rho h A / 3 per vertex) [s^-2]
  kNone,    ///< K u = lambda u, the reference implementation's choice [N/m]
};

struct ModeOptions {
  int count = 20;  ///< eigenpairs wanted, including the rigid ones
  MassModel mass = MassModel::kLumped;
  double tolerance = 1e-10;  ///< Spectra's relative convergence tolerance
  int krylov_size = 0;       ///< Lanczos basis size; 0 = max(2 count + 1, count + 20)
  int max_restarts = 1000;
  /// An eigenvalue is rigid when |lambda| <= rigid_threshold * (trial Rayleigh quotient),
  /// or when it is within the eigen solve's round-off, ε ‖K‖∞ / min(m), of zero (that floor
  /// decides on very thin sheets); the quotient bounds the first flexible eigenvalue from
  /// above (see linear_modes.cpp). More rigid eigenvalues than 6 per connected component
  /// are a numerical failure: the flexible ones are not resolved.
  double rigid_threshold = 1e-6;
  /// Neighbouring eigenvalues closer than this (relative) form a degenerate group.
  double degeneracy_tolerance = 1e-6;
  int threads = 1;
  /// Solve the out-of-plane and in-plane blocks apart when the stiffness decouples them (a
  /// flat sheet at rest: exactly zero couplings); false solves the whole problem at once.
  bool split_decoupled = true;
};

struct LinearModes {
  MassModel mass = MassModel::kLumped;
  Eigen::VectorXd eigenvalues;  ///< ascending, rigid ones first
  Eigen::MatrixXd vectors;      ///< 3n by count, each column of Euclidean norm 1
  Eigen::VectorXd residuals;    ///< ||K u - lambda M u|| / ||K u|| per mode (M = I if none)
  int rigid_mode_count = 0;
  std::vector<std::vector<int>> degenerate_groups;  ///< index groups of (near-)equal eigenvalues
  double shift = 0.0;  ///< sigma used (of the out-of-plane block when split)
  int restarts = 0;    ///< Spectra iterations
  int factorizations = 0;
  /// 2 when the out-of-plane and in-plane blocks were solved apart (split_decoupled), else 1.
  int blocks = 1;
  /// True when the in-plane block's pairs are its three rigid motions, built directly, with
  /// its flexible modes proven to lie above the returned ones (no in-plane eigen solve).
  bool in_plane_rigid_only = false;
};

/// The most modes compute_linear_modes can return for the sheet: its free modal DOFs (pins,
/// mirror planes and vertices no face uses held) less one.
int max_mode_count(const Sheet& sheet);

/// Computes the `options.count` smallest eigenpairs at the sheet's reference state.
/// Fails with kNumericalFailure if fewer pairs converge than asked (the message says how many).
StatusOr<LinearModes> compute_linear_modes(const Sheet& sheet, const ModeOptions& options,
                                           const ModeCallback& progress = {});

}  // namespace modalfold
