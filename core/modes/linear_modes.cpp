#include "core/modes/linear_modes.h"

#include <Spectra/SymEigsShiftSolver.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>

#include "core/model/sheet.h"
#include "core/model/sheet_assembler.h"
#include "core/modes/in_plane_rigid_modes.h"
#include "core/modes/linear_mode_steps.h"
#include "core/solve/sparse_cholesky.h"

namespace modalfold {
namespace {

/// The shift sits at −kShiftFraction × the trial Rayleigh quotient: below zero so that
/// K − σM is positive definite despite the rigid null space, and of the order of the first
/// flexible eigenvalues so that they converge quickly.
constexpr double kShiftFraction = 0.1;
/// The shift is taken again from the first flexible eigenvalue found when the trial quotient
/// exceeds it by more than this: the inverted operator then separates the rigid modes from
/// it by less than a factor 1 + 1 / kShiftFraction / kShiftRetryRatio = 2. On the flat
/// squares the quotient is 2–3 times the first flexible eigenvalue.
constexpr double kShiftRetryRatio = 10.0;
/// Bending/membrane force ratio (~ h² / 12 l²) below which bending drowns in the round-off
/// of the membrane stiffness: on the 20×20 sheet 3e-12 (0.1 µm) still resolves its modes
/// and 3e-13 does not.
constexpr double kResolvableBendingRatio = 1e-12;
/// Rigid eigenvalues' round-off bound, in units of ε ‖K‖∞ / min(m): a symmetric eigen
/// solve fixes eigenvalues only to about ε ‖M^-1/2 K M^-1/2‖, and that norm is at most
/// ‖K‖∞ / min(m). Measured on the 20×20 sheet from 3 µm to 0.1 µm: 0.003-0.03 of it.
constexpr double kRigidNoiseFactor = 1.0;
/// Rigid motions of one connected component in space.
constexpr int kRigidMotionsPerComponent = 6;
/// Extra eigenpairs computed beyond those asked for: Lanczos converges the last wanted pairs
/// slowest, and the guard lets every returned pair reach the tolerance.
constexpr int kGuardModes = 4;
/// Largest block solved densely when Lanczos cannot hold the request (count + guard modes
/// close to the block's size, e.g. every mode of a small sheet): a dense symmetric
/// eigensolve costs O(n³) time and n² memory, a few seconds and ~100 MB here.
constexpr int kDenseMaxDofs = 4000;
/// Largest eigen residual ||K u - lambda M u|| / ||K u|| a returned mode may have, unless
/// double precision cannot do better (below): a residual this large means the solve did not
/// resolve the pair (a membrane too ill-conditioned: Poisson's ratio within 1e-10 of -1 gave
/// residuals near 1).
constexpr double kMaxEigenResidual = 1e-6;
/// Converged pairs sit at the round-off floor of evaluating the residual itself,
/// ε || |K| |u| || / ||K u|| (measured: 0.5 to 2 times it, from 1e-11 on the 20x20 sheet to
/// 1.5e-6 on 400x400, growing as (cells / thickness)² with the membrane-to-bending ratio).
/// A residual within this factor of that floor is as resolved as double precision allows.
constexpr double kResidualRoundOffFactor = 100.0;
/// Progress is reported every this many operator applications.
constexpr int kProgressEvery = 10;

/// Thrown from inside Spectra's iteration when the caller cancels; caught in
/// compute_linear_modes on the same thread, never beyond it.
struct ModeComputationCancelled {};

/// Shift-invert operator of the mass-scaled problem A = M^{-1/2} K M^{-1/2}:
/// (A − σI)⁻¹ y = M^{1/2} (K − σM)⁻¹ M^{1/2} y, with (K − σM) factored by CHOLMOD.
class MassScaledShiftInvert {
 public:
  using Scalar = double;

  /// `operation_offset`: operations of earlier blocks, so that progress counts on.
  /// `threads`: the factorization's BLAS threads.
  MassScaledShiftInvert(const SparseUpper& stiffness, const Eigen::VectorXd& mass,
                        const ModeCallback& progress, int operation_offset, int threads)
      : stiffness_(stiffness),
        mass_sqrt_(mass.cwiseSqrt()),
        mass_(mass),
        progress_(progress),
        operation_offset_(operation_offset),
        cholesky_(CholeskyMethod::kAuto, threads, CholeskyOrdering::kNestedDissection) {
    shifted_ = stiffness_;
    for (int c = 0; c < stiffness_.outerSize(); ++c) {
      diagonal_slots_.push_back(stiffness_.outerIndexPtr()[c + 1] - 1);  // upper: diagonal is last
    }
    cholesky_.analyze(shifted_);
  }

