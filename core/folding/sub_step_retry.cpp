#include "core/folding/sub_step_retry.h"

#include <algorithm>
#include <cmath>

namespace modalfold {

double retry_sub_step(double sub_step, double nominal, double min_step, SolveStatus failed,
                      const ExtrapolationRequest& request) {
  const double half = sub_step / 2.0;
  const double snap_size = std::max(request.snap_step_fraction * std::abs(nominal), min_step);
  if (!request.snap_through || failed != SolveStatus::kMaxIterations ||
      std::abs(half) <= snap_size) {
    return half;
  }
  return half < 0 ? -snap_size : snap_size;
}

}  // namespace modalfold
