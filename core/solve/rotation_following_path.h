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
  class Step;

  /// Usable only where each DOF is free or fixed on its own (no identified DOFs, no lattice):
  /// the fit holds each fixed DOF where it is.
  RotationFollowingPath(const TriangleMesh& mesh, const DofMap& dofs);
  bool usable() const { return usable_; }
  /// The path from `x` (3n) along the full step `p` (3n): what depends on x and p only (each
  /// face's rotation and stretch) is computed here, once for all the α a line search tries.
  Step along(const Eigen::VectorXd& x, const Eigen::VectorXd& p) const;
  /// Positions at parameter `alpha` along the path from `x` along `p` (a one-off along()).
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

/// One step's path: per face, the unit axis and rate of its rotation W, its stretch S and its
/// edges at x. Holds copies of x and p and refers to its path (which must outlive it).
class RotationFollowingPath::Step {
 public:
  /// Positions at parameter `alpha`: bit-identical to a one-off positions(x, p, alpha, ·).
  void positions(double alpha, Eigen::VectorXd& out) const;

 private:
  friend class RotationFollowingPath;
  struct FaceMotion {
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();  ///< of W's rotation vector ω (unit)
    double rate = 0.0;                               ///< |ω|: the angle turned per unit α
    Eigen::Matrix3d stretch;                         ///< S, G's symmetric part
    std::array<Eigen::Vector3d, 3> edges;            ///< the face's edges at x (kEdges' order)
  };
  Step(const RotationFollowingPath& path, const Eigen::VectorXd& x, const Eigen::VectorXd& p);

  const RotationFollowingPath* path_;
  Eigen::VectorXd x_, p_;
  std::vector<FaceMotion> faces_;
};

}  // namespace modalfold
