#include "server/stored_modes.h"

#include <fmt/format.h>

namespace modalfold::server {

v1::StoredModes to_stored_modes(const LinearModes& modes) {
  v1::StoredModes out;
  out.set_mass(modes.mass == MassModel::kNone ? v1::MASS_MODEL_NONE : v1::MASS_MODEL_LUMPED);
  out.set_dof_count(static_cast<int>(modes.vectors.rows()));
  out.set_count(static_cast<int>(modes.vectors.cols()));
  out.mutable_eigenvalues()->Add(modes.eigenvalues.data(),
                                 modes.eigenvalues.data() + modes.eigenvalues.size());
  out.mutable_vectors()->Add(modes.vectors.data(), modes.vectors.data() + modes.vectors.size());
  out.mutable_residuals()->Add(modes.residuals.data(),
                               modes.residuals.data() + modes.residuals.size());
  out.set_rigid_mode_count(modes.rigid_mode_count);
  for (const auto& group : modes.degenerate_groups) {
    out.add_degenerate_group_sizes(static_cast<int>(group.size()));
    for (int index : group) out.add_degenerate_group_members(index);
  }
  out.set_shift(modes.shift);
  out.set_restarts(modes.restarts);
  out.set_factorizations(modes.factorizations);
  return out;
}

StatusOr<LinearModes> from_stored_modes(const v1::StoredModes& in, int dof_count) {
  const int count = in.count();
  if (in.dof_count() != dof_count || count < 0 ||
      in.vectors_size() != static_cast<std::int64_t>(dof_count) * count ||
      in.eigenvalues_size() != count || in.residuals_size() != count) {
    return invalid_argument(fmt::format(
        "stored modes: sizes do not match (dof_count {} vs sheet {}, count {}, {} vector values, "
        "{} eigenvalues, {} residuals)",
        in.dof_count(), dof_count, count, in.vectors_size(), in.eigenvalues_size(),
        in.residuals_size()));
  }
  LinearModes out;
  out.mass = in.mass() == v1::MASS_MODEL_NONE ? MassModel::kNone : MassModel::kLumped;
  out.eigenvalues = Eigen::Map<const Eigen::VectorXd>(in.eigenvalues().data(), count);
  out.vectors = Eigen::Map<const Eigen::MatrixXd>(in.vectors().data(), dof_count, count);
  out.residuals = Eigen::Map<const Eigen::VectorXd>(in.residuals().data(), count);
  out.rigid_mode_count = in.rigid_mode_count();
  int member = 0;
  for (int size : in.degenerate_group_sizes()) {
    // Compared as what is left, so that a huge stored size cannot overflow the sum.
    if (size < 0 || size > in.degenerate_group_members_size() - member) {
      return invalid_argument("stored modes: degenerate groups are inconsistent");
    }
    out.degenerate_groups.emplace_back(in.degenerate_group_members().begin() + member,
                                       in.degenerate_group_members().begin() + member + size);
    member += size;
  }
  out.shift = in.shift();
  out.restarts = in.restarts();
  out.factorizations = in.factorizations();
  return out;
}

}  // namespace modalfold::server
