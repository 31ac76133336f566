#include "core/solve/trust_region.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace modalfold {
namespace {

/// A step within this fraction of the radius counts as on the boundary: the radius is a
/// heuristic, and each closer approach costs another factorization.
constexpr double kBoundaryTolerance = 0.2;
/// Factorizations one step may spend homing in on the radius; Newton on the secular
/// equation from a warm μ needs two or three, the rest is the bracket's safeguard.
constexpr int kMaxShiftTrials = 8;
/// While no shift has factored yet, μ grows by this factor per failure.
constexpr double kShiftGrowth = 10.0;
/// Safeguarded μ inside the bracket (lo, hi): at least this far from lo, so that repeated
/// failures near −λ_min still make progress (Moré–Sorensen's choice).
constexpr double kBracketFloor = 0.01;
/// Inverse-iteration sweeps for the negative-curvature direction on the shifted factor: μ
/// sits just above −λ_min, so the direction dominates after a few sweeps, and the step only
/// needs a direction of negative curvature, not the eigenvector.
constexpr int kCurvatureSweeps = 6;
/// The ratio test of the radius.
constexpr double kPoorRatio = 0.25;
constexpr double kGoodRatio = 0.75;
constexpr double kShrinkFactor = 0.25;
constexpr double kGrowFactor = 2.0;

double safeguarded(double lo, double hi) {
  return std::max(std::sqrt(lo * hi), lo + kBracketFloor * (hi - lo));
}

/// A unit direction of least curvature of the factored H + μI by inverse iteration from a
/// fixed vector (deterministic).
Eigen::VectorXd least_curvature_direction(const SparseCholesky& cholesky, Eigen::Index n) {
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = std::sin(1.0 + 12.9898 * static_cast<double>(i));
  v.normalize();
  for (int k = 0; k < kCurvatureSweeps; ++k) {
    v = cholesky.solve(v);
    v.normalize();
  }
  return v;
}

}  // namespace

TrustRegionStep trust_region_step(SparseCholesky& cholesky, const SparseCholesky::Matrix& upper,
                                  const Eigen::VectorXd& g, double radius, double initial_shift,
                                  double max_shift) {
  TrustRegionStep out;
  const auto H = upper.selfadjointView<Eigen::Upper>();
  double lo = 0.0;  // H + lo·I is known indefinite (lo > 0) or lo is 0
  double hi = std::numeric_limits<double>::infinity();  // H + hi·I factors and its step is short
  double mu = 0.0;
  double factored_mu = -1.0;  // μ of the factorization cholesky holds, −1: none
  double best_mu = -1.0;      // μ of `out.step`
  for (int trial = 0;; ++trial) {
    ++out.factorizations;
    if (!cholesky.factorize(upper, mu)) {
      factored_mu = -1.0;
      if (mu == 0.0) out.indefinite = true;
      lo = std::max(lo, mu);
      if (std::isfinite(hi)) {
        if (trial + 1 >= kMaxShiftTrials) break;
        mu = safeguarded(lo, hi);
      } else {
        mu = mu == 0.0 ? (initial_shift > 0.0 ? initial_shift : g.norm() / radius)
                       : mu * kShiftGrowth;
        if (!(mu <= max_shift)) break;
      }
      continue;
    }
    factored_mu = mu;
    out.step = -cholesky.solve(g);
    best_mu = mu;
    const double norm = out.step.norm();
    const bool inside = norm <= (1.0 + kBoundaryTolerance) * radius;
    if (inside && (mu == 0.0 || norm >= (1.0 - kBoundaryTolerance) * radius)) break;
    if (trial + 1 >= kMaxShiftTrials) break;
    if (norm > radius) {
      lo = mu;
    } else {
      hi = mu;
    }
    // Newton on 1/‖p(μ)‖ = 1/Δ: d‖p‖/dμ = −pᵀ(H + μI)⁻¹p / ‖p‖.
    const double q2 = out.step.dot(cholesky.solve(out.step));
    double next =
        norm > 0.0 && q2 > 0.0 ? mu + (norm * norm / q2) * (norm - radius) / radius : -1.0;
    if (!(next > lo && next < hi))
      next = std::isfinite(hi) ? safeguarded(lo, hi) : mu * kShiftGrowth;
    mu = next;
  }
  if (best_mu < 0.0) return out;  // nothing factored up to max_shift
  if (factored_mu != best_mu) {
    ++out.factorizations;
    cholesky.factorize(upper, best_mu);
  }
  out.shift = best_mu;
  Eigen::VectorXd& p = out.step;
  const double norm = p.norm();
  if (norm > (1.0 + kBoundaryTolerance) * radius) {
    p *= radius / norm;
  } else if (out.indefinite && norm < (1.0 - kBoundaryTolerance) * radius) {
    // Short of the boundary on an indefinite H: g has little weight on the eigenvector of
    // λ_min. Follow it to the boundary, on the side where the model falls: with
    // (H + μI)p = −g, m(p + τz) = m(p) − τμ zᵀp + ½τ² zᵀ(H + μI)z − ½τ²μ.
    const Eigen::VectorXd z = least_curvature_direction(cholesky, p.size());
    const double curvature = z.dot(H * z);
    if (curvature < 0.0) {
      const double zp = z.dot(p);
      const double root = std::sqrt(zp * zp + radius * radius - norm * norm);
      p += (zp >= 0.0 ? -zp + root : -zp - root) * z;
      out.negative_curvature = true;
    }
  }
  out.slope = g.dot(p);
  out.curvature = p.dot(H * p);
  return out;
}

double next_trust_radius(double radius, double ratio, double step_norm) {
  if (!(ratio >= kPoorRatio)) return kShrinkFactor * step_norm;
  if (ratio > kGoodRatio && step_norm >= (1.0 - kBoundaryTolerance) * radius)
    return kGrowFactor * radius;
  return radius;
}

}  // namespace modalfold
