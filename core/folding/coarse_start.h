#pragma once
/// Coarse starts (docs/model.md#coarse-starts): the same fold followed on the nested grid of
/// half the cells (nested_grid.h), whose equilibrium at a sub-step's coefficient,
/// interpolated at the fine vertices, starts the fine solve (until a solve from it does not
/// converge: the fine continuation then goes on from its own starts). The coarse fold is
/// itself a strain-space continuation, so it takes its own coarse start where its grid
/// allows: a hierarchy of grids.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/folding/extrapolation_schedule.h"
#include "core/folding/strain_space_continuation.h"
#include "core/mesh/nested_grid.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"

namespace modalfold {

/// A coarse grid of fewer cells than this across carries too little of a fold to guide a
/// finer one: on the 20×20 sheet the 10×10 grid's folds end on other branches more often than
/// they save iterations (docs/model.md#coarse-starts).
inline constexpr int kMinCoarseCells = 20;

/// The nested grid a coarse start of this fold would use: for the strain-space method with
/// `coarse_start` asked, a free sheet (no boundary conditions) that is a regular grid
/// (coarsen_grid) whose coarse grid has at least kMinCoarseCells cells each way; none
/// otherwise.
std::optional<NestedGrid> coarse_start_grid(const Sheet& sheet,
                                            const ExtrapolationRequest& request);

/// How many coarser grids a strain-space fold of this sheet with coarse starts follows (each
/// with a quarter of the last one's vertices): 0 where coarse_start_grid gives none. The
/// service's memory estimate counts their solvers.
int coarse_start_levels(const Sheet& sheet);

/// Accepted coarse states kept to return to (a measured-angle search undoes trials, and a
/// fine sub-step that fails asks again below): the reference state and the latest ones.
inline constexpr int kKeptCoarseStates = 8;

/// A nested grid has a quarter of its fine grid's vertices and faces.
inline constexpr std::int64_t kCoarseVertexRatio = 4;
/// A coarse solver's share of the fine solver's memory limit (NewtonOptions::
/// memory_limit_bytes, mostly the room for contact on every face): a quarter of the faces,
/// each with a quarter of the fine faces' room. The coarse fold only guides the fine one, so
/// it may not grow beyond that: over its limit it is given up, and the fine one goes on alone.
inline constexpr std::int64_t kCoarseMemoryDivisor = kCoarseVertexRatio * kCoarseVertexRatio;

/// A coarse fold's state, interpolated at the fine vertices.
struct CoarseState {
  Eigen::VectorXd positions;  ///< 3 per fine vertex
  bool snapped = false;       ///< the coarse fold snapped through to reach it
};

class CoarseStart {
 public:
  /// The coarse fold of the fine one in `fine` (its extent, callbacks and u restricted to
  /// the coarse vertices), with the fine contact's activation distance (so that the coarse
  /// layers come as close as the fine ones may); nullptr where coarse_start_grid gives no
  /// grid or the coarse reference state does not converge.
  static std::unique_ptr<CoarseStart> create(const ScheduleContext& fine,
                                             double activation_distance);
  ~CoarseStart();
  CoarseStart(const CoarseStart&) = delete;
  CoarseStart& operator=(const CoarseStart&) = delete;

  /// The coarse equilibrium at coefficient c, continued from the last coarse state before c,
  /// interpolated at the fine vertices; `iterations` grows by the coarse Newton iterations
  /// spent. None once the coarse fold has failed (the fine one goes on alone).
  std::optional<CoarseState> start_at(double c, int& iterations);

 private:
  CoarseStart(NestedGrid grid, Sheet sheet, const ScheduleContext& fine,
              double activation_distance);

  NestedGrid grid_;
  Sheet sheet_;
  Eigen::VectorXd u_;
  LinearModes modes_;  ///< u_ as the one mode of the coarse request
  ExtrapolationRequest request_;
  ExtrapolationResult result_;
  ExtrapolationCallbacks callbacks_;
  ScheduleContext context_;
  std::unique_ptr<StrainSpaceContinuation> continuation_;
  /// Accepted coarse states, in the order the fold reached them (the reference state first).
  std::vector<StrainSpaceContinuation::AcceptedState> kept_;
  bool failed_ = false;
};

}  // namespace modalfold
