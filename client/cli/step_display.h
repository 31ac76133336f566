#pragma once
/// What the output files of `run` and `extrapolate` show (--tile MxN): the scene's own mesh,
/// or for a boundary-condition cell the whole it stands for (docs/model.md#boundary-conditions) — a
/// periodic cell tiled M×N times, or a mirror part mirrored into its symmetric whole (only 1x1
/// applies). The server streams the cell's positions and lattice; the copies are made here with
/// core's sheet_tiling along the step's lattice (it moves under a free lattice), welded into one
/// mesh whose hinges and strains a display Sheet evaluates.

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/cli/local_sheet.h"

namespace modalfold::cli {

/// Copies along the two lattice vectors.
struct TileCount {
  int m = 1;
  int n = 1;
};

/// "MxN" with 1 <= M, N <= kMaxTileCopies. Errors name --tile and quote the text.
StatusOr<TileCount> parse_tile(const std::string& text);
inline constexpr int kMaxTileCopies = 32;
/// Adds --tile MxN to a subcommand that writes step files.
void add_tile_flag(CLI::App& command, std::string& text);
/// --mesh-format obj|ply: the format of the per-step meshes (default obj).
void add_mesh_format_flag(CLI::App& command, std::string& format);

class StepDisplay {
 public:
  /// Without a tile count the scene's mesh as it is. With one, INVALID_ARGUMENT (naming
  /// --tile) unless the scene is periodic (any M×N) or mirrored (1x1), not both.
  static StatusOr<StepDisplay> create(const LocalSheet& sheet,
                                      const std::optional<TileCount>& tile);
  /// The same from the --tile text (empty: no tiling).
  static StatusOr<StepDisplay> create(const LocalSheet& sheet, const std::string& tile_text);

  /// Number of cell copies shown (1 without tiling).
  int copies() const { return copies_; }
  /// Writes a step's positions, tiled, as OBJ.
  Status write_step_mesh(const StepRecord& step, const std::string& path) const;
  /// The empty sequence and one frame of the mesh shown; a frame's energies are the whole's
  /// (copies × the cell's), its strains and fold angles those of the shown mesh.
  FoldingSequence sequence(const std::string& title) const;
  FoldingFrame frame(const StepRecord& step) const;

 private:
  StepDisplay(const LocalSheet& cell, std::shared_ptr<const LocalSheet> whole,
              std::optional<TileCount> tile, std::vector<int> weld, int copies);
  /// The step with positions of the shown mesh (centred at their centroid, like the cell's).
  StepRecord shown(const StepRecord& step) const;
  const LocalSheet* cell_;
  std::shared_ptr<const LocalSheet> whole_;  ///< null without tiling
  std::optional<TileCount> tile_;            ///< set for a periodic cell
  std::vector<int> weld_;                    ///< copies' vertices → shown vertices
  int copies_ = 1;
};

}  // namespace modalfold::cli
