#include "scene/scene_material.h"

#include <cmath>
#include <numbers>

#include "scene/field_error.h"

namespace modalfold::scene {
namespace {

/// One turn either way (kMaxDirectionAngle in degrees; 360 · pi / 180 rounds to 2 pi exactly).
constexpr double kMaxDirectionAngleDeg = 360.0;

constexpr const char* kUnsetHint =
    " (0 reads as unset; every field of a given material is required)";

Status positive(std::string_view path, double value, std::string_view unit) {
  if (value == 0)
    return field_error(path, fmt::format("must be > 0 [{}], got 0{}", unit, kUnsetHint));
  if (!std::isfinite(value)) return field_error(path, fmt::format("must be finite, got {}", value));
  if (value < 0) return field_error(path, fmt::format("must be > 0 [{}], got {}", unit, value));
  return {};
}

Status poisson(std::string_view path, double value) {
  if (value == 0) return field_error(path, fmt::format("must be non-zero, got 0{}", kUnsetHint));
  if (!std::isfinite(value) || value <= -1 || value >= 0.5) {
    return field_error(path, fmt::format("must satisfy -1 < nu < 0.5, got {}", value));
  }
  return {};
}

StatusOr<Material> isotropic(const v1::IsotropicMaterial& m) {
  constexpr std::string_view p = "material.isotropic";
  MODALFOLD_RETURN_IF_ERROR(
      positive(fmt::format("{}.youngs_modulus", p), m.youngs_modulus(), "Pa"));
  MODALFOLD_RETURN_IF_ERROR(poisson(fmt::format("{}.poisson_ratio", p), m.poisson_ratio()));
  MODALFOLD_RETURN_IF_ERROR(positive(fmt::format("{}.thickness", p), m.thickness(), "m"));
  MODALFOLD_RETURN_IF_ERROR(positive(fmt::format("{}.density", p), m.density(), "kg/m^3"));
  IsotropicMaterial out;
  out.youngs_modulus = m.youngs_modulus();
  out.poisson_ratio = m.poisson_ratio();
  out.thickness = m.thickness();
  out.density = m.density();
  const auto constants = derive_constants(out);
  if (!constants.ok()) return with_field(p, constants.status());
  return Material{out};
}

StatusOr<Material> orthotropic(const v1::OrthotropicMaterial& m) {
  constexpr std::string_view p = "material.orthotropic";
  MODALFOLD_RETURN_IF_ERROR(
      positive(fmt::format("{}.youngs_modulus_0", p), m.youngs_modulus_0(), "Pa"));
  MODALFOLD_RETURN_IF_ERROR(
      positive(fmt::format("{}.youngs_modulus_1", p), m.youngs_modulus_1(), "Pa"));
  const std::string nu_path = fmt::format("{}.poisson_ratio_01", p);
  if (m.poisson_ratio_01() == 0) {
    return field_error(nu_path, fmt::format("must be non-zero, got 0{}", kUnsetHint));
  }
  // Positive-definite plane-stress stiffness needs nu_01^2 < Y0 / Y1 (Y01 = nu_01 Y1).
  const double nu = m.poisson_ratio_01();
  const double bound = std::sqrt(m.youngs_modulus_0() / m.youngs_modulus_1());
  if (!std::isfinite(nu) || std::abs(nu) >= bound) {
    return field_error(nu_path,
                       fmt::format("must satisfy |nu_01| < sqrt(Y0 / Y1) = {}, got {}", bound, nu));
  }
  MODALFOLD_RETURN_IF_ERROR(
      positive(fmt::format("{}.shear_modulus_01", p), m.shear_modulus_01(), "Pa"));
  MODALFOLD_RETURN_IF_ERROR(positive(fmt::format("{}.thickness", p), m.thickness(), "m"));
  MODALFOLD_RETURN_IF_ERROR(positive(fmt::format("{}.density", p), m.density(), "kg/m^3"));
  if (!(std::abs(m.direction_angle_deg()) <= kMaxDirectionAngleDeg)) {
    return field_error(
        fmt::format("{}.direction_angle_deg", p),
        fmt::format("must be within [-360, 360] degrees, got {}", m.direction_angle_deg()));
  }
  OrthotropicMaterial out;
  out.youngs_modulus_0 = m.youngs_modulus_0();
  out.youngs_modulus_1 = m.youngs_modulus_1();
  out.poisson_ratio_01 = nu;
  out.shear_modulus_01 = m.shear_modulus_01();
  out.thickness = m.thickness();
  out.density = m.density();
  out.direction_angle = m.direction_angle_deg() * std::numbers::pi / 180.0;
  const auto constants = derive_constants(out);
  if (!constants.ok()) return with_field(p, constants.status());
  return Material{out};
}

}  // namespace

StatusOr<Material> to_material(const v1::Scene& scene) {
  switch (scene.material().kind_case()) {
    case v1::Material::kIsotropic:
      return isotropic(scene.material().isotropic());
    case v1::Material::kOrthotropic:
      return orthotropic(scene.material().orthotropic());
    case v1::Material::KIND_NOT_SET:
      break;
  }
  return Material{IsotropicMaterial{}};  // the paper's material (core's defaults)
}

}  // namespace modalfold::scene
