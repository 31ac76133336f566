#include "client/wire_convert.h"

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

ExtrapolationSummary to_extrapolation_summary(const v1::ExtrapolationSummary& wire) {
  ExtrapolationSummary summary;
  summary.steps = wire.steps();
  summary.total_newton_iterations = wire.total_newton_iterations();
  summary.total_coarse_newton_iterations = wire.total_coarse_newton_iterations();
  summary.completed = wire.completed();
  summary.failure = wire.failure();
  summary.seconds = wire.seconds();
  summary.coefficient_per_degree = wire.coefficient_per_degree();
  return summary;
}

}  // namespace modalfold