  Eigen::Index rows() const { return stiffness_.rows(); }
  Eigen::Index cols() const { return stiffness_.cols(); }

  void set_shift(double sigma) {
    std::copy(stiffness_.valuePtr(), stiffness_.valuePtr() + stiffness_.nonZeros(),
              shifted_.valuePtr());
    for (int c = 0; c < static_cast<int>(diagonal_slots_.size()); ++c) {
      shifted_.valuePtr()[diagonal_slots_[c]] -= sigma * mass_[c];
    }
    ++factorizations_;
    factored_ = cholesky_.factorize(shifted_, 0.0);
  }
  bool factored() const { return factored_; }
  int factorizations() const { return factorizations_; }
  int operations() const { return operations_; }
  std::vector<int> ordering() const { return cholesky_.ordering(); }

  void perform_op(const double* x_in, double* y_out) const {
    ++operations_;
    if (progress_ && operations_ % kProgressEvery == 0 &&
        !progress_(ModeProgress{ModePhase::kEigensolve, operation_offset_ + operations_})) {
      throw ModeComputationCancelled{};
    }
    const Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    y = mass_sqrt_.cwiseProduct(cholesky_.solve(Eigen::VectorXd(mass_sqrt_.cwiseProduct(x))));
  }

 private:
  const SparseUpper& stiffness_;
  Eigen::VectorXd mass_sqrt_;
  Eigen::VectorXd mass_;
  const ModeCallback& progress_;
  int operation_offset_;
  SparseUpper shifted_;
  std::vector<int> diagonal_slots_;
  SparseCholesky cholesky_;
  bool factored_ = false;
  int factorizations_ = 0;
  mutable int operations_ = 0;
};

/// Smallest Rayleigh quotient uᵀKu / uᵀMu over the smooth trial fields u = |X − X̄|² e_k (and a
/// pseudo-random field),
/// made M-orthogonal to rigid motion: an upper bound of the first flexible eigenvalue that
/// scales with the problem (units, modulus, thickness, mesh size) and fixes the shift.
/// With `in_block`, the fields and rigid motions are cut to the reduced DOFs it marks: the
/// bound for that block of a decoupled stiffness.
double trial_rayleigh_quotient(const Sheet& sheet, const DofMap& dofs, const SparseUpper& K,
                               const Eigen::VectorXd& mass,
                               const std::vector<char>* in_block = nullptr) {
  const Eigen::VectorXd& X = sheet.reference_positions();
  const int n = sheet.vertex_count();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int v = 0; v < n; ++v) centroid += X.segment<3>(3 * v);
  centroid /= n;
  Eigen::MatrixXd R = rigid_basis(sheet, dofs);
  auto cut = [&](auto&& field) {
    if (in_block == nullptr) return;
    for (Eigen::Index k = 0; k < field.size(); ++k) {
      if (!(*in_block)[k]) field[k] = 0.0;
    }
  };
  for (int k = 0; k < R.cols(); ++k) cut(R.col(k));
  const Eigen::MatrixXd MR = mass.asDiagonal() * R;
  const Eigen::MatrixXd gram = R.transpose() * MR;
  const auto gram_solver = gram.completeOrthogonalDecomposition();
  double best = std::numeric_limits<double>::infinity();
  // Three smooth fields, and a fixed pseudo-random one as the fallback for meshes on which
  // the smooth fields are rigid (a single quad: all corners equidistant from the centroid).
  for (int k = 0; k < 4; ++k) {
    Eigen::VectorXd full = Eigen::VectorXd::Zero(3 * n);
    for (int v = 0; v < n; ++v) {
      if (k < 3) {
        full[3 * v + k] = (X.segment<3>(3 * v) - centroid).squaredNorm();
      } else {
        for (int a = 0; a < 3; ++a) full[3 * v + a] = std::sin(1.0 + 12.9898 * (3 * v + a));
      }
    }
    Eigen::VectorXd u = dofs.restrict_vector(full);
    cut(u);
    u -= R * gram_solver.solve(MR.transpose() * u);
    const double denominator = u.dot(mass.cwiseProduct(u));
    if (!(denominator > 0.0)) continue;
    const double quotient = u.dot(K.selfadjointView<Eigen::Upper>() * u) / denominator;
    if (quotient > 0.0) best = std::min(best, quotient);
  }
  return best;
}

/// All eigenpairs of M^{-1/2} K M^{-1/2}, densely, for blocks too small for Lanczos.
StatusOr<BlockModes> solve_block_dense(const SparseUpper& K, const Eigen::VectorXd& mass,
                                       double shift, int count) {
  const Eigen::VectorXd inverse_sqrt = mass.cwiseSqrt().cwiseInverse();
  const Eigen::SparseMatrix<double> full = K.selfadjointView<Eigen::Upper>();
  const Eigen::MatrixXd scaled =
      inverse_sqrt.asDiagonal() * Eigen::MatrixXd(full) * inverse_sqrt.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(scaled);
  if (solver.info() != Eigen::Success)
    return numerical_failure("modes: the dense eigensolve did not converge");
  const int kept = std::min(count, static_cast<int>(scaled.rows()));
  BlockModes block;
  block.shift = shift;
  block.values = solver.eigenvalues().head(kept);  // ascending
  block.vectors = inverse_sqrt.asDiagonal() * solver.eigenvectors().leftCols(kept);
  return block;
}

/// Shift-invert Lanczos on K u = λ M u for the `count` smallest pairs (dense for a block too
/// small to hold them and their guard); `trial` bounds the first flexible eigenvalue.
StatusOr<BlockModes> solve_block(const SparseUpper& K, const Eigen::VectorXd& mass, double trial,
                                 int count, const ModeOptions& options,
                                 const ModeCallback& progress, int operation_offset) {
  const int n = static_cast<int>(K.rows());
  const double sigma = -kShiftFraction * trial;
  // A block small enough to solve densely needs no shift and no Krylov basis: it is solved so
  // where Lanczos cannot hold the request, and where Lanczos fails (on a tiny sheet, two
  // triangles, the shift is below the round-off of K and K - sigma M does not factor).
  auto dense_instead_of = [&](Status failure) -> StatusOr<BlockModes> {
    if (n <= kDenseMaxDofs) return solve_block_dense(K, mass, sigma, count);
    return failure;
  };
  if (count + kGuardModes > n - 2 && n <= kDenseMaxDofs)
    return solve_block_dense(K, mass, sigma, count);
  MassScaledShiftInvert op(K, mass, progress, operation_offset, options.threads);
  const int wanted = std::min(count + kGuardModes, n - 2);
  const int ncv = std::min(n, options.krylov_size > 0 ? std::max(options.krylov_size, wanted + 2)
                                                      : std::max(2 * wanted + 1, wanted + 20));
  BlockModes block;
  block.shift = sigma;
  Spectra::SymEigsShiftSolver<MassScaledShiftInvert> eigs(op, wanted, ncv, sigma);
  if (!op.factored()) {
    std::ostringstream message;
    message << "modes: K - sigma M is not positive definite at sigma = " << sigma;
    return dense_instead_of(numerical_failure(message.str()));
  }
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, options.max_restarts, options.tolerance,
               Spectra::SortRule::SmallestAlge);
  block.restarts = static_cast<int>(eigs.num_iterations());
  block.factorizations = op.factorizations();
  block.operations = op.operations();
  block.ordering = op.ordering();
  if (eigs.info() != Spectra::CompInfo::Successful) {
    const int converged = static_cast<int>(eigs.eigenvalues().size());
    return dense_instead_of(numerical_failure(
        "modes: only " + std::to_string(converged) + " of " + std::to_string(wanted) +
        " eigenpairs converged in " + std::to_string(block.restarts) +
        " restarts (raise krylov_size or max_restarts, or loosen the tolerance)"));
  }
  const Eigen::VectorXd values = eigs.eigenvalues();
  const Eigen::MatrixXd vectors = eigs.eigenvectors();
  std::vector<int> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return values[a] < values[b]; });
  const int kept = std::min(count, static_cast<int>(values.size()));
  block.values.resize(kept);
  block.vectors.resize(n, kept);
  const Eigen::VectorXd mass_sqrt = mass.cwiseSqrt();
  for (int i = 0; i < kept; ++i) {
    block.values[i] = values[order[i]];
    block.vectors.col(i) = vectors.col(order[i]).cwiseQuotient(mass_sqrt);
  }
  return block;
}

