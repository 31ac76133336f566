#pragma once
/// Sheet materials (docs/model.md#sheet): isotropic or orthotropic, with the derived constants
/// every energy uses computed here, once. Units: Pa, m, kg/m^3, radians.

#include <Eigen/Core>
#include <numbers>

#include "core/common/status.h"

namespace modalfold {

struct IsotropicMaterial {
  double youngs_modulus = 4.0e6;  ///< Y [Pa]; the paper's default
  double poisson_ratio = 0.2;     ///< nu, -1 < nu < 0.5
  double thickness = 1.0e-3;      ///< h [m]
  double density = 500.0;         ///< rho [kg/m^3]
};

/// Orthotropic sheet (Garg et al. 2007): moduli along material directions d0, d1 in the
/// reference plane; d0 makes `direction_angle` with the reference x axis.
struct OrthotropicMaterial {
  double youngs_modulus_0 = 0.4e6;  ///< Y^0 [Pa] along d0
  double youngs_modulus_1 = 4.0e6;  ///< Y^1 [Pa] along d1
  double poisson_ratio_01 = 0.2;    ///< nu_01, with Y^01 = nu_01 Y^1 = nu_10 Y^0
  double shear_modulus_01 = 0.5e6;  ///< G^01 [Pa]
  double thickness = 1.0e-3;        ///< h [m]
  double density = 500.0;           ///< rho [kg/m^3]
  double direction_angle =
      0.0;  ///< angle of d0 from the x axis [rad], |angle| <= kMaxDirectionAngle
};

/// Largest |direction_angle| accepted [rad]: one turn either way names every direction. An
/// angle of 1e300 degrees is finite but names none: its residue modulo a turn is lost to
/// rounding (the spacing of doubles there is ~1e284), so cos and sin of it are noise.
inline constexpr double kMaxDirectionAngle = 2.0 * std::numbers::pi;

/// Everything the energies need, derived in one place.
/// Plane-stress stiffness in Voigt form, strain vector [e00, e11, 2 e01] in the material
/// frame: the membrane density is (h/2) e^T C e and the shape-operator bending density is
/// (h^3/24) dS^T C dS. For the isotropic case C = Y/(1-nu^2) [1 nu 0; nu 1 0; 0 0 (1-nu)/2],
/// i.e. the plane-stress Lame pair mu = Y/(2(1+nu)), lambda = Y nu/(1-nu^2) of
/// docs/model.md#membrane; for the orthotropic one it reproduces
/// docs/model.md#shape-operator-bending with c = eta Y0 Y1/(2(Y0 Y1 - Y01^2)).
struct MaterialConstants {
  bool isotropic = true;
  double thickness = 0.0;
  double density = 0.0;
  double direction_angle = 0.0;  ///< d0 from the reference x axis [rad]
  Eigen::Matrix3d plane_stress;  ///< C [Pa], Voigt, material frame
  double lame_mu = 0.0;          ///< isotropic only [Pa]
  double lame_lambda = 0.0;      ///< isotropic only, plane stress [Pa]
  double hinge_stiffness = 0.0;  ///< k_b = Y h^3 / (24 (1 - nu^2)) [J]; isotropic only
};

/// Validates and derives. Errors name the field and the value received, e.g.
/// "poisson_ratio must satisfy -1 < nu < 0.5, got 0.5".
StatusOr<MaterialConstants> derive_constants(const IsotropicMaterial& material);
StatusOr<MaterialConstants> derive_constants(const OrthotropicMaterial& material);

}  // namespace modalfold
