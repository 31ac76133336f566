#pragma once
/// Armijo backtracking along a Newton step, shared by the static and compliant solvers.

#include <functional>

#include "core/solve/newton.h"

namespace modalfold {

struct LineSearchOutcome {
  bool accepted = false;
  double alpha = 0.0;   ///< the accepted step length (0 when none was)
  double energy = 0.0;  ///< the energy at the accepted α (the last trial's: no need to redo it)
};

/// Whether the change from energy0 to energy is lost in the summation round-off over the
/// elements (near a solution the energy then says nothing about a step).
bool energy_change_is_round_off(double energy0, double energy);

/// Tries α = alpha0 · backtrack^k, k < max_line_search_steps, and accepts the first whose
/// trial energy E(α) (`energy_at`; a non-finite value rejects α) satisfies
/// E(α) <= energy0 + armijo · α · slope. `round_off` (optional) is asked once, for the first
/// trial, when its energy change is lost in summation round-off: near a solution the energy
/// says nothing, and the caller may judge the step by another measure (the force).
LineSearchOutcome armijo_backtracking(const NewtonOptions& options, double energy0, double slope,
                                      double alpha0,
                                      const std::function<double(double alpha)>& energy_at,
                                      const std::function<bool(double alpha)>& round_off = {});

/// After a shifted step was accepted whole: doubles α from `alpha` while the energy keeps
/// falling, at most `max_doublings` times, and returns the α of the lowest energy seen
/// (`alpha` itself when the first doubling does not lower it). Near a saddle the shift
/// shortens the step along negative curvature by about μ/(μ − |λ|), so the escape grows by
/// only ~10 % per iteration; energy evaluations are what lengthening it costs. energy_at
/// is last called at the returned α (its side effects, such as a trial state, are that α's).
double expand_while_decreasing(double alpha, double energy, int max_doublings,
                               const std::function<double(double alpha)>& energy_at);

}  // namespace modalfold
