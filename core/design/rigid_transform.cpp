#include "core/design/rigid_transform.h"

#include <cmath>

namespace modalfold {
namespace {

/// Below this angle the Rodrigues coefficients come from their Taylor series: the closed
/// forms lose digits to cancellation (C and D below divide by θ^3 and θ^4), while the series
/// truncated after θ^4 is exact to round-off (next term ~θ^6 / 10^5).
constexpr double kSeriesAngle = 1e-2;

Eigen::Matrix3d rotation_generator(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

/// A = sin θ/θ, B = (1 - cos θ)/θ^2, C = A'(θ)/θ, D = B'(θ)/θ.
struct RodriguesCoefficients {
  double a, b, c, d;
};

RodriguesCoefficients rodrigues_coefficients(double theta) {
  if (theta < kSeriesAngle) {
    const double t2 = theta * theta, t4 = t2 * t2;
    return {1.0 - t2 / 6.0 + t4 / 120.0, 0.5 - t2 / 24.0 + t4 / 720.0,
            -1.0 / 3.0 + t2 / 30.0 - t4 / 840.0, -1.0 / 12.0 + t2 / 180.0 - t4 / 6720.0};
  }
  const double s = std::sin(theta), co = std::cos(theta);
  const double t2 = theta * theta;
  return {s / theta, (1.0 - co) / t2, (theta * co - s) / (t2 * theta),
          (theta * s - 2.0 * (1.0 - co)) / (t2 * t2)};
}

}  // namespace

Eigen::Matrix3d rotation_matrix(const Eigen::Vector3d& omega) {
  const RodriguesCoefficients k = rodrigues_coefficients(omega.norm());
  const Eigen::Matrix3d w = rotation_generator(omega);
  return Eigen::Matrix3d::Identity() + k.a * w + k.b * w * w;
}

std::array<Eigen::Matrix3d, 3> rotation_matrix_derivatives(const Eigen::Vector3d& omega) {
  const RodriguesCoefficients k = rodrigues_coefficients(omega.norm());
  const Eigen::Matrix3d w = rotation_generator(omega);
  const Eigen::Matrix3d w2 = w * w;
  std::array<Eigen::Matrix3d, 3> d;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix3d e = rotation_generator(Eigen::Vector3d::Unit(i));
    // d/domega_i of A(θ) [w] + B(θ) [w]^2, with dθ/domega_i = omega_i / θ.
    d[i] = k.a * e + k.b * (e * w + w * e) + omega[i] * (k.c * w + k.d * w2);
  }
  return d;
}

Eigen::Vector3d vertex_centroid(const Eigen::VectorXd& x) {
  const Eigen::Index n = x.size() / 3;
  if (n == 0) return Eigen::Vector3d::Zero();
  return x.reshaped(3, n).rowwise().mean();
}

Eigen::VectorXd apply_rigid_transform(const Eigen::VectorXd& x, const RigidParameters& r) {
  const Eigen::Index n = x.size() / 3;
  const Eigen::Matrix3d rotation = rotation_matrix(r.head<3>());
  const Eigen::Vector3d centroid = vertex_centroid(x);
  const Eigen::Vector3d shift = centroid + r.tail<3>();
  Eigen::VectorXd y(x.size());
  for (Eigen::Index v = 0; v < n; ++v) {
    y.segment<3>(3 * v) = rotation * (x.segment<3>(3 * v) - centroid) + shift;
  }
  return y;
}

void rigid_transform_pullback(const Eigen::VectorXd& x, const RigidParameters& r,
                              const Eigen::VectorXd& dT_dy, Eigen::VectorXd& dT_dx,
                              RigidParameters& dT_dr) {
  const Eigen::Index n = x.size() / 3;
  const Eigen::Matrix3d rotation = rotation_matrix(r.head<3>());
  const std::array<Eigen::Matrix3d, 3> derivatives = rotation_matrix_derivatives(r.head<3>());
  const Eigen::Vector3d centroid = vertex_centroid(x);
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  dT_dr.setZero();
  dT_dx.resize(x.size());
  for (Eigen::Index v = 0; v < n; ++v) {
    const Eigen::Vector3d g = dT_dy.segment<3>(3 * v);
    const Eigen::Vector3d arm = x.segment<3>(3 * v) - centroid;
    total += g;
    for (int k = 0; k < 3; ++k) dT_dr[k] += g.dot(derivatives[k] * arm);
    dT_dx.segment<3>(3 * v) = rotation.transpose() * g;
  }
  dT_dr.tail<3>() = total;
  if (n > 0) {
    const Eigen::Vector3d centroid_term =
        (total - rotation.transpose() * total) / static_cast<double>(n);
    for (Eigen::Index v = 0; v < n; ++v) dT_dx.segment<3>(3 * v) += centroid_term;
  }
}

}  // namespace modalfold
