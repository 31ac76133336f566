#include "core/energy/psd_projection.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

namespace modalfold {
namespace {

/// Pivots below −kIndefiniteTolerance · max|diagonal| count as negative: round-off on an
/// exactly singular PSD matrix (rigid null space) must not trigger the eigendecomposition.
constexpr double kIndefiniteTolerance = 1e-12;

template <int N>
bool project(Eigen::Matrix<double, N, N>& hessian) {
  const double scale = hessian.diagonal().cwiseAbs().maxCoeff();
  if (scale == 0.0) return false;
  Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(hessian);
  if (ldlt.info() == Eigen::Success && ldlt.vectorD().minCoeff() >= -kIndefiniteTolerance * scale) {
    return false;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eigen(hessian);
  const auto clamped = eigen.eigenvalues().cwiseMax(0.0);
  hessian = eigen.eigenvectors() * clamped.asDiagonal() * eigen.eigenvectors().transpose();
  return true;
}

/// An orthonormal basis (3V × 3(V − 1)) of the vectors of V points that sum to zero, by
/// axis: Helmert's contrasts (1, …, 1, −k, 0, …) / √(k (k + 1)), k = 1 … V − 1, on each axis.
template <int V>
Eigen::Matrix<double, 3 * V, 3 * (V - 1)> translation_free_basis() {
  Eigen::Matrix<double, 3 * V, 3 * (V - 1)> q = Eigen::Matrix<double, 3 * V, 3 * (V - 1)>::Zero();
  for (int k = 1; k < V; ++k) {
    const double norm = std::sqrt(static_cast<double>(k * (k + 1)));
    for (int a = 0; a < 3; ++a) {
      for (int i = 0; i < k; ++i) q(3 * i + a, 3 * (k - 1) + a) = 1.0 / norm;
      q(3 * k + a, 3 * (k - 1) + a) = -static_cast<double>(k) / norm;
    }
  }
  return q;
}

template <int V>
bool project_translation_invariant(Matrix12d& hessian) {
  constexpr int kFull = 3 * V, kReduced = 3 * (V - 1);
  static const Eigen::Matrix<double, kFull, kReduced> q = translation_free_basis<V>();
  Eigen::Matrix<double, kReduced, kReduced> reduced =
      q.transpose() * hessian.topLeftCorner<kFull, kFull>() * q;
  if (!project<kReduced>(reduced)) return false;
  hessian.topLeftCorner<kFull, kFull>() = q * reduced * q.transpose();
  return true;
}

}  // namespace

bool project_translation_invariant_to_psd(Matrix12d& hessian, int vertices) {
  switch (vertices) {
    case 2:
      return project_translation_invariant<2>(hessian);
    case 3:
      return project_translation_invariant<3>(hessian);
    default:
      return project_translation_invariant<4>(hessian);
  }
}

bool project_to_psd(Matrix9d& hessian) { return project<9>(hessian); }
bool project_to_psd(Matrix12d& hessian) { return project<12>(hessian); }
bool project_to_psd(Matrix18d& hessian) { return project<18>(hessian); }

}  // namespace modalfold
