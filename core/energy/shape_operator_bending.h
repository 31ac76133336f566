#pragma once
/// Shape-operator bending (Gingold et al. 2004, Grinspun et al. 2006; orthotropic energy of
/// Garg et al. 2007; docs/model.md#shape-operator-bending).
///
/// Per triangle, from its three hinges i (edge i opposite corner i):
///   S = Σᵢ thetaᵢ |ēᵢ| / (2 Ā) t̂ᵢ t̂ᵢᵀ            (2×2, material frame, [1/m])
///   W_S = (Ā h³ / 24) vᵀ C v,  v = [ΔS00, ΔS11, 2 ΔS01],  ΔS = S − S_rest
/// which, for the consistent c = η Y⁰Y¹ / (2 (Y⁰Y¹ − (Y⁰¹)²)), is the form in docs/model.md
/// c (Y⁰ΔS00² + Y¹ΔS11² + 2Y⁰¹ΔS00ΔS11) + 2 η G⁰¹ ΔS01², and in the isotropic case the
/// Kirchhoff plate energy (D/2) Ā (κ00² + κ11² + 2ν κ00 κ11 + 2(1−ν) κ01²).
///
/// Stencil (6 vertices, 18 DOFs): [v0 v1 v2 f0 f1 f2], fᵢ the flap across edge i.
/// A boundary edge has no flap: its weight is zero and its flap slot is ignored (any value).
/// Sign: S inherits the hinge sign of dihedral_angle.h, so an upward paraboloid
/// z = ½ κ x² (normal +z) has S = diag(−κ, 0).

#include <Eigen/Core>
#include <array>

#include "core/energy/stencil_types.h"

namespace modalfold {

struct ShapeOperatorRest {
  /// wᵢ = |ēᵢ| / (2 Ā) [t0², t1², t0 t1] (the tensor t̂ᵢt̂ᵢᵀ as [00, 11, 01]); zero when edge i
  /// is on the boundary.
  std::array<Eigen::Vector3d, 3> edge_weights;
  std::array<bool, 3> has_flap = {false, false, false};
  double bending_factor = 0.0;  ///< Ā h³ / 24 [m⁵ → J with C in Pa and S in 1/m]
};

/// Rest data from rest positions, the triangle's material frame (d0, d1), thickness and
/// which edges have neighbours.
ShapeOperatorRest shape_operator_rest(const Eigen::Vector3d& X0, const Eigen::Vector3d& X1,
                                      const Eigen::Vector3d& X2, const Eigen::Vector3d& d0,
                                      const Eigen::Vector3d& d1, double thickness,
                                      const std::array<bool, 3>& has_flap);

/// Local dihedral stencil of edge i in the 6-vertex stencil: {i+1, i+2, i, 3+i} (mod 3 for
/// the first three), i.e. edge v_{i+1}→v_{i+2} (counter-clockwise in this face), flap vᵢ of
/// this face, flap fᵢ of the neighbour.
std::array<int, 4> shape_operator_hinge_stencil(int edge);

/// S as [S00, S11, S01]; optionally its Jacobian (3×18).
Eigen::Vector3d shape_operator(const Vector18d& x, const ShapeOperatorRest& rest,
                               Eigen::Matrix<double, 3, 18>* jacobian = nullptr);

/// W_S and optional gradient / Hessian. `rest_shape` = S_rest as [S00, S11, S01];
/// `stiffness` = C [Pa] in the material frame.
double shape_operator_energy(const Vector18d& x, const ShapeOperatorRest& rest,
                             const Eigen::Matrix3d& stiffness, const Eigen::Vector3d& rest_shape,
                             Vector18d* gradient = nullptr, Matrix18d* hessian = nullptr);

/// d(∇W_S)/d(S_rest) applied to a rest-strain change `direction` ([ΔS00, ΔS11, ΔS01]).
Vector18d shape_operator_rest_force_derivative(const Vector18d& x, const ShapeOperatorRest& rest,
                                               const Eigen::Matrix3d& stiffness,
                                               const Eigen::Vector3d& direction);

}  // namespace modalfold
