#include "client/wire_convert.h"

#include "client/array_chunks.h"
#include "scene/field_error.h"

namespace modalfold {

ModesResult to_modes_result(const v1::ModesResult& wire) {
  ModesResult result;
  result.mass = wire.mass();
  result.eigenvalues.assign(wire.eigenvalues().begin(), wire.eigenvalues().end());
  result.rigid_mode_count = wire.rigid_mode_count();
  result.residuals.assign(wire.residuals().begin(), wire.residuals().end());
  result.seconds = wire.seconds();
  result.shift = wire.shift();
  result.cached = wire.cached();
  int member = 0;
  for (int size : wire.degenerate_group_sizes()) {
    std::vector<int> group;
    for (int i = 0; i < size && member < wire.degenerate_group_members_size(); ++i) {
      group.push_back(wire.degenerate_group_members(member++));
    }
    result.degenerate_groups.push_back(std::move(group));
  }
  return result;
}

StatusOr<StepRecord> to_step_record(const v1::Step& step) {
  StepRecord record;
  record.step = step.step();
  record.coefficient = step.coefficient();
  record.energy.membrane = step.energy().membrane();
  record.energy.bending = step.energy().bending();
  record.energy.contact = step.energy().contact();
  record.max_in_plane_strain = step.max_in_plane_strain();
  record.displacement_norm = step.displacement_norm();
  record.max_fold_angle_deg = step.max_fold_angle_deg();
  record.aimed_fold_angle_deg = step.aimed_fold_angle_deg();
  record.newton_iterations = step.newton_iterations();
  record.residual = step.residual();
  record.gradient_norm = step.gradient_norm();
  record.converged = step.converged();
  record.stable = step.stable();
  record.escaped_saddle = step.escaped_saddle();
  record.snapped = step.snapped();
  record.contact_active = step.contact_active();
  record.min_distance = step.min_distance();
  record.seconds = step.seconds();
  record.contact_seconds = step.contact_seconds();
  if (step.lattice_vector_0_size() > 0 || step.lattice_vector_1_size() > 0) {
    StatusOr<Eigen::Vector3d> a0 =
        scene::field_vector3("step.lattice_vector_0", step.lattice_vector_0());
    if (!a0.ok()) return a0.status();
    StatusOr<Eigen::Vector3d> a1 =
        scene::field_vector3("step.lattice_vector_1", step.lattice_vector_1());
    if (!a1.ok()) return a1.status();
    record.lattice_vectors = LatticeVectors{*a0, *a1};
  }
  if (step.has_positions()) {
    StatusOr<Eigen::VectorXd> positions = decode_array(step.positions());
    if (!positions.ok()) return positions.status();
    record.positions = std::move(*positions);
  }
  return record;
}

ExtrapolationSummary to_extrapolation_summary(const v1::ExtrapolationSummary& wire) {
  ExtrapolationSummary summary;
  summary.steps = wire.steps();
  summary.total_newton_iterations = wire.total_newton_iterations();
  summary.completed = wire.completed();
  summary.failure = wire.failure();
  summary.seconds = wire.seconds();
  summary.coefficient_per_degree = wire.coefficient_per_degree();
  return summary;
}

}  // namespace modalfold
