#pragma once
/// Contact of a sheet with its mirror images (docs/model.md#boundary-conditions): a sheet that is
/// one part of a symmetric whole meets its mirror image exactly on the mirror plane, so "not
/// passing through the image" is the half-space constraint "every vertex stays on the sheet's side
/// of the plane" (faces and edges then cannot cross it either: they are convex combinations of
/// their vertices). Each vertex whose plane-normal DOF is free carries the log barrier of
/// barrier.h on its gap g to the plane (signed, positive on the sheet's side), b(g²; d̂²), the
/// same barrier and d̂ as self-contact; vertices held on the plane by the boundary conditions
/// never move off it and carry none. The gap is to the plane, i.e. half the distance to the
/// vertex's own image, so the sheet and its image each keep their own barrier gap.
///
/// Derivatives: g is affine in x (g = σ n·(x_v − p), σ = ±1 the sheet's side), so
/// ∇b = 2 g b′ σ n and ∇²b = (4 g² b″ + 2 b′) n nᵀ, a rank-one 3×3 block per vertex whose
/// PSD projection just clamps the coefficient at 0. CCD is exact: g(t) = g + t σ n·dx_v.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstddef>
#include <vector>

#include "core/solve/upper_hessian_entries.h"

namespace modalfold {

class Sheet;

class MirrorPlaneContact {
 public:
  /// From the sheet's boundary mirror planes (none: an empty term).
  explicit MirrorPlaneContact(const Sheet& sheet);

  bool empty() const { return gaps_.empty(); }

  /// Smallest gap at x over all (vertex, plane) pairs [m]; infinity when empty.
  double min_gap(const Eigen::VectorXd& x) const;
  /// Σ b(g²; ŝ) without κ; +∞ if any gap is <= 0.
  double energy(const Eigen::VectorXd& x, double s_hat) const;
  /// Adds scale · ∇ into `gradient` and scale · ∇² (its upper triangle, extra_potential.h;
  /// PSD-projected with `project`) into `hessian`, full DOF indices.
  void add_derivatives(const Eigen::VectorXd& x, double s_hat, double scale, bool project,
                       Eigen::VectorXd& gradient,
                       std::vector<Eigen::Triplet<double>>& hessian) const;
  /// Adds scale · ∇ alone into `gradient`.
  void add_gradient(const Eigen::VectorXd& x, double s_hat, double scale,
                    Eigen::VectorXd& gradient) const;
  /// At least as many Hessian entries as add_derivatives emits: a 3 × 3 block's upper
  /// triangle per gap.
  std::size_t hessian_entry_bound() const {
    return upper_triangle_entries(kBlockSize) * gaps_.size();
  }
  /// Largest t in [0, 1] such that every gap stays above xi on x + s dx, s in [0, t]
  /// (1 when none reaches xi; 0 if one is at or below xi already).
  double time_of_impact(const Eigen::VectorXd& x, const Eigen::VectorXd& dx, double xi) const;

 private:
  static constexpr std::size_t kBlockSize = 3;  ///< a gap's DOFs: its vertex's

  /// One barrier: the gap of `vertex` to a plane, g = normal · x_v − offset, where `normal`
  /// already points to the sheet's side.
  struct Gap {
    int vertex = -1;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    double offset = 0.0;
    double at(const Eigen::VectorXd& x) const {
      return normal.dot(x.segment<3>(3 * vertex)) - offset;
    }
  };
  std::vector<Gap> gaps_;
};

}  // namespace modalfold
