#pragma once
/// The trust-region step of Newton's method on an indefinite exact Hessian: the minimiser of
/// the quadratic model m(p) = gᵀp + ½ pᵀHp over ‖p‖ ≤ Δ, found (approximately) as the
/// shifted Newton step (H + μI) p = −g with μ ≥ max(0, −λ_min) chosen so that ‖p‖ ≈ Δ
/// (Moré–Sorensen: Newton's method on 1/‖p(μ)‖ − 1/Δ, safeguarded by a bracket on μ, one
/// factorization per trial μ). Where H is indefinite and the shifted step falls short of the
/// boundary (g nearly orthogonal to the eigenvector of λ_min: at or near a saddle), a
/// direction of negative curvature from inverse iteration on the last factor carries the
/// step to the boundary. Unlike a diagonal-shift ladder, μ follows the radius down to
/// −λ_min, so the step leaves a saddle along its negative curvature instead of crawling
/// along the gradient.

#include <Eigen/Core>

#include "core/solve/sparse_cholesky.h"

namespace modalfold {

struct TrustRegionStep {
  Eigen::VectorXd step;             ///< p (empty when no shift up to the limit factored H + μI)
  double shift = 0.0;               ///< μ of the last factorization (0: the exact Hessian's)
  double slope = 0.0;               ///< gᵀp
  double curvature = 0.0;           ///< pᵀHp, with the exact H
  bool indefinite = false;          ///< H itself did not factor
  bool negative_curvature = false;  ///< a direction of negative curvature was added
  int factorizations = 0;

  /// The model's change m(s p) = s gᵀp + ½ s² pᵀHp along a fraction s of the step.
  double predicted(double s = 1.0) const { return s * slope + 0.5 * s * s * curvature; }
};

/// The step for gradient `g` and Hessian `upper` (upper triangle; `cholesky` must have
/// analysed its pattern) within `radius`. `initial_shift` is the first μ tried when H is
/// indefinite (the previous iteration's μ; ≤ 0: ‖g‖/Δ, the shift that makes a
/// gradient-dominated step as long as the radius); `max_shift` bounds μ. Afterwards
/// `cholesky` holds the factorization of H + shift·I.
TrustRegionStep trust_region_step(SparseCholesky& cholesky, const SparseCholesky::Matrix& upper,
                                  const Eigen::VectorXd& g, double radius, double initial_shift,
                                  double max_shift);

/// The model's quality decides the next radius: a poor prediction (ratio of actual to
/// predicted decrease below 1/4) shrinks it to a quarter of the step taken; a good one
/// (above 3/4) on a step that reached the boundary doubles it; otherwise it stays.
double next_trust_radius(double radius, double ratio, double step_norm);

}  // namespace modalfold