/// Modes the in-plane block is first asked for: its rigid motions and a few more. For a thin
/// sheet its first flexible eigenvalue lies far above the out-of-plane block's first hundred
/// (membrane against bending stiffness, (L/h)² apart); a thick sheet or a long request
/// grows the count (compute_linear_modes).
constexpr int kInPlaneFirstCount = 8;

/// The reduced DOFs split into out-of-plane (z) and in-plane (x, y) blocks, when the stiffness
/// couples no z DOF to an in-plane one. At a flat rest state they do not interact (no membrane
/// stress, no fold angle: the couplings are exactly zero), so each block is solved alone, with
/// a factorization a third or two thirds the size and a Lanczos basis sized to the modes that
/// block holds. Empty when they couple (a curved rest shape), with identified DOFs of
/// different axes or a free lattice, or when a block is too small to hold `count` modes.
std::vector<std::vector<int>> decoupled_blocks(const DofMap& dofs, const SparseUpper& K,
                                               int count) {
  if (dofs.is_weighted()) return {};
  constexpr char kUnassigned = -1;
  std::vector<char> block_of(static_cast<size_t>(dofs.free_count()), kUnassigned);
  for (int dof = 0; dof < dofs.dof_count(); ++dof) {
    const int r = dofs.reduced_index(dof);
    if (r < 0) continue;
    const char block = dof % 3 == 2 ? 0 : 1;
    if (block_of[r] == kUnassigned) block_of[r] = block;
    if (block_of[r] != block) return {};
  }
  for (int c = 0; c < K.outerSize(); ++c) {
    for (SparseUpper::InnerIterator it(K, c); it; ++it) {
      if (block_of[it.row()] != block_of[c] && it.value() != 0.0) return {};
    }
  }
  std::vector<std::vector<int>> blocks(2);
  for (int r = 0; r < dofs.free_count(); ++r) blocks[block_of[r] == 0 ? 0 : 1].push_back(r);
  for (const auto& block : blocks) {
    if (static_cast<int>(block.size()) < count + kGuardModes + 2) return {};
  }
  return blocks;
}

