#include "client/core_convert.h"

#include <vector>

#include "client/array_chunks.h"
#include "scene/field_error.h"

namespace modalfold {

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
  record.coarse_newton_iterations = step.coarse_newton_iterations();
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
    StatusOr<Eigen::VectorXd> positions = decode_vector(step.positions());
    if (!positions.ok()) return positions.status();
    record.positions = std::move(*positions);
  }
  return record;
}

StatusOr<Eigen::VectorXd> decode_vector(const v1::ArrayChunk& chunk) {
  StatusOr<std::vector<double>> values = decode_array(chunk);
  if (!values.ok()) return values.status();
  return Eigen::VectorXd(
      Eigen::Map<const Eigen::VectorXd>(values->data(), static_cast<Eigen::Index>(values->size())));
}

}  // namespace modalfold
