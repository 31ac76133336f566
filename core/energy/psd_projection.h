#pragma once
/// Optional projection of an element Hessian to the nearest positive semi-definite matrix
/// (clamping negative eigenvalues to zero). Cheap when it is not needed: an LDLᵀ with no
/// negative pivot proves the matrix PSD and skips the eigendecomposition.

#include "core/energy/stencil_types.h"

namespace modalfold {

/// Projects in place; returns true if the matrix was indefinite and got changed.
bool project_to_psd(Matrix9d& hessian);
bool project_to_psd(Matrix12d& hessian);
bool project_to_psd(Matrix18d& hessian);

/// The same for the Hessian of a function of `vertices` points (2 to 4; the first
/// 3 · vertices rows and columns of `hessian`, the rest zero) that a common translation does
/// not change, such as a distance: its range lies in the 3 (vertices − 1) dimensions
/// orthogonal to the translations, so the projection is done there, on a matrix 3 smaller
/// (the same result up to rounding, the eigendecomposition 2.4× to 8× cheaper).
bool project_translation_invariant_to_psd(Matrix12d& hessian, int vertices);

}  // namespace modalfold
