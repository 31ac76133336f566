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
    if (energy <= energy0 + options.armijo * alpha * slope) return {true, alpha, energy};
    if (k == 0 && round_off && energy_change_is_round_off(energy0, energy) && round_off(alpha)) {
      return {true, alpha, energy};
    }
  }
  return {};
}

double expand_while_decreasing(double alpha, double energy, int max_doublings,
                               const std::function<double(double alpha)>& energy_at) {
  double best_alpha = alpha;
  double best_energy = energy;
  bool last_was_best = true;  // the caller's last trial was at `alpha`
  for (int k = 0; k < max_doublings; ++k) {
    const double trial = energy_at(2.0 * best_alpha);
    last_was_best = trial < best_energy;
    if (!last_was_best) break;
    best_alpha *= 2.0;
    best_energy = trial;
  }
  if (!last_was_best) energy_at(best_alpha);
  return best_alpha;
}

}  // namespace modalfold
