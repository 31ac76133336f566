#include "server/request_plans.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/design/design_validation.h"
#include "core/model/sheet.h"
#include "core/modes/strain_space_mode.h"
#include "scene/field_error.h"
#include "scene/run_defaults.h"
#include "scene/scene_contact.h"
#include "scene/solver_settings.h"
#include "server/list_paging.h"

namespace modalfold::server {
namespace {

using scene::field_error;
using scene::field_vector3;
using scene::indexed;

constexpr int kMaxChunkValues = 1 << 22;
constexpr int kDefaultChunkValues = 65536;

struct CallSettings {
  scene::QualitySettings quality;
  MassModel mass = MassModel::kLumped;
};

StatusOr<CallSettings> call_settings(const v1::Scene& scene, const v1::SolverSettings* override_,
                                     v1::MassModel request_mass, std::string_view solver_path,
                                     std::string_view mass_path) {
  if (override_ != nullptr) {
    MODALFOLD_RETURN_IF_ERROR(scene::validate_solver_settings(*override_, solver_path));
  }
  if (!v1::MassModel_IsValid(request_mass)) {
    return field_error(mass_path, fmt::format("unknown value {}", static_cast<int>(request_mass)));
  }
  v1::SolverSettings merged = scene.solver();
  if (override_ != nullptr) merged.MergeFrom(*override_);
  if (request_mass != v1::MASS_MODEL_UNSPECIFIED) merged.set_mass(request_mass);
  CallSettings out;
  out.quality = scene::resolve_quality(merged);
  out.mass = scene::to_core_mass(merged.mass());
  out.quality.modes.mass = out.mass;
  return out;
}

Status check_precision(std::string_view path, v1::Precision precision) {
  if (!v1::Precision_IsValid(precision)) {
    return field_error(path, fmt::format("unknown value {}", static_cast<int>(precision)));
  }
  return {};
}

/// Index checks shared by GetMode, Extrapolate and StartDesignJob.
Status check_mode_index(std::string_view path, int mode, const ModeLimit& limit) {
  if (mode < 0 || mode >= limit.count) {
    return field_error(
        path, fmt::format("{} out of range: modes 0 to {} ({} free degrees of freedom)", mode,
                          limit.count - 1, limit.free_dofs));
  }
  return {};
}

/// Enough modes for the highest index, and at least kMinOnDemandModes where the sheet has them.
int on_demand_count(int highest_index, const ModeLimit& limit) {
  return std::max(highest_index + 1, std::min(kMinOnDemandModes, limit.count));
}

StatusOr<double> weight_of(std::string_view path, double weight) {
  if (!std::isfinite(weight) || weight < 0) {
    return field_error(path, fmt::format("must be >= 0 (0 = 1), got {}", weight));
  }
  return weight == 0 ? 1.0 : weight;
}

/// The wire's objectives as core's: 3-number vectors, weights (0 = 1) and the target mesh's
/// faces are the wire's to check; the values' rules are core's (validate_design_request).
Status convert_objective(const v1::DesignObjective& objective, const Sheet& sheet,
                         DesignOptions& options) {
  if (objective.has_sphere()) {
    SphereObjective sphere;
    auto center = field_vector3("spec.objective.sphere.center", objective.sphere().center());
    if (!center.ok()) return center.status();
    sphere.center = *center;
    sphere.radius = objective.sphere().radius();
    auto weight = weight_of("spec.objective.sphere_weight", objective.sphere_weight());
    if (!weight.ok()) return weight.status();
    sphere.weight = *weight;
    options.sphere = sphere;
  }
  if (objective.has_box()) {
    BoxObjective box;
    auto lo = field_vector3("spec.objective.box.min", objective.box().min());
    if (!lo.ok()) return lo.status();
    auto hi = field_vector3("spec.objective.box.max", objective.box().max());
    if (!hi.ok()) return hi.status();
    box.min = *lo;
    box.max = *hi;
    auto weight = weight_of("spec.objective.box_weight", objective.box_weight());
    if (!weight.ok()) return weight.status();
    box.weight = *weight;
    options.box = box;
  }
  if (objective.has_target_mesh()) {
    const v1::InlineMesh& target = objective.target_mesh();
    if (target.faces_size() > 0) {
      const auto& faces = sheet.mesh().faces;
      const bool same = target.faces_size() == faces.size() &&
                        std::equal(target.faces().begin(), target.faces().end(), faces.data());
      if (!same) {
        return field_error("spec.objective.target_mesh.faces",
                           "must be empty or equal to the session mesh's faces");
      }
    }
    TargetMeshObjective mesh;
    mesh.positions =
        Eigen::Map<const Eigen::VectorXd>(target.vertices().data(), target.vertices_size());
    auto weight = weight_of("spec.objective.target_mesh_weight", objective.target_mesh_weight());
    if (!weight.ok()) return weight.status();
    mesh.weight = *weight;
    options.target_mesh = std::move(mesh);
  }
  return {};
}

}  // namespace

Status check_id_given(std::string_view field, const std::string& id) {
  if (id.empty()) return field_error(field, "must not be empty");
  return {};
}

Status check_page_size(std::string_view field, int page_size) {
  if (page_size < 0 || page_size > kMaxPageSize) {
    return field_error(field, fmt::format("must be in [0, {}] (0 = {}), got {}", kMaxPageSize,
                                          kDefaultPageSize, page_size));
  }
  return {};
}

ModeLimit mode_limit(const Sheet& sheet) {
  return ModeLimit{sheet.mode_dofs().free_count(), max_mode_count(sheet)};
}

StatusOr<ModesPlan> plan_compute_modes(const v1::ComputeModesRequest& request,
                                       const v1::Scene& scene, const ModeLimit& limit) {
  if (request.count() < 1 || request.count() > limit.count) {
    return field_error(
        "count", fmt::format("must be in [1, {}] ({} free degrees of freedom), got {}", limit.count,
                             limit.free_dofs, request.count()));
  }
  auto settings = call_settings(scene, request.has_solver() ? &request.solver() : nullptr,
                                request.mass(), "solver", "mass");
  if (!settings.ok()) return settings.status();
  ModesPlan plan;
  plan.options = settings->quality.modes;
  plan.options.count = request.count();
  return plan;
}

StatusOr<ModeReadPlan> plan_get_mode(const v1::GetModeRequest& request, const v1::Scene& scene,
                                     const ModeLimit& limit) {
  MODALFOLD_RETURN_IF_ERROR(check_mode_index("mode", request.mode(), limit));
  if (!v1::ModeSpace_IsValid(request.space())) {
    return field_error("space", fmt::format("unknown value {}", static_cast<int>(request.space())));
  }
  MODALFOLD_RETURN_IF_ERROR(check_precision("precision", request.precision()));
  if (request.chunk_values() < 0 || request.chunk_values() > kMaxChunkValues) {
    return field_error("chunk_values",
                       fmt::format("must be in [0, {}] (0 = {}), got {}", kMaxChunkValues,
                                   kDefaultChunkValues, request.chunk_values()));
  }
  auto settings = call_settings(scene, nullptr, request.mass(), "solver", "mass");
  if (!settings.ok()) return settings.status();
  ModeReadPlan plan;
  plan.mode = request.mode();
  plan.strain_space = request.space() == v1::MODE_SPACE_STRAIN;
  plan.mass = settings->mass;
  plan.precision =
      request.precision() == v1::PRECISION_FLOAT ? v1::PRECISION_FLOAT : v1::PRECISION_DOUBLE;
  plan.chunk_values = request.chunk_values() == 0 ? kDefaultChunkValues : request.chunk_values();
  return plan;
}

namespace {

/// The request's modes and weights (0 = 1) into core's request; returns the highest index.
StatusOr<int> convert_mode_weights(const v1::ExtrapolateRequest& request, const ModeLimit& limit,
                                   ExtrapolationRequest& core) {
  if (request.modes_size() == 0) return field_error("modes", "must list at least one mode");
  int highest = 0;
  for (int i = 0; i < request.modes_size(); ++i) {
    const v1::ModeWeight& in = request.modes(i);
    // The sheet's limit, known before any mode is computed; core checks the rest.
    MODALFOLD_RETURN_IF_ERROR(check_mode_index(indexed("modes", i) + ".mode", in.mode(), limit));
    core.modes.push_back({in.mode(), in.weight() == 0 ? 1.0 : in.weight()});
    highest = std::max(highest, in.mode());
  }
  return highest;
}

StatusOr<ExtrapolationMethod> convert_extrapolation_method(v1::ExtrapolationMethod method) {
  switch (method) {
    case v1::EXTRAPOLATION_METHOD_UNSPECIFIED:
    case v1::EXTRAPOLATION_METHOD_STRAIN_SPACE:
      return ExtrapolationMethod::kStrainSpace;
    case v1::EXTRAPOLATION_METHOD_LINEAR:
      return ExtrapolationMethod::kLinear;
    case v1::EXTRAPOLATION_METHOD_COMPLIANT:
      return ExtrapolationMethod::kCompliant;
    default:
      return field_error("method", fmt::format("unknown value {}", static_cast<int>(method)));
  }
}

/// The schedule's end and fold-angle tolerance into core's request; checks its step count,
/// which the caller applies after the quality preset.
Status convert_schedule(const v1::Schedule& schedule, ExtrapolationRequest& core) {
  switch (schedule.end_case()) {
    case v1::Schedule::kMaxCoefficient:
      core.max_coefficient = schedule.max_coefficient();
      break;
    case v1::Schedule::kMaxFoldAngleDeg:
      core.max_fold_angle_deg = schedule.max_fold_angle_deg();
      break;
    case v1::Schedule::kMaxLinearisedFoldAngleDeg:
      core.max_linearised_fold_angle_deg = schedule.max_linearised_fold_angle_deg();
      break;
    case v1::Schedule::END_NOT_SET:
      core.max_fold_angle_deg = scene::kDefaultMaxFoldAngleDeg;
      break;
  }
  if (!std::isfinite(schedule.fold_angle_tolerance_deg()) ||
      schedule.fold_angle_tolerance_deg() < 0) {
    return field_error(
        "schedule.fold_angle_tolerance_deg",
        fmt::format("must be finite and >= 0 (0 = {}), got {}",
                    scene::kDefaultFoldAngleToleranceDeg, schedule.fold_angle_tolerance_deg()));
  }
  core.fold_angle_tolerance_deg = schedule.fold_angle_tolerance_deg() > 0
                                      ? schedule.fold_angle_tolerance_deg()
                                      : scene::kDefaultFoldAngleToleranceDeg;
  if (schedule.steps() < 0 || schedule.steps() > scene::kMaxSteps) {
    return field_error("schedule.steps", fmt::format("must be in [0, {}] (0 = preset), got {}",
                                                     scene::kMaxSteps, schedule.steps()));
  }
  return {};
}

/// How often and how precisely the positions stream.
Status convert_positions(const v1::ExtrapolateRequest& request, ExtrapolationPlan& plan) {
  if (request.positions_every() < 0) {
    return field_error("positions_every",
                       fmt::format("must be >= 0 (0 = never), got {}", request.positions_every()));
  }
  MODALFOLD_RETURN_IF_ERROR(check_precision("positions_precision", request.positions_precision()));
  plan.positions_every = request.positions_every();
  plan.precision = request.positions_precision() == v1::PRECISION_FLOAT ? v1::PRECISION_FLOAT
                                                                        : v1::PRECISION_DOUBLE;
  plan.request.keep_positions = plan.positions_every > 0;
  return {};
}

}  // namespace

StatusOr<ExtrapolationPlan> plan_extrapolation(const v1::ExtrapolateRequest& request,
                                               const v1::Scene& scene, const Sheet& sheet) {
  const ModeLimit limit = mode_limit(sheet);
  ExtrapolationPlan plan;
  ExtrapolationRequest& core = plan.request;
  const StatusOr<int> highest = convert_mode_weights(request, limit, core);
  if (!highest.ok()) return highest.status();
  const StatusOr<ExtrapolationMethod> method = convert_extrapolation_method(request.method());
  if (!method.ok()) return method.status();
  core.method = *method;
  auto settings = call_settings(scene, request.has_solver() ? &request.solver() : nullptr,
                                request.mass(), "solver", "mass");
  if (!settings.ok()) return settings.status();

  const v1::Schedule& schedule = request.schedule();
  MODALFOLD_RETURN_IF_ERROR(convert_schedule(schedule, core));
  scene::apply_quality(settings->quality, core);
  if (schedule.steps() > 0) core.steps = schedule.steps();
  core.adaptive = !schedule.fixed_steps();
  core.contact =
      scene::contact_options(scene::to_contact_options(scene.contact()), settings->quality, sheet);
  MODALFOLD_RETURN_IF_ERROR(convert_positions(request, plan));
  // The request's own rules, once, in core (the mode indices against the computed modes
  // wait for extrapolate()).
  MODALFOLD_RETURN_IF_ERROR(validate_extrapolation_request(core));

  plan.mode_options = settings->quality.modes;
  plan.mode_options.count = on_demand_count(*highest, limit);
  return plan;
}

StatusOr<DesignPlan> plan_design(const v1::DesignSpec& spec, const v1::Scene& scene,
                                 const Sheet& sheet) {
  const ModeLimit limit = mode_limit(sheet);
  DesignPlan plan;
  DesignOptions& options = plan.options;
  int highest = 0;
  for (int i = 0; i < spec.modes_size(); ++i) {
    // The sheet's limit, known before any mode is computed; core checks the rest.
    MODALFOLD_RETURN_IF_ERROR(check_mode_index(indexed("spec.modes", i), spec.modes(i), limit));
    options.modes.push_back(spec.modes(i));
    highest = std::max(highest, spec.modes(i));
  }
  MODALFOLD_RETURN_IF_ERROR(convert_objective(spec.objective(), sheet, options));
  options.rigid_parameters = spec.rigid_parameters();
  if (spec.max_iterations() < 0 || spec.max_iterations() > scene::kMaxDesignIterations) {
    return field_error(
        "spec.max_iterations",
        fmt::format("must be in [0, {}] (0 = {}), got {}", scene::kMaxDesignIterations,
                    scene::kDefaultDesignIterations, spec.max_iterations()));
  }
  options.max_iterations =
      spec.max_iterations() > 0 ? spec.max_iterations() : scene::kDefaultDesignIterations;
  options.initial_coefficients = Eigen::Map<const Eigen::VectorXd>(
      spec.initial_coefficients().data(), spec.initial_coefficients_size());
  auto settings = call_settings(scene, spec.has_solver() ? &spec.solver() : nullptr, spec.mass(),
                                "spec.solver", "spec.mass");
  if (!settings.ok()) return settings.status();
  options.newton = settings->quality.newton;
  // The spec's own rules, once, in core: the job checks them again with its computed modes.
  MODALFOLD_RETURN_IF_ERROR(validate_design_request(sheet, options, "spec."));
  plan.mode_options = settings->quality.modes;
  plan.mode_options.count = on_demand_count(highest, limit);
  return plan;
}

}  // namespace modalfold::server
