#pragma once
/// Signed dihedral angle of a hinge and its exact first and second derivatives.
///
/// Stencil [x0 x1 x2 x3]: edge x0→x1, flap x2 of face (x0, x1, x2), flap x3 of face
/// (x1, x0, x3), both counter-clockwise (mesh_topology.h, Hinge). With e = x1 − x0,
/// a = x2 − x0, b = x3 − x0 and face normals nA = e × a, nB = b × e:
///
///   theta = atan2((nA × nB)·ê, nA·nB) = atan2(−|e| det[e a b], (e·a)(e·b) − |e|²(a·b))
///
/// zero for a flat pair, negative when a flap turns toward the side its face's normal points
/// to (the reference implementation's sign). The atan2 form is smooth up to |theta| = π,
/// where the half-angle form 2 atan(s / (1 + c)) is singular (docs/model.md#hinge-bending).

#include <Eigen/Core>

#include "core/energy/stencil_types.h"

namespace modalfold {

/// theta [rad] in (−π, π]; and, through the optional out-pointers, d theta/dx (12) and
/// d² theta/dx² (12×12). A collapsed stencil (a face of zero area) yields theta = 0 with
/// zero derivatives, since the angle is undefined there.
double dihedral_angle(const Vector12d& x, Vector12d* gradient = nullptr,
                      Matrix12d* hessian = nullptr);

}  // namespace modalfold
