#include "core/folding/coarse_start.h"

#include <algorithm>
#include <cmath>

#include "core/modes/strain_space_mode.h"

namespace modalfold {
namespace {

/// The coarse fold only guides the fine one: where it needs sub-steps below this fraction of
/// a nominal step, it is given up rather than followed down to the fine request's smallest.
constexpr double kCoarseMinStepFraction = 1.0 / 64.0;

/// Whether coefficient a lies beyond b in the fold's direction.
bool beyond(double a, double b, double nominal) { return nominal >= 0.0 ? a > b : a < b; }

/// The mesh's nested grid where it is large enough to guide a fold.
std::optional<NestedGrid> nested_grid_of(const TriangleMesh& mesh) {
  std::optional<NestedGrid> grid = coarsen_grid(mesh);
  if (!grid || std::min(grid->cells_x, grid->cells_y) < kMinCoarseCells) return std::nullopt;
  return grid;
}

/// The fine fold's iteration callback for this grid's solves: each reported one level
/// coarser, and the caller's answer (cancellation) passed on.
NewtonCallback coarser_iterations(const NewtonCallback& fine) {
  if (!fine) return {};
  return [fine](const NewtonIterationInfo& info) {
    NewtonIterationInfo coarser = info;
    ++coarser.coarse_level;
    return fine(coarser);
  };
}

}  // namespace

std::optional<NestedGrid> coarse_start_grid(const Sheet& sheet,
                                            const ExtrapolationRequest& request) {
  if (!request.coarse_start || request.method != ExtrapolationMethod::kStrainSpace ||
      !sheet.spec().boundary.empty()) {
    return std::nullopt;
  }
  return nested_grid_of(sheet.mesh());
}

int coarse_start_levels(const Sheet& sheet) {
  if (!sheet.spec().boundary.empty()) return 0;
  int levels = 0;
  for (auto grid = nested_grid_of(sheet.mesh()); grid; grid = nested_grid_of(grid->coarse)) {
    ++levels;
  }
  return levels;
}

std::unique_ptr<CoarseStart> CoarseStart::create(const ScheduleContext& fine,
                                                 double activation_distance) {
  std::optional<NestedGrid> grid = coarse_start_grid(fine.sheet, fine.request);
  if (!grid) return nullptr;
  SheetSpec spec = fine.sheet.spec();
  spec.mesh = grid->coarse;
  StatusOr<Sheet> sheet = Sheet::create(std::move(spec));
  if (!sheet.ok()) return nullptr;
  std::unique_ptr<CoarseStart> coarse(
      new CoarseStart(std::move(*grid), std::move(*sheet), fine, activation_distance));
  const StatusOr<bool> started = coarse->continuation_->start();
  if (!started.ok() || !*started) return nullptr;
  coarse->kept_.push_back(coarse->continuation_->accepted_state());
  return coarse;
}

CoarseStart::CoarseStart(NestedGrid grid, Sheet sheet, const ScheduleContext& fine,
                         double activation_distance)
    : grid_(std::move(grid)),
      sheet_(std::move(sheet)),
      u_(restrict_to_coarse(grid_, fine.u)),
      request_(fine.request),
      callbacks_{coarser_iterations(fine.callbacks.on_iteration), {}},
      context_{sheet_, modes_, request_, callbacks_, u_, fine.extent, result_} {
  // The same coefficient is the same fold on both grids: u sampled at the coarse vertices is
  // the same displacement field, and its strain-space mode the coarse grid's rest strains of it.
  modes_.vectors = u_;
  modes_.eigenvalues = Eigen::VectorXd::Zero(1);
  request_.modes = {{0, 1.0}};
  request_.keep_positions = false;
  request_.min_step_fraction = std::max(request_.min_step_fraction, kCoarseMinStepFraction);
  if (activation_distance > 0.0) request_.contact.activation_distance = activation_distance;
  request_.newton.memory_limit_bytes /= kCoarseMemoryDivisor;
  request_.newton.memory_grant = {};
  result_.rest_strain_direction = strain_space_mode(sheet_, u_);
  continuation_ = std::make_unique<StrainSpaceContinuation>(context_);
}

CoarseStart::~CoarseStart() = default;

std::optional<CoarseState> CoarseStart::start_at(double c, int& iterations) {
  if (failed_) return std::nullopt;
  const double nominal = context_.extent.nominal;
  if (beyond(continuation_->coefficient(), c, nominal)) {
    while (kept_.size() > 1 && beyond(kept_.back().c, c, nominal)) kept_.pop_back();
    if (!continuation_->return_to(kept_.back())) {
      failed_ = true;
      return std::nullopt;
    }
  }
  StepRecord record;
  SolveResult solved;
  bool escaped = false;
  const bool advanced = continuation_->advance_to(c, record, solved, escaped);
  iterations += record.newton_iterations + record.coarse_newton_iterations;
  if (!advanced) {
    failed_ = true;
    return std::nullopt;
  }
  if (kept_.size() == static_cast<std::size_t>(kKeptCoarseStates)) kept_.erase(kept_.begin() + 1);
  kept_.push_back(continuation_->accepted_state());
  return CoarseState{prolong(grid_, continuation_->positions()), record.snapped};
}

}  // namespace modalfold
