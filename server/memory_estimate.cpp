#include "server/memory_estimate.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/contact/potentials/periodic_patch.h"
#include "core/folding/coarse_start.h"
#include "core/model/sheet.h"

namespace modalfold::server {
namespace {

constexpr std::int64_t kValueBytes = 8;  ///< a double
constexpr std::int64_t kIndexBytes = 4;  ///< an int index (CHOLMOD, Eigen's sparse storage)
constexpr std::int64_t kVectorBytesPerVertex = 3 * kValueBytes;
/// Vertex pairs coupled per face: hinge bending adds the pair across each edge to the
/// face's edges (3 per face in all); a shape operator couples its face with its three
/// neighbours' far vertices (at most 6 per face).
constexpr std::int64_t kHingePairsPerFace = 3;
constexpr std::int64_t kShapeOperatorPairsPerFace = 6;
/// A vertex pair's 3×3 block, and a vertex's own block's upper triangle.
constexpr std::int64_t kValuesPerPair = 9;
constexpr std::int64_t kDiagonalValuesPerVertex = 6;
/// Local Hessian entries of a membrane element (9 DOFs), a hinge (12), a shape operator
/// (18): the upper triangle L (L + 1) / 2, each with a 2-byte local and a 4-byte value slot.
constexpr std::int64_t kSlotBytes = 2 + 4;
constexpr std::int64_t upper_entries(std::int64_t local) { return local * (local + 1) / 2; }
/// Bending elements per face: hinges live on interior edges (≤ 1.5 per face), shape
/// operators one per face.
constexpr double kHingesPerFace = 1.5;
/// Each assembler thread accumulates membrane and bending in two buffers of its own (thread
/// 0's bending ones in the output: one fewer, left in as room).
constexpr std::int64_t kAccumulatorsPerThread = 2;
/// Cholesky fill: nonzeros of the factor per Hessian nonzero, per log2(vertices) (nested
/// dissection on a 2-D mesh gives n log n), never below kMinFill. Measured with CHOLMOD's
/// supernodal factor on square sheets (tests/server/memory_estimate_test.cpp checks it).
constexpr double kFillPerLog2Vertices = 0.6;
constexpr double kMinFill = 4.0;
/// An equilibrium solve factors the whole pattern, in-plane and out-of-plane coupled, which
/// the block model above undercounts by up to 2.2× (hinge, 100×100). Measured with
/// SparseCholesky on square sheets from 10×10 to 560×560, the whole factor's values
/// (relaxed supernodes' padding included) per vertex per log2(vertices)² stay within 3.9–6.0
/// for hinge and shape-operator bending alike (the vertex graph's ordering sets the fill, not
/// the bending stencil); the largest, 5.98 (shape operator, 10×10), rounded up.
constexpr double kWholeFactorValuesPerVertexLog2Squared = 6.2;
/// A supernodal factor stores its values and, per supernode, its row indices; CHOLMOD's
/// workspace is a few vectors of the order's size.
constexpr std::int64_t kFactorBytesPerNonzero = kValueBytes + kIndexBytes;
constexpr std::int64_t kFactorWorkspaceVectors = 16;
/// compute_linear_modes computes this many more pairs than asked (kGuardModes in
/// linear_modes.cpp) and solves densely up to kDenseMaxDofs DOFs per block.
constexpr std::int64_t kLanczosGuardModes = 4;
constexpr std::int64_t kDenseMaxDofs = 4000;
/// A dense eigensolve holds the full matrix, its scaled copy, the eigenvectors and the
/// solver's workspace: about 4 n² doubles.
constexpr std::int64_t kDenseMatrices = 4;
/// Vectors of the free DOFs an equilibrium solve keeps (Newton step, gradient, line search,
/// predictor, saddle escape, rest strains...).
constexpr std::int64_t kNewtonVectors = 32;
/// Contact's broad-phase trees, candidate and active pair lists, and what the barrier's
/// couplings add to the Hessian and its factor, per face. Measured on a 40×40 sheet's
/// tips-meet fold (mode 30 to 210°, 14 steps, contact on): the peak grew 47–51 MB against
/// 18 MB with contact off, about 9.2 KiB per face; the previous 2 KiB per face left the
/// estimate (41 MB) below the peak. Rounded up with room for denser contact. The first step
/// off a flat sheet (mode 6, issue #23's large-sheet fold) once stored a long step's whole
/// swept superset, quadratic in the mesh (12.4 GiB at 320x320, against this model's 6 GiB);
/// with the superset filtered (docs/contact.md) it is linear again: 48x48 (the test's case)
/// 42 MB of growth against 122 MB estimated, 80x80 and 120x120 whole-process peaks of 200
/// and 343 MB against 338 and 781 MB. That fold hardly touches itself; what contact costs
/// grows with the area in contact, mostly in its Hessian's entries, and this share is also
/// part of the solves' runtime limit (extrapolation_state_allowance, solve_memory.h). That check
/// counts the merged factor's bytes (its symbolic analysis) plus 88 B per contact Hessian
/// entry. Re-derived since contact emits the upper triangle of its blocks (75 entries per
/// constraint instead of 138, extra_potential.h) with `contact_bench --flat-fold N`, a sheet
/// lying flat on itself (the most contact one layer can have), whose row prints that count
/// per face: 31.7 / 35.3 / 38.1 KiB at 40x40 / 80x80 / 160x160 (64 KiB at 160x160 with both
/// triangles). So this share, kept at 44 KiB (the 48x48 fold's estimate test, whose fold
/// hardly touches itself, allows about 48), now covers the whole flat fold at these sizes,
/// which bounds issue #23's contact case, the 40x40 fold of mode 6 to a measured 90° in 10
/// steps (its snap-through at the end of step 4: 5,031 constraints and 0.37M entries, against
/// 14,019 and 1.04M flat). With both triangles the check counted that fold at 128 MB within
/// step 4 and at least 160 MB in step 9 (1.59M entries, which 44 KiB alone would have
/// stopped); its steps were not measured again whole.
constexpr std::int64_t kContactBytesPerFace = 44 * 1024;
/// Per computation: the task's stack, the allocator's slack, small bookkeeping.
constexpr std::int64_t kComputationOverhead = std::int64_t{8} << 20;
/// Per assembler thread beyond its buffers: an OpenMP worker's stack and arena slack.
constexpr std::int64_t kPerThreadOverhead = std::int64_t{1} << 20;
/// An Extrapolate step event waiting in the stream's queue, positions aside: the message
/// (about 20 scalar fields, two lattice vectors) and its queue entry, with room.
constexpr std::int64_t kStepEventBytes = 512;
/// A design job's record: per iteration its coefficients (and rigid parameters) and fields.
constexpr std::int64_t kDesignIterationBytes = 256;
/// A session: the request and the resolved mesh (each 24 bytes per vertex and 12 per face
/// inline), the Sheet's topology, elements, frames and DOF maps, measured at 1.2 KiB per
/// face on the square sheets (memory_estimate_test), with room.
constexpr std::int64_t kSessionBytesPerFace = 2048;
constexpr std::int64_t kSessionBytesPerVertex = 512;

std::int64_t sparse_matrix_bytes(std::int64_t nonzeros, std::int64_t columns) {
  return nonzeros * (kValueBytes + kIndexBytes) + (columns + 1) * kIndexBytes;
}

std::int64_t factor_bytes(const SheetSize& size, std::int64_t nonzeros) {
  return nonzeros * kFactorBytesPerNonzero + kFactorWorkspaceVectors * size.free_dofs * kValueBytes;
}

/// The assembler: pattern, value slots, per-thread accumulators, the assembled Hessian.
std::int64_t assembly_bytes(const SheetSize& size, int threads) {
  const std::int64_t nonzeros = hessian_nonzeros(size);
  const std::int64_t n = size.free_dofs;
  const std::int64_t t = std::max(threads, 1);
  const std::int64_t bending_slots =
      size.shape_operator_bending
          ? size.faces * upper_entries(18)
          : static_cast<std::int64_t>(kHingesPerFace * static_cast<double>(size.faces)) *
                upper_entries(12);
  const std::int64_t slots = (size.faces * upper_entries(9) + bending_slots) * kSlotBytes;
  const std::int64_t accumulators = t * kAccumulatorsPerThread * (nonzeros + n) * kValueBytes;
  return 2 * sparse_matrix_bytes(nonzeros, n) + slots + accumulators + t * kPerThreadOverhead;
}

/// Whether compute_linear_modes may split the modes into out-of-plane and in-plane blocks
/// (decoupled_blocks in linear_modes.cpp splits when the stiffness couples them nowhere):
/// only for a rest state in a plane z = const without rest strains (a curved or pre-folded
/// rest couples them), and a DOF map whose reduced DOFs each keep to one of the two (no free
/// lattice's weights, no identification across axes). Errs toward false, whose model is the
/// larger.
bool modes_may_decouple(const Sheet& sheet) {
  const DofMap& dofs = sheet.mode_dofs();
  if (dofs.is_weighted()) return false;
  constexpr signed char kUnassigned = -1;
  std::vector<signed char> out_of_plane(static_cast<std::size_t>(dofs.free_count()), kUnassigned);
  for (int dof = 0; dof < dofs.dof_count(); ++dof) {
    const int r = dofs.reduced_index(dof);
    if (r < 0) continue;
    const signed char axis = dof % 3 == 2 ? 1 : 0;
    signed char& seen = out_of_plane[static_cast<std::size_t>(r)];
    if (seen != kUnassigned && seen != axis) return false;
    seen = axis;
  }
  const Eigen::VectorXd& x = sheet.reference_positions();
  for (int v = 1; v < sheet.vertex_count(); ++v) {
    if (x[3 * v + 2] != x[2]) return false;
  }
  return (sheet.reference_rest_strains().array() == 0.0).all();
}

}  // namespace

SheetSize sheet_size(const Sheet& sheet) {
  SheetSize size;
  size.vertices = sheet.vertex_count();
  size.faces = sheet.mesh().face_count();
  size.free_dofs = sheet.mode_dofs().free_count();
  size.shape_operator_bending = sheet.bending() != BendingModel::kHinge;
  size.modes_decouple = modes_may_decouple(sheet);
  // Whether the request keeps the images (ContactOptions::periodic_images) is not known
  // here: a periodic sheet is counted with them, the larger.
  if (sheet.spec().boundary.periodic) size.contact_copies = kPeriodicPatchCopies;
  size.coarse_levels = coarse_start_levels(sheet);
  return size;
}

std::int64_t hessian_nonzeros(const SheetSize& size) {
  const std::int64_t pairs =
      size.faces * (size.shape_operator_bending ? kShapeOperatorPairsPerFace : kHingePairsPerFace);
  return kValuesPerPair * pairs + kDiagonalValuesPerVertex * size.vertices;
}

std::int64_t factor_nonzeros(const SheetSize& size) {
  const double log2_vertices =
      std::log2(static_cast<double>(std::max<std::int64_t>(size.vertices, 2)));
  const double fill = std::max(kMinFill, kFillPerLog2Vertices * log2_vertices);
  return static_cast<std::int64_t>(fill * static_cast<double>(hessian_nonzeros(size)));
}

std::int64_t equilibrium_factor_nonzeros(const SheetSize& size) {
  const double log2_vertices =
      std::log2(static_cast<double>(std::max<std::int64_t>(size.vertices, 2)));
  return static_cast<std::int64_t>(kWholeFactorValuesPerVertexLog2Squared *
                                   static_cast<double>(size.vertices) * log2_vertices *
                                   log2_vertices);
}

std::int64_t mode_result_bytes(const SheetSize& size, int count) {
  return std::int64_t{count} * size.vertices * kVectorBytesPerVertex;
}

std::int64_t mode_solve_bytes(const SheetSize& size, const ModeOptions& options) {
  const std::int64_t n = std::max<std::int64_t>(size.free_dofs, 3);
  const std::int64_t count = std::max(options.count, 1);
  const std::int64_t wanted = std::min(count + kLanczosGuardModes, n - 2);
  const std::int64_t krylov =
      std::min(n, options.krylov_size > 0 ? std::max<std::int64_t>(options.krylov_size, wanted + 2)
                                          : std::max(2 * wanted + 1, wanted + 20));
  // The basis, its Ritz vectors and the block's copy of them; the projected matrices.
  const std::int64_t lanczos =
      (krylov + 2 * wanted) * n * kValueBytes + 3 * krylov * krylov * kValueBytes;
  const bool dense = count + kLanczosGuardModes > n - 2 && n <= kDenseMaxDofs;
  // Split only when asked and when the smaller, out-of-plane block (a third of the DOFs)
  // holds the modes wanted (decoupled_blocks); else one factorization of the whole pattern.
  const bool split =
      size.modes_decouple && options.split_decoupled && count + kLanczosGuardModes + 2 <= n / 3;
  const std::int64_t factor = split ? factor_nonzeros(size) : equilibrium_factor_nonzeros(size);
  const std::int64_t eigensolve =
      dense ? kDenseMatrices * n * n * kValueBytes : lanczos + factor_bytes(size, factor);
  // The blocks' own stiffness copies (split_decoupled) sit beside the assembled Hessian.
  const std::int64_t blocks = sparse_matrix_bytes(hessian_nonzeros(size), n);
  return kComputationOverhead + assembly_bytes(size, options.threads) + blocks + eigensolve +
         mode_result_bytes(size, options.count);
}

std::int64_t equilibrium_state_bytes(const SheetSize& size, bool contact) {
  return factor_bytes(size, equilibrium_factor_nonzeros(size)) +
         (contact ? kContactBytesPerFace * size.faces * size.contact_copies : 0);
}

std::int64_t equilibrium_bytes(const SheetSize& size, int threads, bool contact) {
  return assembly_bytes(size, threads) + kNewtonVectors * 3 * size.vertices * kValueBytes +
         equilibrium_state_bytes(size, contact);
}

namespace {

/// Extrapolate's equilibrium solves, with the vectors of its modes and kept positions.
std::int64_t extrapolation_solve_bytes(const SheetSize& size, const ExtrapolationRequest& request) {
  const std::int64_t per_step = size.vertices * kVectorBytesPerVertex;
  const std::int64_t kept = request.keep_positions ? std::int64_t{request.steps} * per_step : 0;
  return equilibrium_bytes(size, request.newton.threads,
                           request.contact.mode != ContactMode::kOff) +
         std::int64_t(request.modes.size()) * per_step + kept;
}

std::int64_t modes_first_bytes(const SheetSize& size, const ExtrapolationPlan& plan,
                               bool modes_cached) {
  return modes_cached ? 0 : mode_solve_bytes(size, plan.mode_options);
}

/// The solvers of a coarse start's grids beside the fine one (coarse_start.h): each a quarter
/// of the last one's vertices, what its states decide held to its share of the last one's
/// `allowance` (kCoarseMemoryDivisor), with the coarse states kept and the interpolated start.
std::int64_t coarse_start_bytes(const SheetSize& size, const ExtrapolationRequest& request,
                                std::int64_t allowance) {
  if (!request.coarse_start || request.method != ExtrapolationMethod::kStrainSpace) return 0;
  std::int64_t bytes = 0;
  SheetSize coarse = size;
  for (int level = 0; level < size.coarse_levels; ++level) {
    coarse.vertices /= kCoarseVertexRatio;
    coarse.faces /= kCoarseVertexRatio;
    coarse.free_dofs /= kCoarseVertexRatio;
    allowance /= kCoarseMemoryDivisor;
    bytes += assembly_bytes(coarse, request.newton.threads) +
             kNewtonVectors * 3 * coarse.vertices * kValueBytes + allowance +
             (kKeptCoarseStates + kCoarseVertexRatio) * coarse.vertices * kVectorBytesPerVertex;
  }
  return bytes;
}

}  // namespace

std::int64_t extrapolation_bytes(const SheetSize& size, const ExtrapolationPlan& plan,
                                 bool modes_cached) {
  const std::int64_t solve = extrapolation_solve_bytes(size, plan.request);
  const std::int64_t modes = modes_first_bytes(size, plan, modes_cached);
  const std::int64_t coarse = coarse_start_bytes(
      size, plan.request, extrapolation_state_allowance(size, plan, modes_cached));
  return kComputationOverhead + std::max(solve, modes) + coarse +
         mode_result_bytes(size, plan.mode_options.count);
}

std::int64_t extrapolation_state_allowance(const SheetSize& size, const ExtrapolationPlan& plan,
                                           bool modes_cached) {
  const bool contact = plan.request.contact.mode != ContactMode::kOff;
  const std::int64_t solve = extrapolation_solve_bytes(size, plan.request);
  const std::int64_t modes = modes_first_bytes(size, plan, modes_cached);
  // Where computing the modes first costs more, the solves may use the difference too.
  return equilibrium_state_bytes(size, contact) + std::max<std::int64_t>(modes - solve, 0);
}

std::int64_t extrapolation_stream_bytes(const SheetSize& size, const ExtrapolationPlan& plan,
                                        int payload_capacity) {
  const std::int64_t steps = plan.request.steps;
  const std::int64_t with_positions =
      plan.positions_every > 0 ? std::min<std::int64_t>(payload_capacity, steps) : 0;
  return steps * kStepEventBytes + with_positions * size.vertices * kVectorBytesPerVertex;
}

std::int64_t design_bytes(const SheetSize& size, const DesignPlan& plan, bool modes_cached) {
  const DesignOptions& options = plan.options;
  const std::int64_t per_vertex_vectors =
      4 * size.vertices * kVectorBytesPerVertex;  // target, result, adjoint
  const std::int64_t history =
      std::int64_t{options.max_iterations} *
      (kDesignIterationBytes + 2 * std::int64_t(options.modes.size()) * kValueBytes);
  const std::int64_t solve =
      2 * equilibrium_bytes(size, options.newton.threads, false) +
      std::int64_t(options.modes.size()) * size.vertices * kVectorBytesPerVertex +
      per_vertex_vectors + history;
  const std::int64_t modes = modes_cached ? 0 : mode_solve_bytes(size, plan.mode_options);
  return kComputationOverhead + std::max(solve, modes) +
         mode_result_bytes(size, plan.mode_options.count);
}

std::int64_t session_bytes(std::int64_t vertices, std::int64_t faces) {
  return kSessionBytesPerFace * faces + kSessionBytesPerVertex * vertices;
}

}  // namespace modalfold::server
