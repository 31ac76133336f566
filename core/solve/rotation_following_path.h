#pragma once
/// The Newton step followed through finite rotations. A thin sheet bends almost
/// isometrically, so the step p of a fold is mostly a field of small rotations, and the
/// straight path x + αp stretches every rotated face by ~(α|ω|)²/2, which the membrane's
/// stiffness (bending's × (L/h)²) punishes long before the bend is taken: Newton then crawls.
/// This path reads, per face, the step's displacement gradient G = W + S (W its rotation,
/// S its stretch), maps the face's edges by exp(αW)(I + αS) and puts the vertices where they
/// best fit those edges (a graph-Laplacian least-squares solve per axis, factored once).
/// To first order in α the path is x + αp (so Newton's local convergence is unchanged);
/// beyond it, rotated faces keep their lengths.

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <array>
#include <vector>

namespace modalfold {

class DofMap;
struct TriangleMesh;

class RotationFollowingPath {
 public:
  /// Usable only where each DOF is free or fixed on its own (no identified DOFs, no lattice):
  /// the fit holds each fixed DOF where it is.
  RotationFollowingPath(const TriangleMesh& mesh, const DofMap& dofs);
  bool usable() const { return usable_; }
  /// Positions at parameter `alpha` along the path from `x` (3n) along the full step `p` (3n).
  void positions(const Eigen::VectorXd& x, const Eigen::VectorXd& p, double alpha,
                 Eigen::VectorXd& out) const;

 private:
  using Factor = Eigen::SimplicialLLT<Eigen::SparseMatrix<double>>;
  Eigen::MatrixX3i faces_;
  int vertex_count_ = 0;
  bool usable_ = false;
  /// Per axis: each vertex's unknown index in that axis' fit, or -1 where the DOF is fixed.
  std::array<std::vector<int>, 3> unknown_;
  std::array<Factor, 3> factor_;
};

}  // namespace modalfold
