#include "core/material/material.h"

#include <cmath>
#include <sstream>

namespace modalfold {
namespace {

std::string describe(const char* field, const char* rule, double value) {
  std::ostringstream out;
  out.precision(17);
  out << field << " must " << rule << ", got " << value;
  return out.str();
}

Status check_positive(const char* field, double value) {
  if (!std::isfinite(value) || value <= 0.0)
    return invalid_argument(describe(field, "be > 0", value));
  return {};
}

}  // namespace

StatusOr<MaterialConstants> derive_constants(const IsotropicMaterial& m) {
  MODALFOLD_RETURN_IF_ERROR(check_positive("youngs_modulus", m.youngs_modulus));
  MODALFOLD_RETURN_IF_ERROR(check_positive("thickness", m.thickness));
  MODALFOLD_RETURN_IF_ERROR(check_positive("density", m.density));
  const double nu = m.poisson_ratio;
  if (!std::isfinite(nu) || nu <= -1.0 || nu >= 0.5) {
    return invalid_argument(describe("poisson_ratio", "satisfy -1 < nu < 0.5", nu));
  }
  MaterialConstants c;
  c.isotropic = true;
  c.thickness = m.thickness;
  c.density = m.density;
  c.lame_mu = m.youngs_modulus / (2.0 * (1.0 + nu));
  c.lame_lambda = m.youngs_modulus * nu / (1.0 - nu * nu);
  const double scale = m.youngs_modulus / (1.0 - nu * nu);
  c.plane_stress << scale, scale * nu, 0.0,  //
      scale * nu, scale, 0.0,                //
      0.0, 0.0, c.lame_mu;
  c.hinge_stiffness = m.youngs_modulus * std::pow(m.thickness, 3) / (24.0 * (1.0 - nu * nu));
  return c;
}

StatusOr<MaterialConstants> derive_constants(const OrthotropicMaterial& m) {
  MODALFOLD_RETURN_IF_ERROR(check_positive("youngs_modulus_0", m.youngs_modulus_0));
  MODALFOLD_RETURN_IF_ERROR(check_positive("youngs_modulus_1", m.youngs_modulus_1));
  MODALFOLD_RETURN_IF_ERROR(check_positive("shear_modulus_01", m.shear_modulus_01));
  MODALFOLD_RETURN_IF_ERROR(check_positive("thickness", m.thickness));
  MODALFOLD_RETURN_IF_ERROR(check_positive("density", m.density));
  if (!std::isfinite(m.poisson_ratio_01)) {
    return invalid_argument(describe("poisson_ratio_01", "be finite", m.poisson_ratio_01));
  }
  if (!(std::abs(m.direction_angle) <= kMaxDirectionAngle)) {
    return invalid_argument(describe(
        "direction_angle", "be within [-2 pi, 2 pi] (one turn either way)", m.direction_angle));
  }
  const double y0 = m.youngs_modulus_0;
  const double y1 = m.youngs_modulus_1;
  const double y01 = m.poisson_ratio_01 * y1;  // Y^01 = nu_01 Y^1 = nu_10 Y^0
  const double determinant = y0 * y1 - y01 * y01;
  if (!(determinant > 0.0)) {
    std::ostringstream out;
    out.precision(17);
    out << "orthotropic stability requires Y0*Y1 > (nu_01*Y1)^2, got Y0*Y1 = " << y0 * y1
        << " and (nu_01*Y1)^2 = " << y01 * y01;
    return invalid_argument(out.str());
  }
  MaterialConstants c;
  c.isotropic = false;
  c.thickness = m.thickness;
  c.density = m.density;
  c.direction_angle = m.direction_angle;
  // Plane-stress compliance inverse: C00 = Y0^2 Y1 / det etc.; equals Y0/(1 - nu01 nu10).
  const double factor = y0 * y1 / determinant;
  c.plane_stress << factor * y0, factor * y01, 0.0,  //
      factor * y01, factor * y1, 0.0,                //
      0.0, 0.0, m.shear_modulus_01;
  return c;
}

}  // namespace modalfold
