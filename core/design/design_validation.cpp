#include "core/design/design_validation.h"

#include <charconv>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>

#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "core/modes/strain_space_mode.h"

namespace modalfold {
namespace {

/// Shortest text that reads back as the same double.
std::string format(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string format(const Eigen::Vector3d& v) {
  std::string text = "(";
  for (int a = 0; a < 3; ++a) {
    if (a > 0) text.append(", ");
    text.append(format(v[a]));
  }
  text.append(")");
  return text;
}

Status check_weight(const std::string& field, double weight) {
  if (!(std::isfinite(weight) && weight > 0.0)) {
    return invalid_argument(field + ".weight: must be finite and > 0, got " + format(weight));
  }
  return {};
}

Status check_margin(const std::string& field, double margin) {
  if (!(std::isfinite(margin) && margin >= 0.0 && margin < 1.0)) {
    return invalid_argument(field + ".margin: must be in [0, 1), got " + format(margin));
  }
  return {};
}

/// Objective lengths, in units of the sheet's size, the objectives can square and divide
/// by: the smooth sphere penalty forms (d² − r²)² / r², so a radius of 1e-300 m or a centre
/// 1e300 m away made the objective infinite and the design "succeed" without a step.
constexpr double kObjectiveScaleRange = 1e50;

/// The sheet's reference size (bounding-box diagonal) and centre.
struct SheetExtent {
  Eigen::Vector3d centre;
  double size = 0.0;
};

SheetExtent extent_of(const Sheet& sheet) {
  return {sheet.mesh().bounding_box_centre(), sheet.mesh().bounding_box_diagonal()};
}

Status check_length(const std::string& field, double length, const SheetExtent& extent) {
  if (!(length >= extent.size / kObjectiveScaleRange &&
        length <= extent.size * kObjectiveScaleRange)) {
    return invalid_argument(field + ": " + format(length) +
                            " m is out of scale with the sheet (size " + format(extent.size) +
                            " m): it must be within a factor " + format(kObjectiveScaleRange) +
                            " of it");
  }
  return {};
}

Status check_point(const std::string& field, const Eigen::Vector3d& point,
                   const SheetExtent& extent) {
  const double distance = (point - extent.centre).stableNorm();  // no overflow at 1e300
  if (!(distance <= extent.size * kObjectiveScaleRange)) {
    return invalid_argument(field + ": " + format(point) + " is " + format(distance) +
                            " m from the sheet (size " + format(extent.size) +
                            " m), more than a factor " + format(kObjectiveScaleRange) +
                            " of its size");
  }
  return {};
}

Status check_sphere(const SphereObjective& s, const SheetExtent& extent, const std::string& field) {
  MODALFOLD_RETURN_IF_ERROR(check_weight(field, s.weight));
  if (!(std::isfinite(s.radius) && s.radius > 0.0)) {
    return invalid_argument(field + ".radius: must be > 0 [m], got " + format(s.radius));
  }
  if (!s.center.allFinite()) {
    return invalid_argument(field + ".center: must be finite, got " + format(s.center));
  }
  MODALFOLD_RETURN_IF_ERROR(check_length(field + ".radius", s.radius, extent));
  MODALFOLD_RETURN_IF_ERROR(check_point(field + ".center", s.center, extent));
  return check_margin(field, s.margin);
}

Status check_box(const BoxObjective& b, const SheetExtent& extent, const std::string& field) {
  MODALFOLD_RETURN_IF_ERROR(check_weight(field, b.weight));
  if (!b.min.allFinite() || !b.max.allFinite()) {
    return invalid_argument(field + ": min and max must be finite, got min " + format(b.min) +
                            ", max " + format(b.max));
  }
  for (int a = 0; a < 3; ++a) {
    if (!(b.min[a] < b.max[a])) {
      return invalid_argument(field + ".max[" + std::to_string(a) + "]: must exceed box.min[" +
                              std::to_string(a) + "] = " + format(b.min[a]) + ", got " +
                              format(b.max[a]));
    }
  }
  MODALFOLD_RETURN_IF_ERROR(check_point(field + ".min", b.min, extent));
  MODALFOLD_RETURN_IF_ERROR(check_point(field + ".max", b.max, extent));
  MODALFOLD_RETURN_IF_ERROR(
      check_length(field + ": its smallest side", (b.max - b.min).minCoeff(), extent));
  return check_margin(field, b.margin);
}

Status check_target_mesh(const Sheet& sheet, const TargetMeshObjective& t,
                         const SheetExtent& extent, const std::string& field) {
  MODALFOLD_RETURN_IF_ERROR(check_weight(field, t.weight));
  const std::string vertices = field + ".vertices";
  if (t.positions.size() != sheet.dof_count()) {
    return invalid_argument(vertices + ": must have " + std::to_string(sheet.dof_count()) +
                            " numbers (3 per session vertex), got " +
                            std::to_string(t.positions.size()));
  }
  for (Eigen::Index i = 0; i < t.positions.size(); ++i) {
    if (!std::isfinite(t.positions[i])) {
      return invalid_argument(vertices + "[" + std::to_string(i) + "]: must be finite, got " +
                              format(t.positions[i]) + " (vertex " + std::to_string(i / 3) + ")");
    }
  }
  for (Eigen::Index v = 0; v < t.positions.size() / 3; ++v) {
    MODALFOLD_RETURN_IF_ERROR(check_point(vertices + " of vertex " + std::to_string(v),
                                          t.positions.segment<3>(3 * v), extent));
  }
  if (!(std::isfinite(t.inside_tolerance) && t.inside_tolerance >= 0.0)) {
    return invalid_argument(field + ".inside_tolerance: must be finite and >= 0, got " +
                            format(t.inside_tolerance));
  }
  return {};
}

Status check_objectives(const Sheet& sheet, const DesignOptions& options,
                        const std::string& prefix) {
  const std::string field = prefix + "objective";
  if (!options.sphere && !options.box && !options.target_mesh) {
    return invalid_argument(field + ": set at least one of sphere, box or target_mesh");
  }
  const SheetExtent extent = extent_of(sheet);
  if (options.sphere)
    MODALFOLD_RETURN_IF_ERROR(check_sphere(*options.sphere, extent, field + ".sphere"));
  if (options.box) MODALFOLD_RETURN_IF_ERROR(check_box(*options.box, extent, field + ".box"));
  if (options.target_mesh) {
    MODALFOLD_RETURN_IF_ERROR(
        check_target_mesh(sheet, *options.target_mesh, extent, field + ".target_mesh"));
  }
  return {};
}

/// The mode list's own rules: at least one, each listed once, none negative.
Status check_mode_list(const DesignOptions& options, const std::string& prefix) {
  if (options.modes.empty()) return invalid_argument(prefix + "modes: must list at least one mode");
  for (size_t i = 0; i < options.modes.size(); ++i) {
    const int m = options.modes[i];
    const std::string field = prefix + "modes[" + std::to_string(i) + "]";
    if (m < 0)
      return invalid_argument(field + ": " + std::to_string(m) +
                              " out of range (mode indices are >= 0)");
    for (size_t j = 0; j < i; ++j) {
      if (options.modes[j] == m) {
        return invalid_argument(field + ": mode " + std::to_string(m) + " repeats modes[" +
                                std::to_string(j) + "]");
      }
    }
  }
  return {};
}

/// The rules that need the computed modes: this sheet's, the indices in range and not rigid.
Status check_modes(const Sheet& sheet, const LinearModes& modes, const DesignOptions& options) {
  if (modes.vectors.rows() != sheet.dof_count()) {
    return invalid_argument("modes: computed for a different sheet (" +
                            std::to_string(modes.vectors.rows()) + " DOFs, sheet has " +
                            std::to_string(sheet.dof_count()) + ")");
  }
  const int count = static_cast<int>(modes.vectors.cols());
  for (size_t i = 0; i < options.modes.size(); ++i) {
    const int m = options.modes[i];
    const std::string field = "modes[" + std::to_string(i) + "]";
    if (m >= count) {
      return invalid_argument(field + ": " + std::to_string(m) + " out of range (" +
                              std::to_string(count) + " modes computed)");
    }
    if (m < modes.rigid_mode_count) {
      return invalid_argument(field + ": " + std::to_string(m) + " is a rigid mode (the first " +
                              std::to_string(modes.rigid_mode_count) + " are rigid)");
    }
  }
  return {};
}

Status check_vector(const std::string& field, const Eigen::VectorXd& v, Eigen::Index expected) {
  if (v.size() == 0) return {};
  if (v.size() != expected) {
    return invalid_argument(field + ": size " + std::to_string(v.size()) + ", expected " +
                            std::to_string(expected) + " (or empty)");
  }
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      return invalid_argument(field + "[" + std::to_string(i) + "]: not finite (" + format(v[i]) +
                              ")");
    }
  }
  return {};
}

/// The start's rest angles, like an extrapolation schedule's end, must stay below a full
/// turn per hinge (a larger start is no fold at all, and its equilibrium solve only fails).
Status check_initial_fold(const Sheet& sheet, const LinearModes& modes,
                          const DesignOptions& options) {
  if (options.initial_coefficients.size() == 0) return {};
  Eigen::VectorXd u = Eigen::VectorXd::Zero(modes.vectors.rows());
  for (size_t i = 0; i < options.modes.size(); ++i) {
    u += options.initial_coefficients[static_cast<Eigen::Index>(i)] *
         modes.vectors.col(options.modes[i]);
  }
  const Eigen::VectorXd rate = hinge_angle_rate(sheet, u);
  const double degrees =
      rate.size() == 0 ? 0.0 : rate.cwiseAbs().maxCoeff() * 180.0 / std::numbers::pi;
  if (!(degrees < kMaxLinearisedFoldDeg)) {
    return invalid_argument("initial_coefficients: a linearised fold angle of " + format(degrees) +
                            " degrees; it must be below " + format(kMaxLinearisedFoldDeg) +
                            " degrees");
  }
  return {};
}

Status check_tolerance(const std::string& field, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    return invalid_argument(field + ": must be finite and >= 0, got " + format(value));
  }
  return {};
}

}  // namespace