/// A numerical failure of the eigen solve, with the sheet's bending/membrane force ratio:
/// rigid eigenvalues are zero only up to round-off of the membrane stiffness, and bending
/// eigenvalues fall against it as that ratio.
double bending_to_membrane_ratio(const Sheet& sheet) {
  return sheet.force_scale() / sheet.membrane_force_scale();
}

bool bending_beyond_resolution(const Sheet& sheet) {
  return bending_to_membrane_ratio(sheet) < kResolvableBendingRatio;
}

Status with_thinness_hint(const Sheet& sheet, const Status& failure) {
  if (failure.code() != StatusCode::kNumericalFailure) return failure;
  const double ratio = bending_to_membrane_ratio(sheet);
  std::ostringstream message;
  message << failure.message() << ". Bending forces here are " << ratio << " of the membrane's";
  if (bending_beyond_resolution(sheet)) {
    message
        << ": below about " << kResolvableBendingRatio
        << " bending drowns in the membrane's round-off (a sheet this thin against its elements is "
           "beyond double precision; use a thicker sheet or a coarser mesh)";
  } else {
    message << " (is the stiffness indefinite at rest?)";
  }
  return numerical_failure(message.str());
}

/// A block's problem solved at the shift a quotient sets, failures with the thinness hint.
StatusOr<BlockModes> solve_block_at(const Sheet& sheet, const ModeProblem& problem,
                                    const ModeBlock& block, double quotient, int count,
                                    const ModeOptions& options, const ModeCallback& progress,
                                    int operations) {
  const SparseUpper& K = block.stiffness.size() > 0 ? block.stiffness : problem.stiffness;
  auto solved = solve_block(K, block.mass, quotient, count, options, progress, operations);
  if (!solved.ok()) return with_thinness_hint(sheet, solved.status());
  return solved;
}

/// Rigid eigenvalues of a problem whose first flexible one is below `quotient` lie within this.
double rigid_bound(const ModeProblem& problem, const ModeOptions& options, double quotient) {
  return std::max(options.rigid_threshold * quotient, problem.rigid_noise);
}

/// Solves one block for `count` pairs, once more with the shift taken from the first flexible
/// eigenvalue when the trial quotient lies far above it (the smooth trial fields stretch a
/// curved sheet: the shift was so low that rigid and flexible modes look alike to the
/// inverted operator, and Lanczos can miss copies of the rigid eigenvalue).
StatusOr<BlockModes> solve_one_block(const Sheet& sheet, const ModeProblem& problem,
                                     const ModeBlock& block, int count, const ModeOptions& options,
                                     const ModeCallback& progress, int& operations,
                                     LinearModes& modes) {
  if (progress && !progress(ModeProgress{ModePhase::kFactorize, operations})) {
    return cancelled("mode computation cancelled");
  }
  auto account = [&](const BlockModes& done) {
    operations += done.operations;
    modes.restarts += done.restarts;
    modes.factorizations += done.factorizations;
  };
  auto solved =
      solve_block_at(sheet, problem, block, block.trial, count, options, progress, operations);
  if (!solved.ok()) return solved.status();
  account(*solved);
  const double bound = rigid_bound(problem, options, block.trial);
  for (double value : solved->values) {
    if (std::abs(value) <= bound) continue;
    if (value * kShiftRetryRatio < block.trial) {
      solved = solve_block_at(sheet, problem, block, value, count, options, progress, operations);
      if (!solved.ok()) return solved.status();
      account(*solved);
    }
    break;
  }
  return solved;
}

