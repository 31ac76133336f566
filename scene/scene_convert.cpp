#include "scene/scene_convert.h"

#include <cmath>

#include "core/modes/strain_space_mode.h"
#include "scene/field_error.h"
#include "scene/run_defaults.h"
#include "scene/scene_boundary.h"
#include "scene/scene_contact.h"
#include "scene/scene_material.h"
#include "scene/scene_mesh.h"
#include "scene/solver_settings.h"

namespace modalfold::scene {
namespace {

StatusOr<BendingModel> to_bending(const v1::Scene& scene) {
  switch (scene.bending()) {
    case v1::BENDING_MODEL_UNSPECIFIED:
    case v1::BENDING_MODEL_HINGE:
      if (scene.material().has_orthotropic()) {
        return field_error(
            "bending", fmt::format("an orthotropic material needs BENDING_MODEL_SHAPE_OPERATOR, "
                                   "got {}",
                                   v1::BendingModel_Name(scene.bending())));
      }
      return BendingModel::kHinge;
    case v1::BENDING_MODEL_SHAPE_OPERATOR:
      return BendingModel::kShapeOperator;
    default:
      break;
  }
  return field_error("bending", fmt::format("unknown value {}", static_cast<int>(scene.bending())));
}

Status check_run_plan(const v1::RunPlan& run, int dof_count) {
  if (run.mode_count() < 0 || run.mode_count() > dof_count) {
    return field_error("run.mode_count",
                       fmt::format("must be in [0, {}] (0 = {}), got {}", dof_count,
                                   kDefaultModeCount, run.mode_count()));
  }
  const int mode_count =
      run.mode_count() > 0 ? run.mode_count() : std::min(kDefaultModeCount, dof_count);
  for (int i = 0; i < run.fold_modes_size(); ++i) {
    const int mode = run.fold_modes(i);
    if (mode < 0 || mode >= mode_count) {
      return field_error(indexed("run.fold_modes", i),
                         fmt::format("{} out of range (mode_count {})", mode, mode_count));
    }
  }
  const double angle = run.max_fold_angle_deg();
  if (!std::isfinite(angle) || angle < 0 || angle >= kMaxMeasuredFoldDeg) {
    return field_error("run.max_fold_angle_deg",
                       fmt::format("must be in [0, {}) (0 = {}; a measured fold angle), got {}",
                                   kMaxMeasuredFoldDeg, kDefaultMaxFoldAngleDeg, angle));
  }
  const double linearised = run.max_linearised_fold_angle_deg();
  if (!std::isfinite(linearised) || linearised < 0 || linearised >= kMaxLinearisedFoldDeg) {
    return field_error(
        "run.max_linearised_fold_angle_deg",
        fmt::format("must be in [0, {}) (0 = unset), got {}", kMaxLinearisedFoldDeg, linearised));
  }
  if (angle > 0 && linearised > 0) {
    return field_error("run.max_linearised_fold_angle_deg",
                       "set only one of it and run.max_fold_angle_deg");
  }
  if (!std::isfinite(run.fold_angle_tolerance_deg()) || run.fold_angle_tolerance_deg() < 0) {
    return field_error("run.fold_angle_tolerance_deg",
                       fmt::format("must be finite and >= 0 (0 = {}), got {}",
                                   kDefaultFoldAngleToleranceDeg, run.fold_angle_tolerance_deg()));
  }
  if (run.steps() < 0 || run.steps() > kMaxSteps) {
    return field_error("run.steps", fmt::format("must be in [0, {}] (0 = {}), got {}", kMaxSteps,
                                                kDefaultRunSteps, run.steps()));
  }
  return {};
}

}  // namespace

StatusOr<ConvertedScene> to_sheet_spec(const v1::Scene& scene, const std::string& base_dir,
                                       const ConvertOptions& options) {
  ConvertedScene out;
  auto mesh = build_scene_mesh(scene.mesh(), base_dir, options.max_vertices);
  if (!mesh.ok()) return mesh.status();
  out.spec.mesh = std::move(mesh).value();
  auto report = validate_mesh(out.spec.mesh);
  if (!report.ok()) return with_field("mesh", report.status());
  out.report = std::move(report).value();

  auto material = to_material(scene);
  if (!material.ok()) return material.status();
  out.spec.material = std::move(material).value();

  auto bending = to_bending(scene);
  if (!bending.ok()) return bending.status();
  out.spec.bending = *bending;

  auto boundary = to_boundary(scene.boundary(), out.spec.mesh);
  if (!boundary.ok()) return boundary.status();
  out.spec.boundary = std::move(boundary).value();

  MODALFOLD_RETURN_IF_ERROR(check_contact(scene.contact()));
  MODALFOLD_RETURN_IF_ERROR(validate_solver_settings(scene.solver(), "solver"));
  MODALFOLD_RETURN_IF_ERROR(check_run_plan(scene.run(), 3 * out.spec.mesh.vertex_count()));
  return out;
}

}  // namespace modalfold::scene
