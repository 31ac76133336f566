#include "core/energy/dihedral_angle.h"

#include <cmath>

namespace modalfold {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Matrix9d_ = Eigen::Matrix<double, 9, 9>;
using Vector9d_ = Eigen::Matrix<double, 9, 1>;

Matrix3d cross_matrix(const Vector3d& v) {
  Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

/// Maps derivatives in the local variables [e a b] to the stencil [x0 x1 x2 x3]:
/// e = x1 − x0, a = x2 − x0, b = x3 − x0.
void to_stencil(const Vector9d_& g9, const Matrix9d_* h9, Vector12d* gradient, Matrix12d* hessian) {
  if (gradient != nullptr) {
    gradient->segment<3>(3) = g9.segment<3>(0);
    gradient->segment<3>(6) = g9.segment<3>(3);
    gradient->segment<3>(9) = g9.segment<3>(6);
    gradient->segment<3>(0) = -(g9.segment<3>(0) + g9.segment<3>(3) + g9.segment<3>(6));
  }
  if (hessian != nullptr) {
    const Matrix9d_& h = *h9;
    hessian->bottomRightCorner<9, 9>() = h;
    Eigen::Matrix<double, 3, 9> row_sum = Eigen::Matrix<double, 3, 9>::Zero();
    for (int i = 0; i < 3; ++i) row_sum += h.block<3, 9>(3 * i, 0);
    hessian->block<3, 9>(0, 3) = -row_sum;
    hessian->block<9, 3>(3, 0) = -row_sum.transpose();
    hessian->block<3, 3>(0, 0) =
        row_sum.block<3, 3>(0, 0) + row_sum.block<3, 3>(0, 3) + row_sum.block<3, 3>(0, 6);
  }
}

}  // namespace

double dihedral_angle(const Vector12d& x, Vector12d* gradient, Matrix12d* hessian) {
  const Vector3d x0 = x.segment<3>(0);
  const Vector3d e = x.segment<3>(3) - x0;
  const Vector3d a = x.segment<3>(6) - x0;
  const Vector3d b = x.segment<3>(9) - x0;

  const double length = e.norm();
  const double ea = e.dot(a), eb = e.dot(b), ab = a.dot(b), ee = e.dot(e);
  const Vector3d a_cross_b = a.cross(b);
  const double triple = e.dot(a_cross_b);  // det[e a b]
  const double s = -length * triple;       // (nA × nB)·ê
  const double c = ea * eb - ee * ab;      // nA·nB
  const double r2 = s * s + c * c;
  if (gradient != nullptr) gradient->setZero();
  if (hessian != nullptr) hessian->setZero();
  if (!(r2 > 0.0) || !(length > 0.0)) return 0.0;
  const double theta = std::atan2(s, c);
  if (gradient == nullptr && hessian == nullptr) return theta;

  // Gradients of c and of T = det[e a b] in [e a b].
  Vector9d_ grad_c, grad_t;
  grad_c << a * eb + b * ea - 2.0 * ab * e, e * eb - b * ee, e * ea - a * ee;
  grad_t << a_cross_b, b.cross(e), e.cross(a);
  // s = −L T, L = |e|.
  Vector9d_ grad_l = Vector9d_::Zero();
  grad_l.segment<3>(0) = e / length;
  const Vector9d_ grad_s = -(triple * grad_l + length * grad_t);

  const Vector9d_ g9 = (c * grad_s - s * grad_c) / r2;  // d atan2(s, c)
  if (hessian == nullptr) {
    to_stencil(g9, nullptr, gradient, nullptr);
    return theta;
  }

  const Matrix3d I = Matrix3d::Identity();
  Matrix9d_ hess_c = Matrix9d_::Zero();
  hess_c.block<3, 3>(0, 0) = a * b.transpose() + b * a.transpose() - 2.0 * ab * I;
  hess_c.block<3, 3>(0, 3) = eb * I + b * e.transpose() - 2.0 * e * b.transpose();
  hess_c.block<3, 3>(0, 6) = ea * I + a * e.transpose() - 2.0 * e * a.transpose();
  hess_c.block<3, 3>(3, 6) = e * e.transpose() - ee * I;
  hess_c.block<3, 3>(3, 0) = hess_c.block<3, 3>(0, 3).transpose();
  hess_c.block<3, 3>(6, 0) = hess_c.block<3, 3>(0, 6).transpose();
  hess_c.block<3, 3>(6, 3) = hess_c.block<3, 3>(3, 6).transpose();

  Matrix9d_ hess_t = Matrix9d_::Zero();
  hess_t.block<3, 3>(0, 3) = -cross_matrix(b);  // d(a × b)/da
  hess_t.block<3, 3>(0, 6) = cross_matrix(a);   // d(a × b)/db
  hess_t.block<3, 3>(3, 6) = -cross_matrix(e);  // d(b × e)/db
  hess_t.block<3, 3>(3, 0) = hess_t.block<3, 3>(0, 3).transpose();
  hess_t.block<3, 3>(6, 0) = hess_t.block<3, 3>(0, 6).transpose();
  hess_t.block<3, 3>(6, 3) = hess_t.block<3, 3>(3, 6).transpose();

  Matrix9d_ hess_l = Matrix9d_::Zero();
  hess_l.block<3, 3>(0, 0) = (I - e * e.transpose() / ee) / length;
  const Matrix9d_ hess_s = -(triple * hess_l + grad_l * grad_t.transpose() +
                             grad_t * grad_l.transpose() + length * hess_t);

  // d² atan2(s, c) = (c H_s − s H_c)/r² − sym(g ⊗ ∇r²)/r², ∇r² = 2 s ∇s + 2 c ∇c.
  const Vector9d_ grad_r2 = 2.0 * (s * grad_s + c * grad_c);
  const Matrix9d_ h9 = (c * hess_s - s * hess_c) / r2 -
                       (g9 * grad_r2.transpose() + grad_r2 * g9.transpose()) / (2.0 * r2);
  to_stencil(g9, &h9, gradient, hessian);
  return theta;
}

}  // namespace modalfold