/// The `count`-th smallest of the blocks' eigenvalues; NaN when they hold fewer.
double count_th_smallest(const std::vector<const Eigen::VectorXd*>& values, int count) {
  std::vector<double> all;
  for (const Eigen::VectorXd* block : values) all.insert(all.end(), block->begin(), block->end());
  if (static_cast<int>(all.size()) < count) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(all.begin(), all.begin() + (count - 1), all.end());
  return all[static_cast<size_t>(count - 1)];
}

/// The vertices of the out-of-plane block in the order its factorization eliminated them
/// (one z DOF each, no identified DOFs where the in-plane shortcut applies).
std::vector<int> vertex_order(const DofMap& dofs, const ModeBlock& block,
                              const std::vector<int>& ordering) {
  std::vector<int> vertex_of(static_cast<size_t>(dofs.free_count()), -1);
  for (int dof = 0; dof < dofs.dof_count(); ++dof) {
    if (dofs.reduced_index(dof) >= 0) vertex_of[dofs.reduced_index(dof)] = dof / 3;
  }
  std::vector<int> vertices;
  vertices.reserve(ordering.size());
  for (int k : ordering) vertices.push_back(vertex_of[block.rows[static_cast<size_t>(k)]]);
  return vertices;
}

/// The in-plane block's pairs without its eigen solve, where that is exact: its rigid modes
/// built directly (rigid to round-off, else nullopt), when the block's flexible modes are
/// proven to lie above the count-th smallest of the out-of-plane block's pairs and these.
/// nullopt when that cannot be shown: the block is then solved as the out-of-plane one.
std::optional<BlockModes> rigid_in_plane_block(const Sheet& sheet, const ModeProblem& problem,
                                               const ModeBlock& block,
                                               const ModeBlock& out_of_plane_block,
                                               const BlockModes& out_of_plane,
                                               const ModeOptions& options, LinearModes& modes) {
  std::optional<BlockModes> rigid = in_plane_rigid_modes(sheet, block);
  if (!rigid) return std::nullopt;
  const double bound = rigid_bound(problem, options, block.trial);
  for (double value : rigid->values) {
    if (!(std::abs(value) <= bound)) return std::nullopt;
  }
  const double threshold = count_th_smallest({&out_of_plane.values, &rigid->values}, options.count);
  // The trial quotient bounds the first flexible eigenvalue from above: at or below the
  // threshold a flexible in-plane mode is among the wanted ones, and no proof can succeed.
  if (!(threshold < block.trial)) return std::nullopt;
  ++modes.factorizations;
  if (!flexible_modes_lie_above(
          sheet, block, rigid->vectors, std::max(threshold, 0.0), options.threads,
          vertex_order(sheet.mode_dofs(), out_of_plane_block, out_of_plane.ordering)))
    return std::nullopt;
  rigid->factorizations = 1;
  return rigid;
}

/// |K| v for the symmetric K whose upper triangle is `upper`, without a copy of |K| (on a
/// 100k-vertex sheet ~60 MB allocated and touched for one product per mode).
Eigen::VectorXd absolute_product(const SparseUpper& upper, const Eigen::VectorXd& v) {
  Eigen::VectorXd product = Eigen::VectorXd::Zero(upper.rows());
  for (int c = 0; c < upper.outerSize(); ++c) {
    for (SparseUpper::InnerIterator it(upper, c); it; ++it) {
      const double magnitude = std::abs(it.value());
      product[it.row()] += magnitude * v[c];
      if (it.row() != c) product[c] += magnitude * v[it.row()];
    }
  }
  return product;
}

/// The rows and columns `indices` (increasing) of an upper-triangle matrix: still upper and
/// sorted, since the order is kept.
SparseUpper principal_submatrix(const SparseUpper& K, const std::vector<int>& indices) {
  std::vector<int> local(static_cast<size_t>(K.rows()), -1);
  for (size_t k = 0; k < indices.size(); ++k) local[indices[k]] = static_cast<int>(k);
  const int m = static_cast<int>(indices.size());
  SparseUpper sub(m, m);
  std::vector<int> outer(static_cast<size_t>(m) + 1, 0);
  std::vector<int> inner;
  std::vector<double> values;
  inner.reserve(static_cast<size_t>(K.nonZeros()));
  values.reserve(static_cast<size_t>(K.nonZeros()));
  for (int k = 0; k < m; ++k) {
    for (SparseUpper::InnerIterator it(K, indices[k]); it; ++it) {
      if (local[it.row()] < 0) continue;
      inner.push_back(local[it.row()]);
      values.push_back(it.value());
    }
    outer[k + 1] = static_cast<int>(inner.size());
  }
  sub.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), sub.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), sub.innerIndexPtr());
  std::copy(values.begin(), values.end(), sub.valuePtr());
  return sub;
}

}  // namespace

