#include "core/contact/potentials/projected_barrier_hessian.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace modalfold {
namespace {

/// W = 2 TᵀT (T: ∂r/∂w) is inverted only while det(TᵀT) exceeds this fraction of the product
/// of its diagonal (the squared sine of the angle between the two directions of a line pair
/// or a triangle's edges): below it the numerical projection is the accurate one.
constexpr double kMinDirectionSine2 = 1e-6;

/// r = Σᵢ (c0ᵢ + Σₖ wₖ Dₖᵢ) xᵢ over V vertices with M parameters.
template <int V, int M>
struct ClosestPointForm {
  Eigen::Matrix<double, V, 1> c0;
  Eigen::Matrix<double, V, M> d;
};

template <int V, int M>
bool project_form(const ClosestPointForm<V, M>& form, const Eigen::Matrix<double, 3, V>& p,
                  double db, double ddb, Matrix12d& hessian) {
  constexpr int kColumns = 3 + M;
  Eigen::Vector3d r0 = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, M> t = Eigen::Matrix<double, 3, M>::Zero();
  for (int i = 0; i < V; ++i) {
    r0 += form.c0[i] * p.col(i);
    if constexpr (M > 0) t += p.col(i) * form.d.row(i);
  }
  Eigen::Matrix<double, V, 1> c = form.c0;
  Eigen::Vector3d r = r0;
  Eigen::Matrix<double, M, M> w_inverse;
  if constexpr (M > 0) {
    const Eigen::Matrix<double, M, M> normal = t.transpose() * t;
    double diagonal = 1.0;
    for (int k = 0; k < M; ++k) diagonal *= normal(k, k);
    if (!(normal.determinant() > kMinDirectionSine2 * diagonal)) return false;
    const Eigen::Matrix<double, M, M> normal_inverse = normal.inverse();
    const Eigen::Matrix<double, M, 1> w = -normal_inverse * (t.transpose() * r0);
    c += form.d * w;
    r += t * w;
    w_inverse = 0.5 * normal_inverse;  // W = 2 TᵀT
  }
  // U = [Jᵀ Φ]: J's block i is cᵢ I; Φ's column k, block i, is 2 (cᵢ tₖ + Dₖᵢ r).
  Eigen::Matrix<double, 3 * V, kColumns> u = Eigen::Matrix<double, 3 * V, kColumns>::Zero();
  for (int i = 0; i < V; ++i) {
    u.template block<3, 3>(3 * i, 0) = c[i] * Eigen::Matrix3d::Identity();
    if constexpr (M > 0) u.template block<3, M>(3 * i, 3) = 2.0 * (c[i] * t + r * form.d.row(i));
  }
  Eigen::Matrix<double, kColumns, kColumns> core =
      Eigen::Matrix<double, kColumns, kColumns>::Zero();
  core.template topLeftCorner<3, 3>() =
      4.0 * ddb * (r * r.transpose()) + 2.0 * db * Eigen::Matrix3d::Identity();
  if constexpr (M > 0) core.template bottomRightCorner<M, M>() = -db * w_inverse;
  // Columns of unit length (J's and Φ's scales differ by an edge length): U = Û N with N
  // the column norms, and C becomes N C N. A zero column (r = 0: the pair in contact, where
  // the barrier is infinite) has no closed form.
  const Eigen::Matrix<double, kColumns, 1> norms = u.colwise().norm().transpose();
  if (!(norms.minCoeff() > 0.0)) return false;
  u *= norms.cwiseInverse().asDiagonal();
  core = norms.asDiagonal() * core * norms.asDiagonal();
  // With UᵀU = L Lᵀ, Q = U L⁻ᵀ is orthonormal and the Hessian is Q (Lᵀ C L) Qᵀ.
  const Eigen::LLT<Eigen::Matrix<double, kColumns, kColumns>> gram(u.transpose() * u);
  if (gram.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, kColumns, kColumns> lower = gram.matrixL();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, kColumns, kColumns>> eigen(
      lower.transpose() * core * lower);
  const Eigen::Matrix<double, 3 * V, kColumns> basis =
      u * gram.matrixU().solve(eigen.eigenvectors());
  hessian.setZero();
  hessian.template topLeftCorner<3 * V, 3 * V>() =
      basis * eigen.eigenvalues().cwiseMax(0.0).asDiagonal() * basis.transpose();
  return true;
}

/// The stencil's positions, one column per vertex.
template <int V>
Eigen::Matrix<double, 3, V> stencil(const ContactConstraint& c, const Eigen::VectorXd& x) {
  Eigen::Matrix<double, 3, V> p;
  for (int i = 0; i < V; ++i) p.col(i) = x.segment<3>(3 * c.vertices[static_cast<size_t>(i)]);
  return p;
}

}  // namespace

bool projected_barrier_hessian(const ContactConstraint& c, const Eigen::VectorXd& x, double db,
                               double ddb, Matrix12d& hessian) {
  switch (c.kind) {
    case ContactKind::kVertexVertex: {  // r = p − q
      ClosestPointForm<2, 0> form;
      form.c0 << 1.0, -1.0;
      return project_form(form, stencil<2>(c, x), db, ddb, hessian);
    }
    case ContactKind::kEdgeVertex: {  // r = p − a − u (b − a)
      ClosestPointForm<3, 1> form;
      form.c0 << 1.0, -1.0, 0.0;
      form.d << 0.0, 1.0, -1.0;
      return project_form(form, stencil<3>(c, x), db, ddb, hessian);
    }
    case ContactKind::kFaceVertex: {  // r = p − a − u (b − a) − v (t − a)
      ClosestPointForm<4, 2> form;
      form.c0 << 1.0, -1.0, 0.0, 0.0;
      form.d << 0.0, 0.0, 1.0, 1.0, -1.0, 0.0, 0.0, -1.0;
      return project_form(form, stencil<4>(c, x), db, ddb, hessian);
    }
    case ContactKind::kEdgeEdge: {  // r = a0 + u (a1 − a0) − b0 − v (b1 − b0)
      if (c.mollifier_threshold > 0.0) return false;
      ClosestPointForm<4, 2> form;
      form.c0 << 1.0, 0.0, -1.0, 0.0;
      form.d << -1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, -1.0;
      return project_form(form, stencil<4>(c, x), db, ddb, hessian);
    }
  }
  return false;
}

}  // namespace modalfold
