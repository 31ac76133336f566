#pragma once
/// The PSD projection of a barrier term's Hessian, b″ ∇s ∇sᵀ + b′ ∇²s, where s is the
/// squared distance of a fixed-type contact constraint: point–point, point–line,
/// point–plane or line–line (contact_constraints.h's stencils and DOF order).
///
/// Each such s is the squared length of r = Σ cᵢ(w) xᵢ minimised over the m closest-point
/// parameters w (m = 0, 1, 2), the coefficients affine in w. With J = ∂r/∂x, Φ = ∂²|r|²/∂x∂w
/// and W = ∂²|r|²/∂w² at the minimiser, ∇s = 2 Jᵀr and ∇²s = 2 JᵀJ − Φ W⁻¹ Φᵀ, so the
/// term's Hessian is U C Uᵀ with U = [Jᵀ Φ] (3 + m columns) and
/// C = diag(4 b″ r rᵀ + 2 b′ I, −b′ W⁻¹). Its projection is then that of a (3 + m)-square
/// matrix in the span of U, instead of a 3(V − 1)-square eigendecomposition of the assembled
/// Hessian: the same matrix, equal to rounding, at a fraction of the cost.

#include "core/contact/potentials/contact_constraints.h"
#include "core/energy/stencil_types.h"

namespace modalfold {

/// Writes the projected Hessian of b(s) (b′ = `db`, b″ = `ddb`) for a constraint whose
/// squared distance is of fixed type (any kind but a mollified edge–edge pair) at `x` (full
/// DOFs), local 12 × 12 with the unused tail zero. Returns false, writing nothing, when the
/// closest-point problem is too close to degenerate (nearly parallel lines, a sliver
/// triangle) for W to be inverted accurately; the caller then projects numerically.
bool projected_barrier_hessian(const ContactConstraint& c, const Eigen::VectorXd& x, double db,
                               double ddb, Matrix12d& hessian);

}  // namespace modalfold
