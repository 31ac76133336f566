#pragma once
/// The adaptive continuation's sub-step after a failed solve (docs/model.md, "Step control").

#include "core/folding/extrapolation.h"
#include "core/solve/newton.h"

namespace modalfold {

/// Half of `sub_step`; but after a solve that ran out of iterations (a long descent, not a
/// line search that stalled), with snap-through on, the snap fraction of `nominal` at once.
/// Halving one step at a time repeats the same long descent at each size down to there, each
/// to the iteration cap (the 40×40 fold of mode 6 to 90°: 200 of its 2,513 iterations), and
/// the attempt at the snap fraction is the same either way: it starts from the same accepted
/// state, and either converges or is taken for a snap. Never below `min_step`; the sign is
/// `sub_step`'s.
double retry_sub_step(double sub_step, double nominal, double min_step, SolveStatus failed,
                      const ExtrapolationRequest& request);

}  // namespace modalfold
