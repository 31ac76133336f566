#include "server/convert.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <string>

namespace modalfold::server {
namespace {

template <class T>
void append_little_endian(T value, std::string& out) {
  static_assert(std::endian::native == std::endian::little ||
                std::endian::native == std::endian::big);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

template <class T>
T read_little_endian(const char* bytes) {
  char copy[sizeof(T)];
  std::memcpy(copy, bytes, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(copy, copy + sizeof(T));
  T value;
  std::memcpy(&value, copy, sizeof(T));
  return value;
}

void add_groups(const std::vector<std::vector<int>>& groups, int count, v1::ModesResult& out) {
  for (const auto& group : groups) {
    std::vector<int> kept;
    for (int index : group) {
      if (index < count) kept.push_back(index);
    }
    if (kept.size() < 2) continue;  // a group cut to one member is no longer degenerate
    out.add_degenerate_group_sizes(static_cast<int>(kept.size()));
    for (int index : kept) out.add_degenerate_group_members(index);
  }
}

}  // namespace

v1::Precision resolve_precision(v1::Precision precision) {
  return precision == v1::PRECISION_FLOAT ? v1::PRECISION_FLOAT : v1::PRECISION_DOUBLE;
}

v1::ArrayChunk pack_chunk(const Eigen::VectorXd& values, std::int64_t offset, std::int64_t count,
                          v1::Precision precision) {
  precision = resolve_precision(precision);
  v1::ArrayChunk chunk;
  chunk.set_offset(offset);
  chunk.set_total(values.size());
  chunk.set_precision(precision);
  std::string* bytes = chunk.mutable_values();
  const std::int64_t end = std::min<std::int64_t>(values.size(), offset + count);
  const std::size_t width = precision == v1::PRECISION_FLOAT ? sizeof(float) : sizeof(double);
  bytes->reserve(static_cast<std::size_t>(std::max<std::int64_t>(0, end - offset)) * width);
  for (std::int64_t i = offset; i < end; ++i) {
    if (precision == v1::PRECISION_FLOAT) {
      append_little_endian(static_cast<float>(values[i]), *bytes);
    } else {
      append_little_endian(values[i], *bytes);
    }
  }
  return chunk;
}

v1::ArrayChunk pack_array(const Eigen::VectorXd& values, v1::Precision precision) {
  return pack_chunk(values, 0, values.size(), precision);
}

Eigen::VectorXd unpack_chunk(const v1::ArrayChunk& chunk) {
  const bool single = chunk.precision() == v1::PRECISION_FLOAT;
  const std::size_t width = single ? sizeof(float) : sizeof(double);
  const std::string& bytes = chunk.values();
  Eigen::VectorXd out(static_cast<Eigen::Index>(bytes.size() / width));
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    const char* at = bytes.data() + static_cast<std::size_t>(i) * width;
    out[i] = single ? static_cast<double>(read_little_endian<float>(at))
                    : read_little_endian<double>(at);
  }
  return out;
}

v1::ModesResult to_modes_result(const LinearModes& modes, int count, bool cached, double seconds) {
  count = std::min<int>(count, static_cast<int>(modes.eigenvalues.size()));
  v1::ModesResult out;
  out.set_mass(modes.mass == MassModel::kNone ? v1::MASS_MODEL_NONE : v1::MASS_MODEL_LUMPED);
  out.mutable_eigenvalues()->Add(modes.eigenvalues.data(), modes.eigenvalues.data() + count);
  const int residuals = std::min<int>(count, static_cast<int>(modes.residuals.size()));
  out.mutable_residuals()->Add(modes.residuals.data(), modes.residuals.data() + residuals);
  out.set_rigid_mode_count(std::min(count, modes.rigid_mode_count));
  out.set_seconds(seconds);
  out.set_shift(modes.shift);
  add_groups(modes.degenerate_groups, count, out);
  out.set_cached(cached);
  return out;
}

v1::Step to_step(const StepRecord& r, bool with_positions, v1::Precision precision) {
  v1::Step out;
  out.set_step(r.step);
  out.set_coefficient(r.coefficient);
  out.mutable_energy()->set_membrane(r.energy.membrane);
  out.mutable_energy()->set_bending(r.energy.bending);
  out.mutable_energy()->set_contact(r.energy.contact);
  out.mutable_energy()->set_total(r.energy.total());
  out.set_max_in_plane_strain(r.max_in_plane_strain);
  out.set_displacement_norm(r.displacement_norm);
  out.set_max_fold_angle_deg(r.max_fold_angle_deg);
  out.set_aimed_fold_angle_deg(r.aimed_fold_angle_deg);
  out.set_newton_iterations(r.newton_iterations);
  out.set_coarse_newton_iterations(r.coarse_newton_iterations);
  out.set_residual(r.residual);
  out.set_gradient_norm(r.gradient_norm);
  out.set_converged(r.converged);
  out.set_stable(r.stable);
  out.set_escaped_saddle(r.escaped_saddle);
  out.set_snapped(r.snapped);
  out.set_contact_active(r.contact_active);
  out.set_min_distance(r.min_distance);
  out.set_seconds(r.seconds);
  out.set_contact_seconds(r.contact_seconds);
  if (r.lattice_vectors) {
    for (int a = 0; a < 3; ++a) {
      out.add_lattice_vector_0((*r.lattice_vectors)[0][a]);
      out.add_lattice_vector_1((*r.lattice_vectors)[1][a]);
    }
  }
  if (with_positions && r.positions.size() > 0) {
    *out.mutable_positions() = pack_array(r.positions, precision);
  }
  return out;
}

v1::ExtrapolationSummary to_summary(const ExtrapolationResult& result, double seconds) {
  v1::ExtrapolationSummary out;
  out.set_steps(static_cast<int>(result.steps.size()));
  out.set_total_newton_iterations(result.total_newton_iterations);
  out.set_total_coarse_newton_iterations(result.total_coarse_newton_iterations);
  out.set_completed(result.completed);
  if (!result.completed && !result.failure.ok()) out.set_failure(result.failure.to_string());
  out.set_seconds(seconds);
  out.set_coefficient_per_degree(result.coefficient_per_degree);
  return out;
}

v1::DesignIteration to_design_iteration(const DesignIterationInfo& info) {
  v1::DesignIteration out;
  out.set_iteration(info.iteration);
  out.set_objective(info.objective);
  out.set_gradient_norm(info.gradient_norm);
  out.mutable_coefficients()->Add(info.coefficients.data(),
                                  info.coefficients.data() + info.coefficients.size());
  out.set_inside_fraction(info.inside_fraction);
  out.set_elapsed_seconds(info.elapsed_seconds);
  out.set_equilibrium_solves(info.equilibrium_solves);
  out.mutable_rigid_parameters()->Add(info.rigid_parameters.data(),
                                      info.rigid_parameters.data() + info.rigid_parameters.size());
  return out;
}

v1::DesignResult to_design_result(const DesignOutcome& outcome) {
  v1::DesignResult out;
  out.mutable_coefficients()->Add(outcome.coefficients.data(),
                                  outcome.coefficients.data() + outcome.coefficients.size());
  out.mutable_rigid_parameters()->Add(
      outcome.rigid_parameters.data(),
      outcome.rigid_parameters.data() + outcome.rigid_parameters.size());
  out.set_objective(outcome.objective);
  out.set_inside_fraction(outcome.inside_fraction);
  if (outcome.positions.size() > 0) {
    *out.mutable_positions() = pack_array(outcome.positions, v1::PRECISION_DOUBLE);
  }
  out.set_iterations(outcome.iterations);
  out.set_equilibrium_solves(outcome.equilibrium_solves);
  out.set_stop_reason(outcome.stop_reason);
  out.set_initial_objective(outcome.initial_objective);
  out.set_stable(outcome.stable);
  return out;
}

}  // namespace modalfold::server

#include "core/model/sheet.h"

namespace modalfold::server {

v1::SessionSummary to_session_summary(const Sheet& sheet, const MeshReport& report) {
  v1::SessionSummary out;
  out.set_vertex_count(sheet.vertex_count());
  out.set_face_count(sheet.mesh().face_count());
  out.set_hinge_count(static_cast<int>(sheet.topology().hinges.size()));
  out.set_dof_count(sheet.dof_count());
  if (sheet.vertex_count() > 0) {
    const Eigen::RowVector3d lo = sheet.mesh().vertices.colwise().minCoeff();
    const Eigen::RowVector3d hi = sheet.mesh().vertices.colwise().maxCoeff();
    for (int a = 0; a < 3; ++a) {
      out.add_bounding_box_min(lo[a]);
      out.add_bounding_box_max(hi[a]);
    }
  }
  for (const auto& warning : report.warnings) out.add_warnings(warning);
  if (report.reoriented_face_count > 0) {
    out.add_warnings(fmt::format("{} faces were reoriented to agree with their neighbours",
                                 report.reoriented_face_count));
  }
  out.set_component_count(report.component_count);
  out.set_boundary_loop_count(report.boundary_loop_count);
  return out;
}

}  // namespace modalfold::server
