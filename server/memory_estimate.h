#pragma once
/// Conservative estimates of the memory a computation will allocate, from the sheet's size
/// and the request's plan, before anything is allocated (admission.h checks them against the
/// budget). Each term follows what core allocates:
///   * the Hessian's upper triangle: at most 9 values per coupled vertex pair (hinge bending
///     couples at most 3 pairs per face, shape-operator bending 6) and 6 per vertex;
///   * the assembler: its value slots, and 2 accumulators of the Hessian's values per thread
///     (SheetAssembler sums one copy per thread, so memory grows linearly with threads);
///   * the sparse Cholesky factor: for a modes solve of a flat sheet (its out-of-plane and
///     in-plane blocks factored apart), the Hessian's nonzeros times a fill that grows with
///     log2(vertices), as nested dissection on a 2-D mesh does; for an equilibrium solve, and
///     a modes solve whose blocks couple (a curved rest shape, a free lattice), the whole
///     pattern, which fills more: values per vertex growing with log2(vertices)², calibrated
///     on square sheets;
///   * the Lanczos basis (Krylov size × free DOFs), its Ritz vectors and the modes kept;
///   * a dense eigensolve's n² matrices where compute_linear_modes must solve densely;
///   * kept positions (24 bytes per vertex per step) and the stream's buffered steps (every
///     step's record, and the positions of as many steps as the stream buffers);
///   * contact lists and the fill of the barrier's couplings, per face, when contact is not off.
/// Estimates err high: a request admitted must fit; the test measures one against the peak.
/// What contact adds cannot be known before the fold (it grows with the area in contact:
/// docs/contact.md, "Memory of a fold with contact"), so an extrapolation's solves hold their
/// factor and contact's Hessian entries at runtime against their share of the estimate
/// (extrapolation_state_allowance); past it they grow the computation's reservation where the
/// budget and the tenant's share have room then (MemoryGrowth), and end RESOURCE_EXHAUSTED
/// where they have not.

#include <cstdint>

#include "core/modes/linear_modes.h"
#include "server/request_plans.h"

namespace modalfold {
class Sheet;
}

namespace modalfold::server {

/// What the estimates need to know of a sheet (or of a mesh about to become one).
struct SheetSize {
  std::int64_t vertices = 0;
  std::int64_t faces = 0;
  std::int64_t free_dofs = 0;           ///< of the modes' DOF map (≤ 3 × vertices)
  bool shape_operator_bending = false;  ///< 6-vertex bending stencils instead of 4-vertex hinges
  /// The modes' out-of-plane and in-plane blocks may be solved apart (linear_modes.h): a
  /// flat, unstrained rest state and a DOF map that keeps the axes apart. False (the safe
  /// side) = one factorization of the whole pattern.
  bool modes_decouple = false;
  /// Copies of the faces contact acts on: a periodic cell meets its images on a patch of
  /// kPeriodicPatchCopies copies (periodic_patch.h), any other sheet only itself.
  int contact_copies = 1;
  /// The coarser grids a strain-space fold with coarse starts follows (coarse_start.h), each
  /// a quarter of the last one.
  int coarse_levels = 0;
};
SheetSize sheet_size(const Sheet& sheet);

/// Upper bound of the nonzeros of the Hessian's upper triangle.
std::int64_t hessian_nonzeros(const SheetSize& size);
/// The fill model's count of the Cholesky factor's nonzeros (rpc_bench sets it beside
/// CHOLMOD's symbolic analysis).
std::int64_t factor_nonzeros(const SheetSize& size);
/// The model's count of the values of an equilibrium solve's factor: the whole pattern's
/// (StaticSolver factors the solver's DOFs, in-plane and out-of-plane together).
std::int64_t equilibrium_factor_nonzeros(const SheetSize& size);

/// compute_linear_modes with `options` (count, Krylov size, threads), its result included.
std::int64_t mode_solve_bytes(const SheetSize& size, const ModeOptions& options);
/// The modes' vectors as kept in the session's cache.
std::int64_t mode_result_bytes(const SheetSize& size, int count);
/// One equilibrium solver (assembler, factor, Newton's vectors, contact lists).
std::int64_t equilibrium_bytes(const SheetSize& size, int threads, bool contact);
/// Of equilibrium_bytes, what only the solve's states decide: the factor (the model's) and,
/// with contact, contact's allowance (its lists, Hessian entries and their fill).
std::int64_t equilibrium_state_bytes(const SheetSize& size, bool contact);
/// Extrapolate's computation, computing modes first unless `modes_cached`.
std::int64_t extrapolation_bytes(const SheetSize& size, const ExtrapolationPlan& plan,
                                 bool modes_cached);
/// Of extrapolation_bytes, what its equilibrium solves may hold in their factor and contact's
/// Hessian entries: contact decides these at runtime, so they are bounded there
/// (NewtonOptions::memory_limit_bytes, solve_memory.h), against this share and what the
/// budget grants the reservation beyond it (NewtonOptions::memory_grant, MemoryGrowth).
std::int64_t extrapolation_state_allowance(const SheetSize& size, const ExtrapolationPlan& plan,
                                           bool modes_cached);
/// Extrapolate's events waiting for a slow reader (event_queue.h): every step's record, and
/// positions of at most `payload_capacity` steps. Held until the stream ends, which may be
/// after the computation.
std::int64_t extrapolation_stream_bytes(const SheetSize& size, const ExtrapolationPlan& plan,
                                        int payload_capacity);
/// A design job, computing modes first unless `modes_cached`.
std::int64_t design_bytes(const SheetSize& size, const DesignPlan& plan, bool modes_cached);
/// Building a session's Sheet (the request, the mesh, topology, elements, DOF maps).
std::int64_t session_bytes(std::int64_t vertices, std::int64_t faces);

}  // namespace modalfold::server
