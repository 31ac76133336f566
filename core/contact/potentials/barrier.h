#pragma once
/// The smooth log barrier of incremental potential contact (Li et al. 2020, Eq. 6), written
/// on squared distances so that no square root enters the derivatives:
///
///   b(s; ŝ) = −(s − ŝ)² ln(s / ŝ)   for 0 < s < ŝ,   0 for s >= ŝ,      s = d², ŝ = d̂²,
///
/// C² at s = ŝ (b, b′ and b″ all vanish there) and +∞ as s → 0. Units: b in m⁴; the contact
/// energy is κ Σ b with the barrier stiffness κ in J/m⁴.
///
/// Activation distance d̂: by default kActivationFraction = 0.1 of the mean edge length h
/// (lowered below the sheet's clearance at rest on meshes whose elements are closer than
/// that: default_activation_distance(const Sheet&) in contact_potential.h).
/// Why 0.1: d̂ must stay well below the smallest distance between non-adjacent primitives of
/// an unfolded mesh (≈ h/√2 for a vertex and the far triangle of a neighbouring quad, more on
/// regular meshes), so that no pair is active on a flat or gently bent sheet and a hinge can
/// fold to within ~8° of flat (sin⁻¹ of d̂ over a triangle height) before its own flaps
/// touch; and it is the visible gap a flat fold keeps, 10% of an edge, below what a rendering
/// shows. Much smaller d̂ makes the barrier stiffer (worse conditioned Newton steps, shorter
/// CCD steps); much larger would act across folds that do not touch.
///
/// Barrier stiffness κ (own rule, after IPC's Sec. 4.3): the IPC paper picks the κ that best
/// balances the elastic gradient against the barrier gradient, κ = −∇E·∇B / |∇B|² (least
/// squares on ∇E + κ∇B = 0), clamped to [κ_min, κ_max]: initial_barrier_stiffness(). The
/// static solver's ExtraPotential interface does not hand the elastic gradient to the
/// contact term, so the contact potential starts from the lower clamp, defined from the
/// sheet's characteristic force F (Sheet::force_scale, bending stiffness / h): κ_min is the κ
/// at which a single pair pressed together by F comes to rest at d = kTargetGapFraction d̂,
///   κ_min = F / (2 d |b′(d²)|),  d = d̂ / 2,
/// so contact forces of the sheet's own scale are carried at half the activation distance,
/// and κ_max = kMaxStiffnessGrowth κ_min. Update (IPC's rule): when the smallest distance is
/// below kStiffnessGrowthGap d̂ and still shrinking from one update to the next, the barrier
/// is losing against the load and κ doubles (up to κ_max); κ never decreases.

#include <Eigen/Core>

namespace modalfold {

inline constexpr double kActivationFraction = 0.1;
inline constexpr double kTargetGapFraction = 0.5;
inline constexpr double kStiffnessGrowthGap = 1e-2;
inline constexpr double kMaxStiffnessGrowth = 100.0;

/// b(s; ŝ), db/ds and d²b/ds² (s = d², ŝ = d̂²). Precondition: s > 0 (they are +∞/−∞ at 0).
double barrier(double s, double s_hat);
double barrier_first_derivative(double s, double s_hat);
double barrier_second_derivative(double s, double s_hat);

/// d̂ from the mesh: kActivationFraction · mean edge length [m].
double default_activation_distance(double mean_edge_length);

/// κ_min for a characteristic force [N] and activation distance d̂ [m] (rule above) [J/m⁴].
double characteristic_barrier_stiffness(double force_scale, double activation_distance);

/// IPC's initial κ: argmin_κ |∇E + κ ∇B| clamped to [kappa_min, kappa_max]; kappa_min when
/// ∇B = 0. Both gradients over the same DOFs.
double initial_barrier_stiffness(const Eigen::VectorXd& elastic_gradient,
                                 const Eigen::VectorXd& barrier_gradient, double kappa_min,
                                 double kappa_max);

/// IPC's update: 2κ (at most kappa_max) when both distances are below
/// kStiffnessGrowthGap · d̂ and the new one is smaller; κ otherwise.
double update_barrier_stiffness(double kappa, double kappa_max, double previous_min_distance,
                                double min_distance, double activation_distance);

}  // namespace modalfold
