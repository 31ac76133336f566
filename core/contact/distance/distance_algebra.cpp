#include "core/contact/distance/distance_algebra.h"

#include <Eigen/Geometry>

namespace modalfold::contact_detail {

Jet<6> line_distance_jet(const Eigen::Vector3d& r, const Eigen::Vector3d& e, int order) {
  const double c = r.dot(e);
  const double w = e.squaredNorm();
  Jet<6> jet;
  jet.value = r.squaredNorm() - c * c / w;
  if (order >= 1) {
    jet.gradient.head<3>() = 2.0 * r - (2.0 * c / w) * e;
    jet.gradient.tail<3>() = (-2.0 * c / w) * r + (2.0 * c * c / (w * w)) * e;
  }
  if (order >= 2) {
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d eeT = e * e.transpose();
    const Eigen::Matrix3d erT = e * r.transpose();
    jet.hessian.block<3, 3>(0, 0) = 2.0 * I - (2.0 / w) * eeT;
    const Eigen::Matrix3d re = (-2.0 / w) * (erT + c * I) + (4.0 * c / (w * w)) * eeT;
    jet.hessian.block<3, 3>(0, 3) = re;
    jet.hessian.block<3, 3>(3, 0) = re.transpose();
    jet.hessian.block<3, 3>(3, 3) = (-2.0 / w) * (r * r.transpose()) +
                                    (4.0 * c / (w * w)) * (erT + erT.transpose()) +
                                    (2.0 * c * c / (w * w)) * I - (8.0 * c * c / (w * w * w)) * eeT;
  }
  return jet;
}

namespace {

/// ∇q and ∇²q of q = |e1 × e2|² over [e1 e2] (shared by the plane and cross kernels).
void cross_norm_derivatives(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                            const Eigen::Vector3d& n, Eigen::Matrix<double, 6, 1>* gradient,
                            Eigen::Matrix<double, 6, 6>* hessian) {
  if (gradient != nullptr) {
    gradient->head<3>() = 2.0 * e2.cross(n);
    gradient->tail<3>() = 2.0 * n.cross(e1);
  }
  if (hessian != nullptr) {
    const Eigen::Matrix3d c1 = cross_matrix(e1), c2 = cross_matrix(e2);
    const Eigen::Matrix3d off = 2.0 * (-cross_matrix(n) + c2 * c1);
    hessian->block<3, 3>(0, 0) = -2.0 * c2 * c2;
    hessian->block<3, 3>(0, 3) = off;
    hessian->block<3, 3>(3, 0) = off.transpose();
    hessian->block<3, 3>(3, 3) = -2.0 * c1 * c1;
  }
}

}  // namespace

Jet<6> cross_squared_norm_jet(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, int order) {
  const Eigen::Vector3d n = e1.cross(e2);
  Jet<6> jet;
  jet.value = n.squaredNorm();
  cross_norm_derivatives(e1, e2, n, order >= 1 ? &jet.gradient : nullptr,
                         order >= 2 ? &jet.hessian : nullptr);
  return jet;
}

Jet<9> plane_distance_jet(const Eigen::Vector3d& r, const Eigen::Vector3d& e1,
                          const Eigen::Vector3d& e2, int order) {
  const Eigen::Vector3d n = e1.cross(e2);
  const double s = r.dot(n);
  const double q = n.squaredNorm();
  Jet<9> jet;
  jet.value = s * s / q;
  if (order < 1) return jet;

  Eigen::Matrix<double, 9, 1> ds;
  ds << n, e2.cross(r), r.cross(e1);
  Eigen::Matrix<double, 9, 1> dq = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 6, 1> dq_e;
  Eigen::Matrix<double, 6, 6> hq_e;
  cross_norm_derivatives(e1, e2, n, &dq_e, order >= 2 ? &hq_e : nullptr);
  dq.tail<6>() = dq_e;
  jet.gradient = (2.0 * s / q) * ds - (s * s / (q * q)) * dq;
  if (order < 2) return jet;

  Eigen::Matrix<double, 9, 9> hs = Eigen::Matrix<double, 9, 9>::Zero();
  const Eigen::Matrix3d re1 = -cross_matrix(e2), re2 = cross_matrix(e1), e1e2 = -cross_matrix(r);
  hs.block<3, 3>(0, 3) = re1;
  hs.block<3, 3>(3, 0) = re1.transpose();
  hs.block<3, 3>(0, 6) = re2;
  hs.block<3, 3>(6, 0) = re2.transpose();
  hs.block<3, 3>(3, 6) = e1e2;
  hs.block<3, 3>(6, 3) = e1e2.transpose();
  const Eigen::Matrix<double, 9, 9> cross_terms = ds * dq.transpose();
  jet.hessian = (2.0 / q) * (ds * ds.transpose()) + (2.0 * s / q) * hs -
                (2.0 * s / (q * q)) * (cross_terms + cross_terms.transpose()) +
                (2.0 * s * s / (q * q * q)) * (dq * dq.transpose());
  jet.hessian.block<6, 6>(3, 3) -= (s * s / (q * q)) * hq_e;
  return jet;
}

}  // namespace modalfold::contact_detail
