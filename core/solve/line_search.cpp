#include "core/solve/line_search.h"

#include <algorithm>
#include <cmath>

namespace modalfold {
namespace {

/// Relative energy changes below this are summation round-off over the elements (~1e4 ulps).
constexpr double kEnergyNoise = 1e-12;

}  // namespace

bool energy_change_is_round_off(double energy0, double energy) {
  return std::abs(energy - energy0) <= kEnergyNoise * std::max(std::abs(energy), std::abs(energy0));
}

LineSearchOutcome armijo_backtracking(const NewtonOptions& options, double energy0, double slope,
                                      double alpha0,
                                      const std::function<double(double alpha)>& energy_at,
                                      const std::function<bool(double alpha)>& round_off) {
  double alpha = alpha0;
  for (int k = 0; k < options.max_line_search_steps; ++k, alpha *= options.backtrack) {
    const double energy = energy_at(alpha);
    if (!std::isfinite(energy)) continue;
    if (energy <= energy0 + options.armijo * alpha * slope) return {true, alpha};
    if (k == 0 && round_off && energy_change_is_round_off(energy0, energy) && round_off(alpha)) {
      return {true, alpha};
    }
  }
  return {};
}

}  // namespace modalfold
