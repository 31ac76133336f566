#include "core/design/lbfgs_minimizer.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

namespace modalfold {
namespace {

/// A pair enters the memory only if s.y > kCurvatureFloor |s| |y|: this keeps the implicit
/// inverse Hessian positive definite when a step was taken without the curvature condition.
constexpr double kCurvatureFloor = 1e-12;
/// Growth factor while the step is too short and no upper bracket is known.
constexpr double kExtrapolation = 2.0;
/// After a failed evaluation at step length L, later first trials are capped at
/// kFailureCap * L; every iteration without a failure relaxes the cap by kCapRelax.
constexpr double kFailureCap = 0.5, kCapRelax = 2.0;
/// Safeguards of an interpolated step inside the bracket [lo, hi], as fractions of its width.
constexpr double kLowSafeguard = 0.1, kHighSafeguard = 0.5;

struct Pair {
  Eigen::VectorXd s, y;
  double rho;  ///< 1 / (s.y)
};

/// d = -H g by the two-loop recursion, H0 = (s.y / y.y) I of the newest pair.
Eigen::VectorXd search_direction(const std::deque<Pair>& memory, const Eigen::VectorXd& g) {
  Eigen::VectorXd q = -g;
  std::vector<double> alpha(memory.size());
  for (size_t i = memory.size(); i-- > 0;) {
    alpha[i] = memory[i].rho * memory[i].s.dot(q);
    q -= alpha[i] * memory[i].y;
  }
  if (!memory.empty()) q *= 1.0 / (memory.back().rho * memory.back().y.squaredNorm());
  for (size_t i = 0; i < memory.size(); ++i) {
    const double beta = memory[i].rho * memory[i].y.dot(q);
    q += (alpha[i] - beta) * memory[i].s;
  }
  return q;
}

struct Trial {
  double alpha = 0.0;
  double f = 0.0;
  Eigen::VectorXd z, g;
};

/// The next trial inside the bracket [lo, hi]: the minimiser of the quadratic through f(lo),
/// f'(lo), f(hi) when f(hi) is known, else bisection; kept away from both ends.
double next_inside_bracket(const Trial& lo, double lo_slope, double hi, double f_hi) {
  const double width = hi - lo.alpha;
  double next = lo.alpha + 0.5 * width;
  if (std::isfinite(f_hi)) {
    const double curvature = f_hi - lo.f - lo_slope * width;
    if (curvature > 0.0) next = lo.alpha - lo_slope * width * width / (2.0 * curvature);
  }
  return std::clamp(next, lo.alpha + kLowSafeguard * width, lo.alpha + kHighSafeguard * width);
}

struct LineSearchOutcome {
  std::optional<Trial> point;      ///< nullopt: no trial gave sufficient decrease
  bool evaluation_failed = false;  ///< some trial could not be evaluated
};

/// Bracketing weak-Wolfe search along d from `start` (alpha = 0, slope f'(0) < 0), first
/// trial `alpha`: lo satisfies Armijo (initially alpha = 0), hi does not (or could not be
/// evaluated). Out of trials, the best point with sufficient decrease. A failed evaluation
/// lowers `step_cap`; every evaluation is counted in `counts`.
LineSearchOutcome weak_wolfe_search(const LbfgsObjective& objective, const Trial& start,
                                    const Eigen::VectorXd& d, double slope, double alpha,
                                    const LbfgsOptions& options, double& step_cap,
                                    LbfgsResult& counts) {
  const double infinity = std::numeric_limits<double>::infinity();
  const double d_norm = d.norm();
  LineSearchOutcome outcome;
  Trial lo = start;
  double lo_slope = slope;
  double hi = infinity, f_hi = infinity;
  Trial trial;
  for (int t = 0; t < options.max_line_search; ++t) {
    trial.alpha = alpha;
    trial.z = start.z + alpha * d;
    trial.g.resize(start.z.size());
    const std::optional<double> value = objective(trial.z, trial.g);
    ++counts.evaluations;
    if (!value || !std::isfinite(*value)) {
      ++counts.failed_evaluations;
      outcome.evaluation_failed = true;
      step_cap = std::min(step_cap, kFailureCap * alpha * d_norm);
      hi = alpha;
      f_hi = infinity;
    } else if (*value > start.f + options.armijo * alpha * slope) {
      hi = alpha;
      f_hi = *value;
    } else {
      trial.f = *value;
      const double trial_slope = trial.g.dot(d);
      if (trial_slope >= options.wolfe * slope) {
        outcome.point = std::move(trial);
        return outcome;
      }
      lo = trial;  // sufficient decrease, but still steeply downhill: go further
      lo_slope = trial_slope;
    }
    alpha = hi == infinity ? kExtrapolation * alpha : next_inside_bracket(lo, lo_slope, hi, f_hi);
  }
  if (lo.alpha != 0.0) outcome.point = std::move(lo);
  return outcome;
}

/// Adds the step's (s, y) pair to the memory when its curvature keeps H positive definite,
/// dropping the oldest beyond `capacity`.
void remember(std::deque<Pair>& memory, Eigen::VectorXd s, Eigen::VectorXd y, int capacity) {
  Pair pair{std::move(s), std::move(y), 0.0};
  const double sy = pair.s.dot(pair.y);
  if (sy > kCurvatureFloor * pair.s.norm() * pair.y.norm()) {
    pair.rho = 1.0 / sy;
    memory.push_back(std::move(pair));
    if (static_cast<int>(memory.size()) > capacity) memory.pop_front();
  }
}

}  // namespace

LbfgsResult minimize_lbfgs(const LbfgsObjective& objective, const Eigen::VectorXd& z0, double f0,
                           const Eigen::VectorXd& g0, const LbfgsOptions& options,
                           const LbfgsProgress& progress) {
  LbfgsResult result;
  result.z = z0;
  result.f = f0;
  result.gradient = g0;
  std::deque<Pair> memory;
  // The longest first trial, learnt from failed evaluations.
  double step_cap = std::numeric_limits<double>::infinity();

  for (int k = 1; k <= options.max_iterations; ++k) {
    const Eigen::VectorXd& z = result.z;
    const Eigen::VectorXd& g = result.gradient;
    if (g.squaredNorm() == 0.0) {
      result.status = LbfgsStatus::kZeroGradient;
      return result;
    }
    Eigen::VectorXd d = search_direction(memory, g);
    double slope = g.dot(d);
    if (!(slope < 0.0)) {  // lost positive definiteness to round-off: restart
      memory.clear();
      d = -g;
      slope = -g.squaredNorm();
    }
    const double d_norm = d.norm();
    double alpha = memory.empty() ? options.first_step_length / d_norm : 1.0;
    alpha = std::min(alpha, step_cap / d_norm);
    LineSearchOutcome search = weak_wolfe_search(objective, Trial{0.0, result.f, z, g}, d, slope,
                                                 alpha, options, step_cap, result);
    if (!search.point) {
      result.status = LbfgsStatus::kLineSearchFailed;
      return result;
    }
    Trial& trial = *search.point;
    if (!search.evaluation_failed) step_cap *= kCapRelax;
    remember(memory, trial.z - z, trial.g - g, options.memory);
    result.z = std::move(trial.z);
    result.f = trial.f;
    result.gradient = std::move(trial.g);
    result.iterations = k;
    if (progress && !progress(k, result.z, result.f, result.gradient)) {
      result.status = LbfgsStatus::kStopped;
      return result;
    }
  }
  result.status = LbfgsStatus::kMaxIterations;
  return result;
}

}  // namespace modalfold
