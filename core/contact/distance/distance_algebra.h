#pragma once
/// Building blocks of the contact distances (internal to core/contact): the three smooth
/// functions every closest-feature case reduces to, with exact first and second derivatives
/// in "difference" variables (3-vector blocks), and the pull-back of such derivatives to the
/// stencil's vertex DOFs through a constant {−1, 0, 1} block map.
///
///   line:  g(r, e)      = |r|² − (r·e)²/|e|²          squared distance of r from the line R e
///   plane: f(r, e1, e2) = (r·n)²/|n|²,  n = e1 × e2    squared distance of r from span{e1, e2}
///   cross: q(e1, e2)    = |e1 × e2|²                  (the edge–edge mollifier's argument)
///
/// Derivation (own): with c = r·e, w = e·e,
///   ∇_r g = 2r − 2c e/w,  ∇_e g = −2c r/w + 2c² e/w²;
/// with s = r·n, ∇s = [n, e2×r, r×e1], ∇q = [0, 2 e2×n, 2 n×e1],
///   f = s²/q, ∇f = (2s/q)∇s − (s²/q²)∇q,
///   ∇²f = (2/q)∇s∇sᵀ + (2s/q)∇²s − (2s/q²)(∇s∇qᵀ + ∇q∇sᵀ) + (2s²/q³)∇q∇qᵀ − (s²/q²)∇²q,
/// where ∇²s has off-diagonal blocks (r,e1) = −[e2]×, (r,e2) = [e1]×, (e1,e2) = −[r]× and
/// ∇²q has blocks (e1,e1) = −2[e2]×², (e2,e2) = −2[e1]×², (e1,e2) = 2(−[n]× + [e2]×[e1]×).

#include <Eigen/Core>
#include <array>

namespace modalfold::contact_detail {

/// Value, gradient and Hessian of a scalar function of N variables. `order` says how much of
/// it a kernel filled: 0 value, 1 and gradient, 2 and Hessian.
template <int N>
struct Jet {
  double value = 0.0;
  Eigen::Matrix<double, N, 1> gradient;
  Eigen::Matrix<double, N, N> hessian;
};

/// [v]×, the matrix with [v]× a = v × a.
inline Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

/// g(r, e); variables [r e]. Precondition: e ≠ 0.
Jet<6> line_distance_jet(const Eigen::Vector3d& r, const Eigen::Vector3d& e, int order);
/// f(r, e1, e2); variables [r e1 e2]. Precondition: e1 × e2 ≠ 0.
Jet<9> plane_distance_jet(const Eigen::Vector3d& r, const Eigen::Vector3d& e1,
                          const Eigen::Vector3d& e2, int order);
/// q(e1, e2); variables [e1 e2].
Jet<6> cross_squared_norm_jet(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, int order);

/// Block map from V vertices to U difference variables: u_i = Σ_j map[i][j] x_j.
template <int U, int V>
using BlockMap = std::array<std::array<int, V>, U>;

/// Derivatives of F(x) = G(u(x)) from those of G: ∇F = Jᵀ∇G, ∇²F = Jᵀ∇²G J.
template <int U, int V>
Jet<3 * V> pull_back(const Jet<3 * U>& inner, const BlockMap<U, V>& map, int order) {
  Jet<3 * V> outer;
  outer.value = inner.value;
  if (order >= 1) {
    outer.gradient.setZero();
    for (int i = 0; i < U; ++i)
      for (int j = 0; j < V; ++j)
        if (map[i][j] != 0)
          outer.gradient.template segment<3>(3 * j) +=
              map[i][j] * inner.gradient.template segment<3>(3 * i);
  }
  if (order >= 2) {
    outer.hessian.setZero();
    for (int i = 0; i < U; ++i)
      for (int k = 0; k < U; ++k) {
        const Eigen::Matrix3d block = inner.hessian.template block<3, 3>(3 * i, 3 * k);
        for (int j = 0; j < V; ++j) {
          if (map[i][j] == 0) continue;
          for (int l = 0; l < V; ++l) {
            if (map[k][l] == 0) continue;
            outer.hessian.template block<3, 3>(3 * j, 3 * l) += (map[i][j] * map[k][l]) * block;
          }
        }
      }
  }
  return outer;
}

/// Places a jet over a subset of a stencil's vertices (`slots[i]` = stencil index of the
/// sub-stencil's vertex i) into the full stencil's jet, zero elsewhere.
template <int S, int V>
Jet<3 * V> embed(const Jet<3 * S>& sub, const std::array<int, S>& slots, int order) {
  Jet<3 * V> full;
  full.value = sub.value;
  if (order >= 1) {
    full.gradient.setZero();
    for (int i = 0; i < S; ++i)
      full.gradient.template segment<3>(3 * slots[i]) = sub.gradient.template segment<3>(3 * i);
  }
  if (order >= 2) {
    full.hessian.setZero();
    for (int i = 0; i < S; ++i)
      for (int k = 0; k < S; ++k)
        full.hessian.template block<3, 3>(3 * slots[i], 3 * slots[k]) =
            sub.hessian.template block<3, 3>(3 * i, 3 * k);
  }
  return full;
}

}  // namespace modalfold::contact_detail
