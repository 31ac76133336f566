#pragma once
/// Display and analysis copies of a boundary-condition cell: the periodic cell tiled m×n
/// times, or the part mirrored into its symmetric whole (docs/model.md#boundary-conditions).

#include <Eigen/Core>
#include <vector>

#include "core/mesh/triangle_mesh.h"
#include "core/model/sheet_spec.h"

namespace modalfold {

/// m×n translated copies of the cell with positions x (3n). Seam vertices are duplicated;
/// weld_vertices merges them when a single connected mesh is needed.
TriangleMesh tile_periodic(const TriangleMesh& cell, const Eigen::VectorXd& x,
                           const PeriodicBoundary& periodic, int m, int n);

/// The part with positions x mirrored successively across each plane (2^k copies); mirrored
/// copies have their faces reversed so that all stay counter-clockwise.
TriangleMesh mirror_whole(const TriangleMesh& part, const Eigen::VectorXd& x,
                          const std::vector<MirrorPlane>& planes);

/// Merges vertices closer than `tolerance` [m] (keeps the first), dropping no faces.
TriangleMesh weld_vertices(const TriangleMesh& mesh, double tolerance);

/// The welding as a map: for every vertex of `mesh`, its vertex in weld_vertices(mesh,
/// tolerance). Computed once at rest, it welds every deformed copy alike (welded()), even
/// where round-off has moved seam duplicates apart.
std::vector<int> weld_map(const TriangleMesh& mesh, double tolerance);
/// The mesh with vertices merged by `map` (each kept vertex takes its first source's position).
TriangleMesh welded(const TriangleMesh& mesh, const std::vector<int>& map);

/// Positions x (3n) of a mirror part that were translated, e.g. centred at their centroid,
/// moved back so that the vertex nearest each plane at rest (`reference`, 3n) lies on it again
/// — what mirror_whole needs. Only the planes' normal components move.
Eigen::VectorXd onto_mirror_planes(const Eigen::VectorXd& x, const Eigen::VectorXd& reference,
                                   const std::vector<MirrorPlane>& planes);

}  // namespace modalfold
