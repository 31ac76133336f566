#pragma once
/// Accuracy of a coarse case against the reference (finest resolution, precise preset).
///
/// The square grids nest (a coarse cell is an integer number of fine cells and every coarse
/// falling diagonal runs through fine vertices), so the coarse mesh's piecewise-linear
/// interpolant evaluated at the fine vertices reproduces the fine geometry exactly; fields
/// (mode shapes, folded positions) are carried to the reference mesh that way.

#include <Eigen/Core>
#include <vector>

#include "bench/tradeoff/tradeoff_cases.h"

namespace modalfold::bench {

/// Number of non-rigid eigenvalues and mode shapes compared.
inline constexpr int kComparedModes = 10;

/// The square's symmetry group: 4 rotations and 4 reflections.
inline constexpr int kSquareSymmetries = 8;

/// y (3 per vertex of the square grid of `resolution` cells) relabelled by one of the square's
/// symmetries (0 = identity; bit 0 mirrors i, bit 1 mirrors j, bit 2 swaps them): vertex
/// (i, j) of the result is vertex g(i, j) of y.
Eigen::VectorXd relabelled(const Eigen::VectorXd& y, int resolution, int symmetry);

/// Piecewise-linear interpolation from the coarse square grid to the fine one's vertices.
/// Precondition: fine_resolution is a multiple of coarse_resolution.
class GridInterpolation {
 public:
  GridInterpolation(int coarse_resolution, int fine_resolution);
  /// A 3-per-vertex field on the coarse mesh (3 n_coarse) at the fine vertices (3 n_fine).
  Eigen::VectorXd to_fine(const Eigen::VectorXd& coarse) const;

 private:
  struct Sample {
    int vertex[3];
    double weight[3];
  };
  std::vector<Sample> samples_;  ///< one per fine vertex
};

/// Index groups of the reference's non-rigid eigenvalues (0-based among the non-rigid ones)
/// whose neighbours are closer than kDegenerateGap (relative): the symmetric square's
/// degenerate pairs, which the half-turn-symmetric triangulation splits only slightly, so a
/// coarse mode can be any combination within its group.
inline constexpr double kDegenerateGap = 1e-2;
std::vector<std::vector<int>> degenerate_groups(const Eigen::VectorXd& flexible_eigenvalues);

struct ModeAccuracy {
  double max_eigenvalue_error = 0.0;  ///< max over the first kComparedModes of |Δλ| / λ_ref
  double mean_eigenvalue_error = 0.0;
  /// min over those modes of the subspace MAC: cos² of the angle between the interpolated
  /// coarse mode and the span of the reference modes of the same degenerate group (= the
  /// largest MAC against any combination of them; 1 = same shape).
  double min_subspace_mac = 0.0;
  double min_plain_mac = 0.0;  ///< the same with the index-matched reference mode only
};

ModeAccuracy compare_modes(const ModesCase& coarse, int coarse_resolution,
                           const ModesCase& reference, int reference_resolution);

struct FoldAccuracy {
  /// RMS distance of the vertices after the best rigid alignment, over the sheet side,
  /// minimised over the fold's equivalent copies: a mode's sign is arbitrary (the mirror
  /// image z -> -z), and a fold that breaks the square's symmetry can settle into any of its
  /// 8 symmetric copies (the square's rotations and reflections, applied to the material
  /// grid), which the meshes' slightly asymmetric triangulations pick differently. All
  /// are the same physical answer.
  double shape_distance = 0.0;
  double strain_error = 0.0;  ///< |Δ max in-plane strain| / reference's
};

FoldAccuracy compare_folds(const FoldCase& coarse, int coarse_resolution, const FoldCase& reference,
                           int reference_resolution);

}  // namespace modalfold::bench
