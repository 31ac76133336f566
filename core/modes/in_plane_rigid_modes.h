#pragma once
/// The in-plane block of a flat sheet without its eigen solve (docs/model.md#linear-modes):
/// its rigid motions built directly, and one Cholesky factorization that proves its flexible
/// modes lie above the wanted ones. On a thin sheet membrane modes are (L / h)² stiffer than
/// bending ones, and Lanczos on that block (the larger factor, two DOFs a vertex) would only
/// find the three rigid motions again.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/modes/linear_mode_steps.h"

namespace modalfold {

class DofMap;
class Sheet;

/// Rigid motions of the reference state on the reduced DOFs (columns: 3 translations,
/// 3 infinitesimal rotations about the centroid).
Eigen::MatrixXd rigid_basis(const Sheet& sheet, const DofMap& dofs);

/// The in-plane block's rigid modes, the two in-plane translations and the rotation about
/// the normal, in the block's numbering: M-orthonormal and Rayleigh-Ritz rotated, the values
/// their Ritz values (zero to round-off). Only where those three are the block's whole rigid
/// set and no constraint touches them: one connected component, no identified DOF, every
/// in-plane DOF of a vertex some face uses free. nullopt otherwise (pins, mirror planes,
/// periodicity, several pieces: the block is then solved).
std::optional<BlockModes> in_plane_rigid_modes(const Sheet& sheet, const ModeBlock& block);

/// True when every flexible eigenvalue of the block exceeds `sigma`: K − σM + W factors as
/// positive definite, with W ⪰ 0 of rank 3 penalising the rigid modes' motion of points
/// spread over the sheet. By Weyl's inequality for a rank-3 positive perturbation, the
/// smallest eigenvalue of K + W (above σ) is at most the block's fourth, its first flexible
/// one. False when the factorization fails, which proves nothing either way (the caller then
/// solves the block). `rigid`: in_plane_rigid_modes' vectors. `vertex_order`: vertices in a
/// fill-reducing order (the out-of-plane block's factorization's: the in-plane stencil is
/// part of the bending one), expanded to their in-plane DOFs instead of ordering this
/// block's larger graph again; METIS orders it when empty or when it misses a vertex.
bool flexible_modes_lie_above(const Sheet& sheet, const ModeBlock& block,
                              const Eigen::MatrixXd& rigid, double sigma, int threads,
                              const std::vector<int>& vertex_order = {});

}  // namespace modalfold
