#pragma once
/// The steps of compute_linear_modes (linear_modes.h), each a function of its own: check the
/// request, assemble the eigenproblem at rest, split it into the blocks a flat sheet decouples
/// into, solve each block by shift-invert Lanczos, pick the smallest pairs over the blocks, and
/// check them (residuals, rigid count), then group the degenerate ones.

#include <Eigen/Core>
#include <vector>

#include "core/common/status.h"
#include "core/model/sheet_assembler.h"
#include "core/modes/linear_modes.h"

namespace modalfold {

class Sheet;

/// The eigenproblem K u = lambda M u at the rest state, on the sheet's modal DOFs.
struct ModeProblem {
  SparseUpper stiffness;        ///< K, upper triangle
  Eigen::VectorXd mass;         ///< diagonal of M (ones for MassModel::kNone)
  double trial = 0.0;           ///< trial Rayleigh quotient, above the first flexible eigenvalue
  double stiffness_norm = 0.0;  ///< ‖K‖∞
  /// Round-off floor of a rigid eigenvalue, ε ‖K‖∞ / min(m): on a very thin sheet it rises
  /// above rigid_threshold × trial (bending falls as h² against the membrane).
  double rigid_noise = 0.0;
};

/// INVALID_ARGUMENT unless the sheet has at least 2 free modal DOFs and options.count is in
/// [1, max_mode_count(sheet)].
Status check_mode_request(const Sheet& sheet, const ModeOptions& options);

/// K, M and the bounds for a request that passed check_mode_request; kNumericalFailure when
/// no trial field has a positive Rayleigh quotient (a degenerate mesh).
StatusOr<ModeProblem> assemble_mode_problem(const Sheet& sheet, const ModeOptions& options);

/// ‖K‖∞ of the symmetric matrix whose upper triangle is `upper`: the largest absolute row sum.
double symmetric_infinity_norm(const SparseUpper& upper);

/// One block of the problem, solved on its own.
struct ModeBlock {
  std::vector<int> rows;  ///< its reduced DOFs, increasing
  SparseUpper stiffness;  ///< its principal submatrix of K; empty for a single block (K itself)
  Eigen::VectorXd mass;
  double trial = 0.0;  ///< its own trial quotient
};

/// The out-of-plane and in-plane blocks when the stiffness decouples them and
/// options.split_decoupled asks for it, else one block of every DOF.
StatusOr<std::vector<ModeBlock>> mode_blocks(const Sheet& sheet, const ModeProblem& problem,
                                             const ModeOptions& options);

/// The smallest eigenpairs of one block: values ascending, vectors as displacements in the
/// block's own DOF numbering.
struct BlockModes {
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
  double shift = 0.0;
  int restarts = 0;
  int factorizations = 0;
  int operations = 0;
  /// The factorization's fill-reducing order of the block's DOFs (empty if solved densely).
  std::vector<int> ordering;
};

/// Solves every block for enough pairs that the options.count smallest overall are among
/// them; adds the solves' restarts and factorizations to `modes`.
StatusOr<std::vector<BlockModes>> solve_mode_blocks(const Sheet& sheet, const ModeProblem& problem,
                                                    const std::vector<ModeBlock>& blocks,
                                                    const ModeOptions& options,
                                                    const ModeCallback& progress,
                                                    LinearModes& modes);

/// The `count` smallest pairs over the blocks into `modes` (eigenvalues ascending, ties in
/// block order; vectors on the sheet's 3n DOFs, unit norm, sign fixed by a pseudo-random
/// weight); kNumericalFailure when the blocks hold fewer.
Status pick_smallest_modes(const Sheet& sheet, const std::vector<ModeBlock>& blocks,
                           const std::vector<BlockModes>& solved, int count, LinearModes& modes);

/// Fills the residuals and the rigid count of `modes`; kNumericalFailure when a residual is
/// above what double precision explains or more eigenvalues are rigid than the sheet has
/// rigid motions.
Status check_modes(const Sheet& sheet, const ModeProblem& problem,
                   const std::vector<ModeBlock>& blocks, const ModeOptions& options,
                   LinearModes& modes);

/// Groups of consecutive indices from `first` on whose eigenvalues are within `tolerance`
/// (relative) of their predecessor; single indices are not listed.
std::vector<std::vector<int>> degenerate_groups(const Eigen::VectorXd& eigenvalues, int first,
                                                double tolerance);

}  // namespace modalfold
