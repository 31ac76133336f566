#include "scene/solver_settings.h"

#include <cmath>

#include "scene/field_error.h"

namespace modalfold::scene {
namespace {

struct Preset {
  double newton_tolerance;
  int newton_max_iterations;
  double armijo;
  double backtrack;
  int line_search_steps;
  double eigen_tolerance;
  int krylov_size;
  int extrapolation_steps;
  double min_step_fraction;
  double contact_activation_fraction;
};

// The table documented (with the reasons) in solver_settings.h.
constexpr Preset kDraft{1e-5, 50, 1e-4, 0.5, 20, 1e-6, 0, 6, 1.0 / 64.0, 0.1};
constexpr Preset kBalanced{1e-8, 100, 1e-4, 0.5, 40, 1e-10, 0, 20, 1.0 / 1024.0, 0.1};
constexpr Preset kPrecise{1e-10, 200, 1e-4, 0.5, 60, 1e-12, 0, 40, 1.0 / 4096.0, 0.05};

/// The preset of QUALITY_UNSPECIFIED: the one place the default quality is chosen
/// (docs/tradeoff.md says why).
constexpr const Preset& kDefaultPreset = kBalanced;

const Preset& preset_of(v1::Quality quality) {
  switch (quality) {
    case v1::QUALITY_DRAFT:
      return kDraft;
    case v1::QUALITY_BALANCED:
      return kBalanced;
    case v1::QUALITY_PRECISE:
      return kPrecise;
    default:
      return kDefaultPreset;
  }
}

constexpr int kMaxThreads = 1024;
constexpr int kMaxNewtonIterations = 100000;
constexpr int kMaxKrylovSize = 100000;
/// Beyond ~1000 halvings (backtrack 0.5) a step is below double precision anyway.
constexpr int kMaxLineSearchSteps = 1000;

}  // namespace

QualitySettings resolve_quality(const v1::SolverSettings& settings) {
  const Preset& preset = preset_of(settings.quality());
  QualitySettings out;
  out.newton.tolerance = preset.newton_tolerance;
  out.newton.max_iterations = preset.newton_max_iterations;
  out.newton.armijo = preset.armijo;
  out.newton.backtrack = preset.backtrack;
  out.newton.max_line_search_steps = preset.line_search_steps;
  out.modes.tolerance = preset.eigen_tolerance;
  out.modes.krylov_size = preset.krylov_size;
  out.extrapolation_steps = preset.extrapolation_steps;
  out.min_step_fraction = preset.min_step_fraction;
  out.contact_activation_fraction = preset.contact_activation_fraction;

  if (settings.newton_tolerance() > 0) out.newton.tolerance = settings.newton_tolerance();
  if (settings.newton_max_iterations() > 0) {
    out.newton.max_iterations = settings.newton_max_iterations();
  }
  if (settings.armijo() > 0) out.newton.armijo = settings.armijo();
  if (settings.backtrack() > 0) out.newton.backtrack = settings.backtrack();
  if (settings.line_search_steps() > 0) {
    out.newton.max_line_search_steps = settings.line_search_steps();
  }
  if (settings.eigen_tolerance() > 0) out.modes.tolerance = settings.eigen_tolerance();
  if (settings.krylov_size() > 0) out.modes.krylov_size = settings.krylov_size();
  if (settings.min_step_fraction() > 0) out.min_step_fraction = settings.min_step_fraction();
  if (settings.threads() > 0) {
    out.newton.threads = settings.threads();
    out.modes.threads = settings.threads();
  }
  out.modes.mass = to_core_mass(settings.mass());
  if (settings.project_hessian()) out.newton.projection = HessianProjection::kPerElement;
  if (settings.straight_line_search()) out.newton.follow_rotations = false;
  if (settings.no_coarse_start()) out.coarse_start = false;
  return out;
}

void apply_quality(const QualitySettings& quality, ExtrapolationRequest& request) {
  request.newton = quality.newton;
  request.min_step_fraction = quality.min_step_fraction;
  request.steps = quality.extrapolation_steps;
  request.coarse_start = quality.coarse_start;
}

ContactOptions contact_options(const ContactOptions& scene_contact, const QualitySettings& quality,
                               const Sheet& sheet) {
  ContactOptions out = scene_contact;
  if (out.activation_distance <= 0.0 && out.mode != ContactMode::kOff) {
    out.activation_distance =
        default_activation_distance(sheet, quality.contact_activation_fraction);
  }
  return out;
}

Status validate_solver_settings(const v1::SolverSettings& s, std::string_view path) {
  const auto field = [&](std::string_view name) { return fmt::format("{}.{}", path, name); };
  if (!v1::Quality_IsValid(s.quality())) {
    return field_error(field("quality"), fmt::format("unknown value {}", s.quality()));
  }
  if (!v1::MassModel_IsValid(s.mass())) {
    return field_error(field("mass"), fmt::format("unknown value {}", s.mass()));
  }
  const auto tolerance = [&](std::string_view name, double value) -> Status {
    if (!std::isfinite(value) || value < 0 || value >= 1) {
      return field_error(field(name), fmt::format("must be in [0, 1) (0 = preset), got {}", value));
    }
    return {};
  };
  MODALFOLD_RETURN_IF_ERROR(tolerance("newton_tolerance", s.newton_tolerance()));
  MODALFOLD_RETURN_IF_ERROR(tolerance("eigen_tolerance", s.eigen_tolerance()));
  // Line-search constants: 0 = preset; 1 would accept no step (Armijo) or never shrink.
  MODALFOLD_RETURN_IF_ERROR(tolerance("armijo", s.armijo()));
  MODALFOLD_RETURN_IF_ERROR(tolerance("backtrack", s.backtrack()));
  const double fraction = s.min_step_fraction();
  if (!std::isfinite(fraction) || fraction < 0 || fraction > 1) {
    return field_error(field("min_step_fraction"),
                       fmt::format("must be in [0, 1] (0 = preset), got {}", fraction));
  }
  const auto count = [&](std::string_view name, int value, int max) -> Status {
    if (value < 0 || value > max) {
      return field_error(field(name),
                         fmt::format("must be in [0, {}] (0 = preset), got {}", max, value));
    }
    return {};
  };
  MODALFOLD_RETURN_IF_ERROR(
      count("newton_max_iterations", s.newton_max_iterations(), kMaxNewtonIterations));
  MODALFOLD_RETURN_IF_ERROR(count("krylov_size", s.krylov_size(), kMaxKrylovSize));
  MODALFOLD_RETURN_IF_ERROR(count("line_search_steps", s.line_search_steps(), kMaxLineSearchSteps));
  MODALFOLD_RETURN_IF_ERROR(count("threads", s.threads(), kMaxThreads));
  return {};
}

MassModel to_core_mass(v1::MassModel mass) {
  return mass == v1::MASS_MODEL_NONE ? MassModel::kNone : MassModel::kLumped;
}

v1::MassModel to_proto_mass(MassModel mass) {
  return mass == MassModel::kNone ? v1::MASS_MODEL_NONE : v1::MASS_MODEL_LUMPED;
}

const char* mass_model_name(MassModel mass) { return mass == MassModel::kNone ? "none" : "lumped"; }

}  // namespace modalfold::scene