double symmetric_infinity_norm(const SparseUpper& upper) {
  Eigen::VectorXd row_sums = Eigen::VectorXd::Zero(upper.rows());
  for (int c = 0; c < upper.outerSize(); ++c) {
    for (SparseUpper::InnerIterator it(upper, c); it; ++it) {
      row_sums[it.row()] += std::abs(it.value());
      if (it.row() != it.col()) row_sums[it.col()] += std::abs(it.value());
    }
  }
  return row_sums.maxCoeff();
}

Status check_mode_request(const Sheet& sheet, const ModeOptions& options) {
  const int n = sheet.mode_dofs().free_count();
  if (n < 2) {
    return invalid_argument(
        "boundary: the pins leave " + std::to_string(n) +
        " free degrees of freedom; modes need at least 2 (is every vertex pinned?)");
  }
  if (options.count < 1 || options.count > max_mode_count(sheet)) {
    return invalid_argument("count: must be in [1, " + std::to_string(max_mode_count(sheet)) +
                            "], got " + std::to_string(options.count));
  }
  return Status();
}

StatusOr<ModeProblem> assemble_mode_problem(const Sheet& sheet, const ModeOptions& options) {
  // Modes see only the user's pins; rigid-motion elimination is a solver device, not physics.
  const DofMap& dofs = sheet.mode_dofs();
  const int n = dofs.free_count();
  SheetAssembler assembler(sheet, dofs, AssemblyOptions{options.threads, HessianProjection::kNone});
  Evaluation evaluation;
  assembler.evaluate(sheet.reference_positions(), sheet.reference_rest_strains(), false, true,
                     evaluation);
  ModeProblem problem;
  problem.stiffness.swap(evaluation.hessian);  // Eigen 3.4's sparse move assignment copies
  problem.mass = options.mass == MassModel::kLumped ? dofs.restrict_sum(sheet.lumped_mass())
                                                    : Eigen::VectorXd::Ones(n);
  problem.trial = trial_rayleigh_quotient(sheet, dofs, problem.stiffness, problem.mass);
  if (!std::isfinite(problem.trial)) {
    return with_thinness_hint(
        sheet, numerical_failure("modes: no positive trial Rayleigh quotient (degenerate mesh?)"));
  }
  problem.stiffness_norm = symmetric_infinity_norm(problem.stiffness);
  problem.rigid_noise = kRigidNoiseFactor * std::numeric_limits<double>::epsilon() *
                        problem.stiffness_norm / problem.mass.minCoeff();
  return problem;
}

StatusOr<std::vector<ModeBlock>> mode_blocks(const Sheet& sheet, const ModeProblem& problem,
                                             const ModeOptions& options) {
  const DofMap& dofs = sheet.mode_dofs();
  const int n = dofs.free_count();
  std::vector<std::vector<int>> rows;
  if (options.split_decoupled) rows = decoupled_blocks(dofs, problem.stiffness, options.count);
  std::vector<ModeBlock> blocks;
  if (rows.empty()) {
    ModeBlock whole;
    whole.rows.resize(static_cast<size_t>(n));
    std::iota(whole.rows.begin(), whole.rows.end(), 0);
    whole.mass = problem.mass;
    whole.trial = problem.trial;
    blocks.push_back(std::move(whole));
    return blocks;
  }
  for (size_t b = 0; b < rows.size(); ++b) {
    ModeBlock block;
    block.stiffness = principal_submatrix(problem.stiffness, rows[b]);
    block.mass = problem.mass(rows[b]);
    std::vector<char> in_block(static_cast<size_t>(n), 0);
    for (int r : rows[b]) in_block[r] = 1;
    block.trial = trial_rayleigh_quotient(sheet, dofs, problem.stiffness, problem.mass, &in_block);
    if (!std::isfinite(block.trial)) {
      return with_thinness_hint(
          sheet, numerical_failure("modes: no positive trial Rayleigh quotient in the " +
                                   std::string(b == 0 ? "out-of-plane" : "in-plane") + " block"));
    }
    block.rows = std::move(rows[b]);
    blocks.push_back(std::move(block));
  }
  return blocks;
}

