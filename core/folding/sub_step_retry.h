#pragma once
/// The adaptive continuation's sub-step after a failed solve (docs/model.md, "Step control").

#include "core/folding/extrapolation.h"
#include "core/solve/newton.h"

namespace modalfold {

/// The largest sub-step whose solve, run out of iterations, is taken for a snap-through: the
/// snap fraction of `nominal`, or `min_step` where a request sets the smallest step above
/// it (no smaller sub-step is ever tried, so that is the last attempt and the snap is taken
/// there rather than failing the request).
double snap_step_size(double nominal, double min_step, const ExtrapolationRequest& request);

/// Half of `sub_step`; but after a solve that ran out of iterations (a long descent, not a
/// line search that stalled), with snap-through on, snap_step_size at once.
/// Halving one step at a time repeats the same long descent at each size down to there, each
/// to the iteration cap (the 40×40 fold of mode 6 to 90°: 200 of its 2,513 iterations), and
/// the attempt at the snap size is the same either way: it starts from the same accepted
/// state, and either converges or is taken for a snap. Never below `min_step`; the sign is
/// `sub_step`'s.
double retry_sub_step(double sub_step, double nominal, double min_step, SolveStatus failed,
                      const ExtrapolationRequest& request);

}  // namespace modalfold
