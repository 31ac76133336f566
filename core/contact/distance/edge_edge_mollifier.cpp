#include "core/contact/distance/edge_edge_mollifier.h"

#include <Eigen/Geometry>

#include "core/contact/distance/distance_algebra.h"

namespace modalfold {
namespace {

using contact_detail::BlockMap;
using contact_detail::Jet;

/// e1 = ea1 − ea0, e2 = eb1 − eb0 over [ea0 ea1 eb0 eb1].
constexpr BlockMap<2, 4> kCrossMap = {{{-1, 1, 0, 0}, {0, 0, -1, 1}}};

Jet<12> cross_jet(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                  const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1, int order) {
  return contact_detail::pull_back<2, 4>(
      contact_detail::cross_squared_norm_jet(ea1 - ea0, eb1 - eb0, order), kCrossMap, order);
}

}  // namespace

double edge_edge_mollifier_threshold(const Eigen::Vector3d& ea0_rest,
                                     const Eigen::Vector3d& ea1_rest,
                                     const Eigen::Vector3d& eb0_rest,
                                     const Eigen::Vector3d& eb1_rest) {
  return kMollifierFraction * (ea1_rest - ea0_rest).squaredNorm() *
         (eb1_rest - eb0_rest).squaredNorm();
}

double edge_edge_cross_squarednorm(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                   const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1) {
  return (ea1 - ea0).cross(eb1 - eb0).squaredNorm();
}
Vector12d edge_edge_cross_squarednorm_gradient(const Eigen::Vector3d& ea0,
                                               const Eigen::Vector3d& ea1,
                                               const Eigen::Vector3d& eb0,
                                               const Eigen::Vector3d& eb1) {
  return cross_jet(ea0, ea1, eb0, eb1, 1).gradient;
}
Matrix12d edge_edge_cross_squarednorm_hessian(const Eigen::Vector3d& ea0,
                                              const Eigen::Vector3d& ea1,
                                              const Eigen::Vector3d& eb0,
                                              const Eigen::Vector3d& eb1) {
  return cross_jet(ea0, ea1, eb0, eb1, 2).hessian;
}

double mollifier(double x, double eps_x) {
  if (x >= eps_x) return 1.0;
  const double y = x / eps_x;
  return y * (2.0 - y);
}
double mollifier_first_derivative(double x, double eps_x) {
  if (x >= eps_x) return 0.0;
  return 2.0 * (1.0 - x / eps_x) / eps_x;
}
double mollifier_second_derivative(double x, double eps_x) {
  if (x >= eps_x) return 0.0;
  return -2.0 / (eps_x * eps_x);
}

double edge_edge_mollifier(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                           const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1, double eps_x) {
  return mollifier(edge_edge_cross_squarednorm(ea0, ea1, eb0, eb1), eps_x);
}
Vector12d edge_edge_mollifier_gradient(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                       const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                                       double eps_x) {
  const Jet<12> x = cross_jet(ea0, ea1, eb0, eb1, 1);
  return mollifier_first_derivative(x.value, eps_x) * x.gradient;
}
Matrix12d edge_edge_mollifier_hessian(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                      const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                                      double eps_x) {
  const Jet<12> x = cross_jet(ea0, ea1, eb0, eb1, 2);
  if (x.value >= eps_x) return Matrix12d::Zero();
  return mollifier_second_derivative(x.value, eps_x) * (x.gradient * x.gradient.transpose()) +
         mollifier_first_derivative(x.value, eps_x) * x.hessian;
}

}  // namespace modalfold
