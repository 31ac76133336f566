#pragma once
/// Validation errors of the scene layer: every message starts with the field path in the
/// scene message ("material.isotropic.poisson_ratio: ...") and quotes the value received.

#include <fmt/format.h>
#include <google/protobuf/repeated_field.h>

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <string_view>

#include "core/common/status.h"

namespace modalfold::scene {

/// INVALID_ARGUMENT "<path>: <what>".
inline Status field_error(std::string_view path, std::string_view what) {
  return invalid_argument(fmt::format("{}: {}", path, what));
}

/// "<path>[<index>]", for repeated fields.
inline std::string indexed(std::string_view path, int index) {
  return fmt::format("{}[{}]", path, index);
}

/// A repeated double field holding one point or vector: exactly 3 finite numbers.
inline StatusOr<Eigen::Vector3d> field_vector3(
    std::string_view path, const google::protobuf::RepeatedField<double>& values) {
  if (values.size() != 3) {
    return field_error(path, fmt::format("must have 3 numbers, got {}", values.size()));
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(values[i])) {
      return field_error(indexed(path, i), fmt::format("must be finite, got {}", values[i]));
    }
  }
  return Eigen::Vector3d(values[0], values[1], values[2]);
}

/// Prefixes a non-ok status's message with "<path>: ", keeping its code.
inline Status with_field(std::string_view path, const Status& status) {
  if (status.ok()) return status;
  return {status.code(), fmt::format("{}: {}", path, status.message())};
}

}  // namespace modalfold::scene
