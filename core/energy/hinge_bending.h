#pragma once
/// Dihedral-hinge bending (Grinspun et al. 2003; docs/model.md#hinge-bending):
///
///   W_H = k (theta − theta_rest)²,   k = 3 k_b |ē|² / (A1 + A2)
///
/// with k_b = Y h³ / (24 (1 − ν²)) and rest edge length |ē| and rest face areas A1, A2.
/// theta − theta_rest is wrapped into (−π, π] so folds approaching 180° stay smooth.
/// Stencil [x0 x1 x2 x3] as in dihedral_angle.h.

#include "core/energy/stencil_types.h"

namespace modalfold {

/// k of one hinge from its rest geometry [J].
double hinge_weight(double hinge_stiffness, double rest_edge_length, double rest_area_0,
                    double rest_area_1);

/// Angle difference wrapped into (−π, π].
double wrapped_angle_difference(double theta, double theta_rest);

/// W_H and optional gradient / Hessian.
double hinge_energy(const Vector12d& x, double weight, double rest_angle,
                    Vector12d* gradient = nullptr, Matrix12d* hessian = nullptr);

/// d(∇W_H)/d(theta_rest) = −2 k ∇theta: the mixed derivative used by the continuation
/// predictor and adjoint sensitivities.
Vector12d hinge_rest_angle_force_derivative(const Vector12d& x, double weight);

}  // namespace modalfold
