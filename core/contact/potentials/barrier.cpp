#include "core/contact/potentials/barrier.h"

#include <algorithm>
#include <cmath>

namespace modalfold {

double barrier(double s, double s_hat) {
  if (s >= s_hat) return 0.0;
  const double t = s - s_hat;
  return -t * t * std::log(s / s_hat);
}

double barrier_first_derivative(double s, double s_hat) {
  if (s >= s_hat) return 0.0;
  const double t = s - s_hat;
  return -2.0 * t * std::log(s / s_hat) - t * t / s;
}

double barrier_second_derivative(double s, double s_hat) {
  if (s >= s_hat) return 0.0;
  const double t = s - s_hat;
  return -2.0 * std::log(s / s_hat) - 4.0 * t / s + t * t / (s * s);
}

double default_activation_distance(double mean_edge_length) {
  return kActivationFraction * mean_edge_length;
}

double characteristic_barrier_stiffness(double force_scale, double activation_distance) {
  const double d = kTargetGapFraction * activation_distance;
  const double s_hat = activation_distance * activation_distance;
  // Force of one pair at distance d per unit κ: −d(b(d²))/dd = −2 d b′(d²) > 0.
  const double force_per_stiffness = -2.0 * d * barrier_first_derivative(d * d, s_hat);
  return force_scale / force_per_stiffness;
}

double initial_barrier_stiffness(const Eigen::VectorXd& elastic_gradient,
                                 const Eigen::VectorXd& barrier_gradient, double kappa_min,
                                 double kappa_max) {
  const double norm2 = barrier_gradient.squaredNorm();
  if (!(norm2 > 0.0)) return kappa_min;
  const double kappa = -elastic_gradient.dot(barrier_gradient) / norm2;
  return std::clamp(kappa, kappa_min, kappa_max);
}

double update_barrier_stiffness(double kappa, double kappa_max, double previous_min_distance,
                                double min_distance, double activation_distance) {
  const double gap = kStiffnessGrowthGap * activation_distance;
  if (previous_min_distance < gap && min_distance < gap && min_distance < previous_min_distance) {
    return std::min(kappa_max, 2.0 * kappa);
  }
  return kappa;
}

}  // namespace modalfold
