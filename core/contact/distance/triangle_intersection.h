#pragma once
/// Exact-in-practice triangle–triangle intersection, the oracle for "no step intersects".
///
/// Predicates: orient3d(a, b, c, d) = sign of det[b − a, c − a, d − a]. It is evaluated in
/// double with a forward error bound (kOrientErrorFactor · the permanent of the same
/// determinant, the absolute-value sum of its terms); when |det| is within the bound the
/// determinant is recomputed in long double from the original coordinates (64-bit mantissa on
/// x86), and when that is still within its own bound the sign is reported as 0 (degenerate:
/// coplanar within ~1e-19 relative). Zero signs count as touching, so the test errs on the
/// side of reporting an intersection. orient2d likewise for the coplanar case.
///
/// Two triangles intersect iff an edge of one meets the other (segment–triangle tests), or,
/// when coplanar, their 2D projections overlap (edge crossings or containment).

#include <Eigen/Core>

#include "core/mesh/triangle_mesh.h"

namespace modalfold {

/// Relative forward-error factor of the 3×3 determinant in double (a few ulps per term, with
/// room to spare): |det_computed − det| <= kOrientErrorFactor · permanent.
inline constexpr double kOrientErrorFactor = 1e-14;

/// −1, 0, +1.
int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d);

/// Whether the closed segment [p, q] and the closed triangle (a, b, c) share a point.
bool segment_triangle_intersect(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c);

/// Whether the closed triangles (a0, a1, a2) and (b0, b1, b2) share a point.
bool triangles_intersect(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                         const Eigen::Vector3d& a2, const Eigen::Vector3d& b0,
                         const Eigen::Vector3d& b1, const Eigen::Vector3d& b2);

/// Whether two faces of `mesh` that share no vertex intersect at positions x (3 #V);
/// faces sharing a vertex or an edge are adjacent and skipped. O(F log F) via the spatial hash.
bool mesh_self_intersects(const TriangleMesh& mesh, const Eigen::VectorXd& x);

}  // namespace modalfold
