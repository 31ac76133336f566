#pragma once
/// Analytic reference for the linear modes: the simply supported rectangular Kirchhoff plate
/// (Leissa, "Vibration of Plates", NASA SP-160, 1969, §4.1), exact for any Poisson ratio:
///
///   λ_mn = ω_mn² = D π⁴ (m²/a² + n²/b²)² / (ρ h),   D = Y h³ / (12 (1 − ν²)),
///   w_mn(x, y) = sin(m π x / a) sin(n π y / b),      m, n = 1, 2, ...
///
/// Simple support on the sheet: every boundary vertex is pinned (w = 0 along the edges; the
/// edges rotate freely, and neither bending energy puts a term on a boundary edge, so no
/// moment acts across them). At the flat rest state in-plane and out-of-plane motion decouple
/// and the thin sheet's in-plane modes are ~(a/h)² times stiffer, so the lowest modes are the
/// plate's transverse ones whether the pins hold all DOFs or only z (same eigenvalues; see
/// tests/modes/plate_theory_test.cpp). All DOFs are held: z-only pins leave the 3 in-plane
/// rigid motions as a triple zero eigenvalue, and shift-invert Lanczos can miss a copy of a
/// multiple eigenvalue (the hinge model at 80x80 returned 2 of the 3).
/// Core types only (the plate-theory test in tests/modes shares this unit with the bench).

#include <Eigen/Core>
#include <vector>

#include "core/material/material.h"
#include "core/mesh/triangle_mesh.h"
#include "core/model/sheet_spec.h"

namespace modalfold::bench {

/// One analytic mode: half-waves m along x, n along y, eigenvalue ω² [s⁻²].
struct PlateMode {
  int m = 1;
  int n = 1;
  double eigenvalue = 0.0;
};

/// The `count` smallest eigenvalues of the simply supported a × b plate, ascending (ties by m).
std::vector<PlateMode> simply_supported_plate_modes(double a, double b,
                                                    const IsotropicMaterial& material, int count);

/// Pins holding every DOF of the vertices on the mesh's boundary loops.
BoundaryConditions simple_support(const TriangleMesh& mesh);

/// w_mn at the vertices of a plate spanning [x0, x0 + a] × [y0, y0 + b] (the mesh's bounding
/// box), as a 3n field with only z entries non-zero, Euclidean norm 1.
Eigen::VectorXd plate_mode_shape(const TriangleMesh& mesh, const PlateMode& mode);

/// Discrete against analytic, index by index over the first `plate.size()` flexible modes.
struct PlateComparison {
  Eigen::VectorXd relative_error;  ///< (λ_h − λ) / λ per mode (signed: > 0 stiffer)
  /// cos² of the angle between the discrete mode and the span of the analytic shapes of its
  /// analytic degenerate group ((m, n) and (n, m) on a square), sampled at the vertices.
  Eigen::VectorXd subspace_mac;
  /// Per analytic degenerate group of two or more: the discrete group's relative spread
  /// (max − min) / mean, i.e. how far the mesh splits the degeneracy.
  std::vector<double> pair_splitting;
  double max_abs_error() const;
  double min_mac() const;
  double max_splitting() const;
};

/// `eigenvalues` ascending with `rigid_count` rigid ones first; `vectors` 3n by at least
/// rigid_count + plate.size() columns. Precondition: enough flexible modes.
PlateComparison compare_with_plate(const TriangleMesh& mesh, const Eigen::VectorXd& eigenvalues,
                                   const Eigen::MatrixXd& vectors, int rigid_count,
                                   const std::vector<PlateMode>& plate);

/// The square cantilever plate (one edge clamped, three free, ν = 0.3): its first five
/// frequency parameters ω a² √(ρ h / D), ascending (Leissa, NASA SP-160, 1969, the square
/// cantilever; Code_Aster's benchmark SDLS01 uses the same figures). No closed form exists:
/// these are converged series solutions, given to 4 digits.
std::vector<double> square_cantilever_frequency_parameters();
/// The Poisson ratio those figures hold for.
inline constexpr double kCantileverPoissonRatio = 0.3;

/// ω a² √(ρ h / D) of an eigenvalue ω² [s⁻²] of an a × a plate of `material`.
double frequency_parameter(double eigenvalue, double side, const IsotropicMaterial& material);

/// The vertices on the mesh's edge x = min x (up to round-off), as a clamped edge.
BoundaryConditions clamped_left_edge(const TriangleMesh& mesh);

/// Index groups of equal analytic eigenvalues (relative gap below 1e-12).
std::vector<std::vector<int>> plate_degenerate_groups(const std::vector<PlateMode>& plate);

}  // namespace modalfold::bench
