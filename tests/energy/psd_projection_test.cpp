#include "core/energy/psd_projection.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>

#include "support/finite_difference.h"

namespace modalfold {
namespace {

TEST(PsdProjection, LeavesSemiDefiniteMatricesUntouched) {
  auto& rng = testing::test_rng();
  const Eigen::MatrixXd A = testing::random_vector(81, 1.0, rng).reshaped(9, 9);
  Matrix9d H = A * A.transpose();
  const Matrix9d before = H;
  EXPECT_FALSE(project_to_psd(H));
  EXPECT_EQ(H, before);
}

/// A symmetric matrix with the given spectrum in a random orthonormal basis.
template <int N>
Eigen::Matrix<double, N, N> with_spectrum(const Eigen::Matrix<double, N, 1>& eigenvalues,
                                          Eigen::Matrix<double, N, N>& basis) {
  auto& rng = testing::test_rng();
  const Eigen::MatrixXd A = testing::random_vector(N * N, 1.0, rng).reshaped(N, N);
  basis = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ() * Eigen::MatrixXd::Identity(N, N);
  return basis * eigenvalues.asDiagonal() * basis.transpose();
}

/// The projection of an indefinite matrix is the nearest PSD matrix in the Frobenius norm:
/// the same eigenvectors with the negative eigenvalues set to zero, the others kept.
template <int N>
void expect_clamped_spectrum() {
  Eigen::Matrix<double, N, 1> eigenvalues;
  for (int i = 0; i < N; ++i) eigenvalues[i] = (i % 3 == 0 ? -1.0 : 1.0) * (1.0 + i);
  Eigen::Matrix<double, N, N> basis;
  Eigen::Matrix<double, N, N> H = with_spectrum<N>(eigenvalues, basis);
  const Eigen::Matrix<double, N, N> expected =
      basis * eigenvalues.cwiseMax(0.0).asDiagonal() * basis.transpose();
  EXPECT_TRUE(project_to_psd(H));
  EXPECT_LT((H - expected).norm(), 1e-12 * expected.norm()) << N;
  // Every positive eigenpair survives: H u = lambda u for each kept direction.
  for (int i = 0; i < N; ++i) {
    if (eigenvalues[i] > 0.0) {
      EXPECT_LT((H * basis.col(i) - eigenvalues[i] * basis.col(i)).norm(), 1e-12 * eigenvalues[i])
          << N << " " << i;
    }
  }
}

TEST(PsdProjection, ClampsNegativeEigenvaluesAndKeepsTheRest) {
  expect_clamped_spectrum<9>();
  expect_clamped_spectrum<12>();
  expect_clamped_spectrum<18>();
}

TEST(PsdProjection, NegativeDefiniteMatrixProjectsToZero) {
  Eigen::Matrix<double, 12, 1> eigenvalues =
      -Eigen::Matrix<double, 12, 1>::LinSpaced(12, 1.0, 12.0);
  Eigen::Matrix<double, 12, 12> basis;
  Matrix12d H = with_spectrum<12>(eigenvalues, basis);
  EXPECT_TRUE(project_to_psd(H));
  EXPECT_LT(H.norm(), 1e-12 * 12.0);
}

/// A translation-invariant Hessian of `vertices` points (the rest of the 12×12 zero):
/// Dᵀ A D with D the differences to the first point and A symmetric and indefinite.
Matrix12d translation_invariant_hessian(int vertices, double seed) {
  const int u = 3 * (vertices - 1);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(u, 3 * vertices);
  for (int k = 1; k < vertices; ++k) {
    d.block<3, 3>(3 * (k - 1), 3 * k) = Eigen::Matrix3d::Identity();
    d.block<3, 3>(3 * (k - 1), 0) = -Eigen::Matrix3d::Identity();
  }
  Eigen::MatrixXd a(u, u);
  for (int i = 0; i < u; ++i)
    for (int j = 0; j < u; ++j)
      a(i, j) = std::sin(seed + 1.3 * i + 0.7 * j) + std::sin(seed + 1.3 * j + 0.7 * i);
  Matrix12d h = Matrix12d::Zero();
  h.topLeftCorner(3 * vertices, 3 * vertices) = d.transpose() * a * d;
  return h;
}

TEST(PsdProjection, TranslationInvariantProjectionAgreesWithTheFullOne) {
  for (int vertices = 2; vertices <= 4; ++vertices) {
    for (double seed : {0.1, 0.8, 2.5}) {
      const Matrix12d h = translation_invariant_hessian(vertices, seed);
      Matrix12d full = h, reduced = h;
      const bool changed = project_to_psd(full);
      EXPECT_EQ(project_translation_invariant_to_psd(reduced, vertices), changed) << vertices;
      EXPECT_LT((reduced - full).norm(), 1e-12 * h.norm()) << vertices << " " << seed;
      EXPECT_EQ(reduced.bottomRightCorner(12 - 3 * vertices, 12 - 3 * vertices).norm(), 0.0);
    }
  }
  // A semi-definite one is left exactly as it was.
  const Matrix12d psd =
      translation_invariant_hessian(3, 0.1).transpose() * translation_invariant_hessian(3, 0.1);
  Matrix12d same = psd;
  EXPECT_FALSE(project_translation_invariant_to_psd(same, 3));
  EXPECT_EQ((same - psd).norm(), 0.0);
}

}  // namespace
}  // namespace modalfold