StatusOr<std::vector<BlockModes>> solve_mode_blocks(const Sheet& sheet, const ModeProblem& problem,
                                                    const std::vector<ModeBlock>& blocks,
                                                    const ModeOptions& options,
                                                    const ModeCallback& progress,
                                                    LinearModes& modes) {
  const bool split = blocks.size() > 1;
  std::vector<BlockModes> solved(blocks.size());
  std::vector<int> asked(blocks.size(), options.count);
  if (split) asked[1] = std::min(options.count, kInPlaneFirstCount);
  int operations = 0;
  auto solve = [&](size_t b) -> Status {
    auto block =
        solve_one_block(sheet, problem, blocks[b], asked[b], options, progress, operations, modes);
    if (!block.ok()) return block.status();
    solved[b] = std::move(*block);
    return Status();
  };
  try {
    if (Status status = solve(0); !status.ok()) return status;
    if (split) {
      if (progress && !progress(ModeProgress{ModePhase::kFactorize, operations}))
        return cancelled("mode computation cancelled");
      if (auto rigid = rigid_in_plane_block(sheet, problem, blocks[1], blocks[0], solved[0],
                                            options, modes)) {
        solved[1] = std::move(*rigid);
        asked[1] = options.count;  // proven: the block holds no more of the smallest
        modes.in_plane_rigid_only = true;
      } else if (Status status = solve(1); !status.ok()) {
        return status;
      }
    }
    // A block asked for fewer than count modes may hold more of the smallest: ask again,
    // twice as many, while its largest found is not above the count-th smallest overall.
    while (split) {
      std::vector<const Eigen::VectorXd*> values;
      for (const BlockModes& block : solved) values.push_back(&block.values);
      const double threshold = count_th_smallest(values, options.count);
      if (std::isnan(threshold)) break;  // too few pairs: reported by pick_smallest_modes
      bool grew = false;
      for (size_t b = 0; b < blocks.size(); ++b) {
        if (asked[b] >= options.count || solved[b].values.size() == 0 ||
            solved[b].values[solved[b].values.size() - 1] > threshold) {
          continue;
        }
        asked[b] = std::min(options.count, 2 * asked[b]);
        if (Status status = solve(b); !status.ok()) return status;
        grew = true;
      }
      if (!grew) break;
    }
  } catch (const ModeComputationCancelled&) {
    return cancelled("mode computation cancelled");
  }
  return solved;
}

Status pick_smallest_modes(const Sheet& sheet, const std::vector<ModeBlock>& blocks,
                           const std::vector<BlockModes>& solved, int count, LinearModes& modes) {
  const DofMap& dofs = sheet.mode_dofs();
  const int n = dofs.free_count();
  struct Pick {
    double value;
    int block, column;
  };
  std::vector<Pick> picks;
  for (size_t b = 0; b < solved.size(); ++b) {
    for (int i = 0; i < solved[b].values.size(); ++i)
      picks.push_back({solved[b].values[i], static_cast<int>(b), i});
  }
  if (static_cast<int>(picks.size()) < count) {
    return numerical_failure("modes: only " + std::to_string(picks.size()) + " of " +
                             std::to_string(count) +
                             " eigenpairs found (the problem is too small for the count)");
  }
  std::stable_sort(picks.begin(), picks.end(),
                   [](const Pick& a, const Pick& b) { return a.value < b.value; });
  modes.eigenvalues.resize(count);
  modes.vectors.resize(sheet.dof_count(), count);
  // Sign convention: positive projection on a fixed pseudo-random weight vector. Unlike
  // "largest component positive", it has no ties on symmetric modes, so the sign does not
  // flip with round-off (units, modulus).
  Eigen::VectorXd sign_weights(n);
  for (int k = 0; k < n; ++k) sign_weights[k] = std::sin(1.0 + 12.9898 * static_cast<double>(k));
  for (int i = 0; i < count; ++i) {
    const Pick& pick = picks[i];
    modes.eigenvalues[i] = pick.value;
    Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
    const std::vector<int>& rows = blocks[pick.block].rows;
    const auto column = solved[pick.block].vectors.col(pick.column);
    for (size_t k = 0; k < rows.size(); ++k) u[rows[k]] = column[static_cast<Eigen::Index>(k)];
    double projection = 0.0;
    for (int k = 0; k < n; ++k) projection += u[k] * sign_weights[k];
    if (projection < 0.0) u = -u;
    modes.vectors.col(i) = dofs.expand(u.normalized());
  }
  return Status();
}