Status validate_design_request(const Sheet& sheet, const DesignOptions& options,
                               std::string_view prefix) {
  const std::string field(prefix);
  MODALFOLD_RETURN_IF_ERROR(check_objectives(sheet, options, field));
  MODALFOLD_RETURN_IF_ERROR(check_mode_list(options, field));
  if (sheet.hinge_angles(sheet.reference_positions()).size() == 0) {
    // Extrapolation refuses it too: no coefficient changes anything, and a "fit" would be
    // the flat sheet reported as a success.
    return invalid_argument(
        field +
        "modes: the sheet has no hinge (no two faces share an edge), so no mode can fold it");
  }
  const Eigen::Index mode_count = static_cast<Eigen::Index>(options.modes.size());
  if (options.initial_coefficients.size() != 0 &&
      options.initial_coefficients.size() != mode_count) {
    return invalid_argument(field +
                            "initial_coefficients: must be empty or have one value per mode (" +
                            std::to_string(mode_count) + "), got " +
                            std::to_string(options.initial_coefficients.size()));
  }
  MODALFOLD_RETURN_IF_ERROR(
      check_vector(field + "initial_coefficients", options.initial_coefficients, mode_count));
  if (options.initial_rigid_parameters.size() != 0 && !options.rigid_parameters) {
    return invalid_argument(field + "initial_rigid_parameters: given, but rigid_parameters is off");
  }
  MODALFOLD_RETURN_IF_ERROR(
      check_vector(field + "initial_rigid_parameters", options.initial_rigid_parameters, 6));
  if (options.max_iterations < 1) {
    return invalid_argument(field + "max_iterations: must be >= 1, got " +
                            std::to_string(options.max_iterations));
  }
  MODALFOLD_RETURN_IF_ERROR(check_tolerance(field + "relative_objective_tolerance",
                                            options.relative_objective_tolerance));
  return check_tolerance(field + "gradient_tolerance", options.gradient_tolerance);
}

Status validate_design_options(const Sheet& sheet, const LinearModes& modes,
                               const DesignOptions& options) {
  MODALFOLD_RETURN_IF_ERROR(validate_design_request(sheet, options));
  MODALFOLD_RETURN_IF_ERROR(check_modes(sheet, modes, options));
  return check_initial_fold(sheet, modes, options);
}

}  // namespace modalfold
