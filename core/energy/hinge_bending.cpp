#include "core/energy/hinge_bending.h"

#include <cmath>
#include <numbers>

#include "core/energy/dihedral_angle.h"

namespace modalfold {

double hinge_weight(double hinge_stiffness, double rest_edge_length, double rest_area_0,
                    double rest_area_1) {
  return 3.0 * hinge_stiffness * rest_edge_length * rest_edge_length / (rest_area_0 + rest_area_1);
}

double wrapped_angle_difference(double theta, double theta_rest) {
  constexpr double kPi = std::numbers::pi;
  // A rest angle from extrapolation can lie anywhere (c times a mode's angle), so wrap in
  // O(1): a subtract-2π loop would never end for |d| beyond 2π / ulp. remainder is exact.
  double d = std::remainder(theta - theta_rest, 2.0 * kPi);
  if (d <= -kPi) d += 2.0 * kPi;
  return d;
}

double hinge_energy(const Vector12d& x, double weight, double rest_angle, Vector12d* gradient,
                    Matrix12d* hessian) {
  Vector12d grad_theta;
  Matrix12d hess_theta;
  const bool derivatives = gradient != nullptr || hessian != nullptr;
  const double theta = dihedral_angle(x, derivatives ? &grad_theta : nullptr,
                                      hessian != nullptr ? &hess_theta : nullptr);
  const double d = wrapped_angle_difference(theta, rest_angle);
  if (gradient != nullptr) *gradient = (2.0 * weight * d) * grad_theta;
  if (hessian != nullptr) {
    *hessian =
        (2.0 * weight) * (grad_theta * grad_theta.transpose()) + (2.0 * weight * d) * hess_theta;
  }
  return weight * d * d;
}

Vector12d hinge_rest_angle_force_derivative(const Vector12d& x, double weight) {
  Vector12d grad_theta;
  dihedral_angle(x, &grad_theta, nullptr);
  return (-2.0 * weight) * grad_theta;
}

}  // namespace modalfold