Status check_modes(const Sheet& sheet, const ModeProblem& problem,
                   const std::vector<ModeBlock>& blocks, const ModeOptions& options,
                   LinearModes& modes) {
  const DofMap& dofs = sheet.mode_dofs();
  const SparseUpper& K = problem.stiffness;
  const int count = static_cast<int>(modes.eigenvalues.size());
  // Each block's trial quotient bounds its first flexible eigenvalue, so the smallest bounds
  // the sheet's, and tighter than the whole problem's (whose smooth trial fields also stretch
  // the sheet: on a very thin one that quotient is membrane-sized).
  double flexible_bound = problem.trial;
  for (const ModeBlock& block : blocks) flexible_bound = std::min(flexible_bound, block.trial);
  const double bound = rigid_bound(problem, options, flexible_bound);
  modes.rigid_mode_count = 0;
  modes.residuals.resize(count);
  Eigen::VectorXd residual_floors(count);
  for (int i = 0; i < count; ++i) {
    const Eigen::VectorXd u = dofs.restrict_vector(modes.vectors.col(i));
    const Eigen::VectorXd Ku = K.selfadjointView<Eigen::Upper>() * u;
    const double lambda = modes.eigenvalues[i];
    const bool rigid = std::abs(lambda) <= bound;
    if (rigid) ++modes.rigid_mode_count;
    // A rigid mode has K u ≈ 0: its residual is measured against ‖K‖ ‖u‖ instead.
    const double scale = rigid ? problem.stiffness_norm * u.norm() : Ku.norm();
    modes.residuals[i] = (Ku - lambda * problem.mass.cwiseProduct(u)).norm() / scale;
    residual_floors[i] =
        std::numeric_limits<double>::epsilon() * absolute_product(K, u.cwiseAbs()).norm() / scale;
  }
  for (int i = 0; i < count; ++i) {
    const double allowed =
        std::max(kMaxEigenResidual, kResidualRoundOffFactor * residual_floors[i]);
    if (!(modes.residuals[i] <= allowed)) {
      std::ostringstream message;
      message
          << "modes: mode " << i << " has eigen residual " << modes.residuals[i] << " (above "
          << allowed << ", and " << modes.residuals[i] / residual_floors[i]
          << " times its round-off floor): the eigen solve did not resolve it; the stiffness is "
             "too "
          << "ill-conditioned (material constants near a limit, such as a Poisson ratio near -1)";
      const Status failure = numerical_failure(message.str());
      return bending_beyond_resolution(sheet) ? with_thinness_hint(sheet, failure) : failure;
    }
  }
  // More zero eigenvalues than rigid motions: flexible ones sank into the round-off floor.
  const int max_rigid = kRigidMotionsPerComponent * sheet.topology().component_count;
  if (modes.rigid_mode_count > max_rigid) {
    std::ostringstream message;
    message << "modes: " << modes.rigid_mode_count << " eigenvalues are within round-off (" << bound
            << ") of zero, more than the " << max_rigid
            << " rigid motions of the sheet: its flexible "
            << "modes are not resolved";
    return with_thinness_hint(sheet, numerical_failure(message.str()));
  }
  return Status();
}

std::vector<std::vector<int>> degenerate_groups(const Eigen::VectorXd& eigenvalues, int first,
                                                double tolerance) {
  std::vector<std::vector<int>> groups;
  const int count = static_cast<int>(eigenvalues.size());
  for (int i = first; i < count;) {
    int j = i + 1;
    while (j < count && std::abs(eigenvalues[j] - eigenvalues[j - 1]) <=
                            tolerance * std::abs(eigenvalues[j - 1])) {
      ++j;
    }
    if (j - i > 1) {
      std::vector<int> group(j - i);
      std::iota(group.begin(), group.end(), i);
      groups.push_back(group);
    }
    i = j;
  }
  return groups;
}

int max_mode_count(const Sheet& sheet) { return std::max(0, sheet.mode_dofs().free_count() - 1); }

StatusOr<LinearModes> compute_linear_modes(const Sheet& sheet, const ModeOptions& options,
                                           const ModeCallback& progress) {
  MODALFOLD_RETURN_IF_ERROR(check_mode_request(sheet, options));
  if (progress && !progress(ModeProgress{ModePhase::kAssemble, 0}))
    return cancelled("mode computation cancelled");
  auto problem = assemble_mode_problem(sheet, options);
  if (!problem.ok()) return problem.status();
  auto blocks = mode_blocks(sheet, *problem, options);
  if (!blocks.ok()) return blocks.status();
  LinearModes modes;
  modes.mass = options.mass;
  auto solved = solve_mode_blocks(sheet, *problem, *blocks, options, progress, modes);
  if (!solved.ok()) return solved.status();
  modes.shift = (*solved)[0].shift;
  modes.blocks = static_cast<int>(blocks->size());
  MODALFOLD_RETURN_IF_ERROR(pick_smallest_modes(sheet, *blocks, *solved, options.count, modes));
  MODALFOLD_RETURN_IF_ERROR(check_modes(sheet, *problem, *blocks, options, modes));
  modes.degenerate_groups =
      degenerate_groups(modes.eigenvalues, modes.rigid_mode_count, options.degeneracy_tolerance);
  if (progress) progress(ModeProgress{ModePhase::kDone, modes.restarts});
  return modes;
}

}  // namespace modalfold
