#include "core/energy/shape_operator_bending.h"

#include "core/energy/dihedral_angle.h"

namespace modalfold {
namespace {

/// [S00, S11, S01] → Voigt [S00, S11, 2 S01].
Eigen::Vector3d to_voigt(const Eigen::Vector3d& tensor) {
  return {tensor(0), tensor(1), 2.0 * tensor(2)};
}

Vector12d gather(const Vector18d& x, const std::array<int, 4>& stencil) {
  Vector12d local;
  for (int k = 0; k < 4; ++k) local.segment<3>(3 * k) = x.segment<3>(3 * stencil[k]);
  return local;
}

}  // namespace

std::array<int, 4> shape_operator_hinge_stencil(int edge) {
  return {(edge + 1) % 3, (edge + 2) % 3, edge, 3 + edge};
}

ShapeOperatorRest shape_operator_rest(const Eigen::Vector3d& X0, const Eigen::Vector3d& X1,
                                      const Eigen::Vector3d& X2, const Eigen::Vector3d& d0,
                                      const Eigen::Vector3d& d1, double thickness,
                                      const std::array<bool, 3>& has_flap) {
  const Eigen::Vector3d X[3] = {X0, X1, X2};
  const Eigen::Vector3d normal = (X1 - X0).cross(X2 - X0);
  const double area = 0.5 * normal.norm();
  ShapeOperatorRest rest;
  rest.has_flap = has_flap;
  rest.bending_factor = area * thickness * thickness * thickness / 24.0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d edge = X[(i + 2) % 3] - X[(i + 1) % 3];
    const double length = edge.norm();
    // In-plane unit normal of the edge; its sign does not matter in t̂ t̂ᵀ.
    const Eigen::Vector3d t = normal.cross(edge).normalized();
    const double t0 = t.dot(d0), t1 = t.dot(d1);
    rest.edge_weights[i] = Eigen::Vector3d::Zero();
    if (has_flap[i])
      rest.edge_weights[i] = Eigen::Vector3d(t0 * t0, t1 * t1, t0 * t1) * (length / (2.0 * area));
  }
  return rest;
}

Eigen::Vector3d shape_operator(const Vector18d& x, const ShapeOperatorRest& rest,
                               Eigen::Matrix<double, 3, 18>* jacobian) {
  Eigen::Vector3d S = Eigen::Vector3d::Zero();
  if (jacobian != nullptr) jacobian->setZero();
  for (int i = 0; i < 3; ++i) {
    if (!rest.has_flap[i]) continue;
    const auto stencil = shape_operator_hinge_stencil(i);
    Vector12d grad;
    const double theta = dihedral_angle(gather(x, stencil), jacobian ? &grad : nullptr);
    S += theta * rest.edge_weights[i];
    if (jacobian != nullptr) {
      for (int k = 0; k < 4; ++k) {
        jacobian->block<3, 3>(0, 3 * stencil[k]) +=
            rest.edge_weights[i] * grad.segment<3>(3 * k).transpose();
      }
    }
  }
  return S;
}

double shape_operator_energy(const Vector18d& x, const ShapeOperatorRest& rest,
                             const Eigen::Matrix3d& stiffness, const Eigen::Vector3d& rest_shape,
                             Vector18d* gradient, Matrix18d* hessian) {
  const bool derivatives = gradient != nullptr || hessian != nullptr;
  Eigen::Vector3d S = Eigen::Vector3d::Zero();
  Vector12d grad_theta[3];
  Matrix12d hess_theta[3];
  std::array<int, 4> stencils[3];
  for (int i = 0; i < 3; ++i) {
    if (!rest.has_flap[i]) continue;
    stencils[i] = shape_operator_hinge_stencil(i);
    const double theta =
        dihedral_angle(gather(x, stencils[i]), derivatives ? &grad_theta[i] : nullptr,
                       hessian != nullptr ? &hess_theta[i] : nullptr);
    S += theta * rest.edge_weights[i];
  }
  const Eigen::Vector3d v = to_voigt(S - rest_shape);
  const Eigen::Vector3d Cv = stiffness * v;
  const double kappa = rest.bending_factor;
  const double energy = kappa * v.dot(Cv);
  if (!derivatives) return energy;

  // dW/dthetaᵢ = 2κ (C v)·wᵢ_voigt ; d²W/dthetaᵢ dthetaⱼ = 2κ wᵢᵀ C wⱼ (Voigt).
  Eigen::Vector3d w_voigt[3];
  double dW_dtheta[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i < 3; ++i) {
    w_voigt[i] = to_voigt(rest.edge_weights[i]);
    dW_dtheta[i] = rest.has_flap[i] ? 2.0 * kappa * Cv.dot(w_voigt[i]) : 0.0;
  }
  if (gradient != nullptr) {
    gradient->setZero();
    for (int i = 0; i < 3; ++i) {
      if (!rest.has_flap[i]) continue;
      for (int k = 0; k < 4; ++k)
        gradient->segment<3>(3 * stencils[i][k]) += dW_dtheta[i] * grad_theta[i].segment<3>(3 * k);
    }
  }
  if (hessian != nullptr) {
    hessian->setZero();
    for (int i = 0; i < 3; ++i) {
      if (!rest.has_flap[i]) continue;
      for (int k = 0; k < 4; ++k) {
        for (int l = 0; l < 4; ++l) {
          hessian->block<3, 3>(3 * stencils[i][k], 3 * stencils[i][l]) +=
              dW_dtheta[i] * hess_theta[i].block<3, 3>(3 * k, 3 * l);
        }
      }
      for (int j = 0; j < 3; ++j) {
        if (!rest.has_flap[j]) continue;
        const double coupling = 2.0 * kappa * w_voigt[i].dot(stiffness * w_voigt[j]);
        for (int k = 0; k < 4; ++k) {
          for (int l = 0; l < 4; ++l) {
            hessian->block<3, 3>(3 * stencils[i][k], 3 * stencils[j][l]) +=
                coupling * grad_theta[i].segment<3>(3 * k) *
                grad_theta[j].segment<3>(3 * l).transpose();
          }
        }
      }
    }
  }
  return energy;
}

Vector18d shape_operator_rest_force_derivative(const Vector18d& x, const ShapeOperatorRest& rest,
                                               const Eigen::Matrix3d& stiffness,
                                               const Eigen::Vector3d& direction) {
  Eigen::Matrix<double, 3, 18> jacobian;
  shape_operator(x, rest, &jacobian);
  // ∇W = 2κ Jᵀ_voigt C v with v linear in −S_rest: derivative along δ is −2κ J_voigtᵀ C δ_voigt.
  Eigen::Matrix<double, 3, 18> jacobian_voigt = jacobian;
  jacobian_voigt.row(2) *= 2.0;
  return -2.0 * rest.bending_factor * jacobian_voigt.transpose() *
         (stiffness * to_voigt(direction));
}

}  // namespace modalfold
