#include "core/folding/sub_step_retry.h"

#include <algorithm>
#include <cmath>

namespace modalfold {

double snap_step_size(double nominal, double min_step, const ExtrapolationRequest& request) {
  return std::max(request.snap_step_fraction * std::abs(nominal), min_step);
}

double retry_sub_step(double sub_step, double nominal, double min_step, SolveStatus failed,
                      const ExtrapolationRequest& request) {
  const double half = sub_step / 2.0;
  const double snap_size = snap_step_size(nominal, min_step, request);
  if (!request.snap_through || failed != SolveStatus::kMaxIterations ||
      std::abs(half) <= snap_size) {
    return half;
  }
  return half < 0 ? -snap_size : snap_size;
}

}  // namespace modalfold
