#pragma once
/// St. Venant–Kirchhoff membrane on a constant-strain triangle (docs/model.md#membrane).
///
///   F = [x1 - x0, x2 - x0] · Dm⁻¹        (3×2; Dm = rest edges in the material frame)
///   E = (FᵀF − I) / 2,  e = [E00, E11, 2 E01]
///   W = (h A / 2) eᵀ C e                 (C: plane-stress stiffness, material.h)
///
/// Stencil: the triangle's three vertices, DOFs [x0 x1 x2] (9). Units: J, N, N/m.

#include <Eigen/Core>

#include "core/energy/stencil_types.h"

namespace modalfold {

/// Rest data of one triangle, computed once.
struct MembraneRest {
  Eigen::Matrix2d inverse_rest_edges;  ///< Dm⁻¹
  double area = 0.0;                   ///< rest area A [m²]
};

/// Dm⁻¹ and A from the rest positions and the triangle's 2D material frame (d0, d1).
MembraneRest membrane_rest(const Eigen::Vector3d& X0, const Eigen::Vector3d& X1,
                           const Eigen::Vector3d& X2, const Eigen::Vector3d& d0,
                           const Eigen::Vector3d& d1);

/// Green–Lagrange strain E (2×2, material frame) of the deformed triangle.
Eigen::Matrix2d membrane_green_strain(const Vector9d& x, const MembraneRest& rest);

/// W and, through the optional out-pointers, its gradient and Hessian (shared intermediates).
/// `stiffness` = h · C [N/m].
double membrane_energy(const Vector9d& x, const MembraneRest& rest,
                       const Eigen::Matrix3d& stiffness, Vector9d* gradient = nullptr,
                       Matrix9d* hessian = nullptr);

}  // namespace modalfold
