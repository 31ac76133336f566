#pragma once
/// A regular grid sheet and the grid of half its cells nested in it (docs/model.md#coarse-starts):
/// every coarse triangle is the union of four fine ones, so a coarse shape carries over to
/// the fine vertices by linear interpolation, exactly where the grids share a vertex.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "core/mesh/triangle_mesh.h"

namespace modalfold {

struct NestedGrid {
  TriangleMesh coarse;
  /// For every coarse vertex, the fine vertex at the same place.
  std::vector<int> fine_vertex;
  /// For every fine vertex, the coarse triangle's corners around it and its barycentric
  /// weights there.
  std::vector<std::array<int, 3>> corners;
  std::vector<std::array<double, 3>> weights;
  int cells_x = 0;  ///< of the coarse grid
  int cells_y = 0;
};

/// The nested grid of `fine` when it is a planar axis-aligned grid of nx × ny equal cells (z
/// constant), nx and ny even, every cell split by the same diagonal (as rectangle_sheet's
/// uniform pattern); none otherwise. The coarse faces keep the fine faces' winding.
std::optional<NestedGrid> coarsen_grid(const TriangleMesh& fine);

/// A coarse field (3 per coarse vertex) interpolated at the fine vertices.
Eigen::VectorXd prolong(const NestedGrid& grid, const Eigen::VectorXd& coarse);

/// A fine field (3 per fine vertex) sampled at the coarse vertices.
Eigen::VectorXd restrict_to_coarse(const NestedGrid& grid, const Eigen::VectorXd& fine);

}  // namespace modalfold
