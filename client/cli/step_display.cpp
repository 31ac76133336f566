#include "client/cli/step_display.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>

#include "core/folding/step_metrics.h"
#include "core/mesh/mesh_io.h"
#include "core/model/sheet_tiling.h"

namespace modalfold::cli {
namespace {

/// Copies' duplicate seam vertices are merged when closer than this, relative to the mean
/// edge length: far below any edge, far above the round-off of the copies' transforms.
constexpr double kRelativeWeldTolerance = 1e-6;

/// The whole's vertices before welding: the cell's positions x copied by the boundary, a
/// periodic cell along `lattice` (the step's; the rest lattice when none is given).
TriangleMesh copies_of(const Sheet& cell, const Eigen::VectorXd& x,
                       const std::optional<TileCount>& tile,
                       const std::optional<LatticeVectors>& lattice = std::nullopt) {
  const BoundaryConditions& boundary = cell.spec().boundary;
  if (tile) {
    PeriodicBoundary periodic = *boundary.periodic;
    if (lattice) {
      periodic.lattice_vector_0 = (*lattice)[0];
      periodic.lattice_vector_1 = (*lattice)[1];
    }
    return tile_periodic(cell.mesh(), x, periodic, tile->m, tile->n);
  }
  return mirror_whole(cell.mesh(),
                      onto_mirror_planes(x, cell.reference_positions(), boundary.mirror_planes),
                      boundary.mirror_planes);
}

}  // namespace

StatusOr<TileCount> parse_tile(const std::string& text) {
  const Status bad = invalid_argument(fmt::format(
      "--tile: expected MxN with whole numbers 1 <= M, N <= {}, got '{}'", kMaxTileCopies, text));
  const std::size_t cross = text.find('x');
  if (cross == std::string::npos) return bad;
  TileCount tile;
  const char* begin = text.data();
  const char* end = begin + text.size();
  const auto first = std::from_chars(begin, begin + cross, tile.m);
  const auto second = std::from_chars(begin + cross + 1, end, tile.n);
  if (cross == 0 || first.ec != std::errc() || first.ptr != begin + cross ||
      second.ec != std::errc() || second.ptr != end || cross + 1 == text.size()) {
    return bad;
  }
  if (tile.m < 1 || tile.n < 1 || tile.m > kMaxTileCopies || tile.n > kMaxTileCopies) return bad;
  return tile;
}

void add_tile_flag(CLI::App& command, std::string& text) {
  command.add_option("--tile", text,
                     "Output files show the whole: a periodic cell tiled MxN times, a mirrored "
                     "part mirrored into its whole (1x1 only); step figures stay the cell's");
}

void add_mesh_format_flag(CLI::App& command, std::string& format) {
  command.add_option("--mesh-format", format, "Per-step mesh files: obj (default) or binary ply")
      ->check(CLI::IsMember({"obj", "ply"}));
}

StatusOr<StepDisplay> StepDisplay::create(const LocalSheet& sheet, const std::string& tile_text) {
  if (tile_text.empty()) return create(sheet, std::nullopt);
  StatusOr<TileCount> tile = parse_tile(tile_text);
  if (!tile.ok()) return tile.status();
  return create(sheet, *tile);
}

StatusOr<StepDisplay> StepDisplay::create(const LocalSheet& sheet,
                                          const std::optional<TileCount>& tile) {
  if (!tile) return StepDisplay(sheet, nullptr, std::nullopt, {}, 1);
  const Sheet& cell = sheet.sheet();
  const BoundaryConditions& boundary = cell.spec().boundary;
  const std::string asked = fmt::format("--tile {}x{}", tile->m, tile->n);
  if (boundary.periodic && !boundary.mirror_planes.empty()) {
    return invalid_argument(
        asked + ": the scene is both periodic and mirrored; only one kind can be tiled");
  }
  if (!boundary.periodic && boundary.mirror_planes.empty()) {
    return invalid_argument(asked + ": the scene has no periodic or mirror boundary to tile");
  }
  if (!boundary.periodic && (tile->m != 1 || tile->n != 1)) {
    return invalid_argument(
        asked + ": the scene is mirrored; its whole is one mirrored copy, use --tile 1x1");
  }
  const std::optional<TileCount> periodic_tile = boundary.periodic ? tile : std::nullopt;
  const TriangleMesh rest = copies_of(cell, cell.reference_positions(), periodic_tile);
  double tolerance = kRelativeWeldTolerance * cell.mean_edge_length();
  if (boundary.periodic) tolerance = std::max(tolerance, boundary.periodic->tolerance);
  std::vector<int> weld = weld_map(rest, tolerance);
  SheetSpec spec = cell.spec();
  spec.mesh = welded(rest, weld);
  spec.boundary = {};
  StatusOr<LocalSheet> whole = LocalSheet::build(std::move(spec));
  if (!whole.ok()) return whole.status();
  const int copies = rest.vertex_count() / cell.vertex_count();
  return StepDisplay(sheet, std::make_shared<const LocalSheet>(std::move(*whole)), periodic_tile,
                     std::move(weld), copies);
}

StepDisplay::StepDisplay(const LocalSheet& cell, std::shared_ptr<const LocalSheet> whole,
                         std::optional<TileCount> tile, std::vector<int> weld, int copies)
    : cell_(&cell),
      whole_(std::move(whole)),
      tile_(tile),
      weld_(std::move(weld)),
      copies_(copies) {}

StepRecord StepDisplay::shown(const StepRecord& step) const {
  StepRecord out = step;
  if (step.positions.size() != cell_->dof_count()) return out;  // the writer reports it
  out.positions = centred(
      flatten(welded(copies_of(cell_->sheet(), step.positions, tile_, step.lattice_vectors), weld_)
                  .vertices));
  out.energy.membrane *= copies_;
  out.energy.bending *= copies_;
  out.energy.contact *= copies_;
  return out;
}

Status StepDisplay::write_step_mesh(const StepRecord& step, const std::string& path) const {
  if (!whole_) return cell_->write_step_mesh(step, path);
  return whole_->write_step_mesh(shown(step), path);
}

FoldingSequence StepDisplay::sequence(const std::string& title) const {
  return whole_ ? whole_->sequence(title) : cell_->sequence(title);
}

FoldingFrame StepDisplay::frame(const StepRecord& step) const {
  return whole_ ? whole_->frame(shown(step)) : cell_->frame(step);
}

}  // namespace modalfold::cli
