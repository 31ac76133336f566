#pragma once
/// The free lattice of a periodic cell (docs/model.md#boundary-conditions): the two lattice vectors
/// become unknowns of the equilibrium solve, so that a tessellation can contract or shear as it
/// folds.
///
/// State: the lattice is not stored apart from the positions. A partner p of representative
/// r with lattice offset (i, j) sits at x_p = x_r + i a0 + j a1, so the lattice is read from
/// two partner pairs with independent offsets. Increments: rigid rotations of cell and
/// lattice cost nothing, and two vectors always span a plane, so the gauge keeps both vectors
/// in their rest plane and a0 along its rest direction — 3 unknowns q_L:
///   da0 = q_L0 e0,   da1 = q_L1 e0 + q_L2 e1,
/// with (e0, e1) an orthonormal basis of the rest lattice plane, e0 along the rest a0.

#include <Eigen/Core>
#include <array>

namespace modalfold {

/// The two lattice vectors [m].
using LatticeVectors = std::array<Eigen::Vector3d, 2>;

struct FreeLattice {
  static constexpr int kUnknowns = 3;

  /// Two partner pairs (representative, partner) with independent offsets.
  std::array<int, 2> representative = {-1, -1};
  std::array<int, 2> partner = {-1, -1};
  /// [a0 a1] = [d0 d1] · reading with d_k = x_{partner k} − x_{representative k}.
  Eigen::Matrix2d reading = Eigen::Matrix2d::Identity();
  /// Gauge basis of the rest lattice plane: e0 along the rest a0, e1 ⟂ e0.
  std::array<Eigen::Vector3d, 2> basis = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};

  /// The lattice vectors of positions (or of a displacement) x, 3n.
  LatticeVectors read(const Eigen::VectorXd& x) const {
    const Eigen::Vector3d d0 = x.segment<3>(3 * partner[0]) - x.segment<3>(3 * representative[0]);
    const Eigen::Vector3d d1 = x.segment<3>(3 * partner[1]) - x.segment<3>(3 * representative[1]);
    return {reading(0, 0) * d0 + reading(1, 0) * d1, reading(0, 1) * d0 + reading(1, 1) * d1};
  }

  /// Weight of lattice unknown `unknown` (0..2) in component `axis` of lattice vector `k`.
  double weight(int k, int axis, int unknown) const {
    if (k == 0) return unknown == 0 ? basis[0][axis] : 0.0;
    return unknown == 1 ? basis[0][axis] : unknown == 2 ? basis[1][axis] : 0.0;
  }
};

}  // namespace modalfold
