#pragma once
/// The per-step figures every extrapolation method reports, computed in one place.

#include <Eigen/Core>

#include "core/folding/extrapolation.h"

namespace modalfold {

class Sheet;

/// Fills energy, strain, displacement, fold angle, lattice and (if asked) centred positions of
/// `record` for state x with the given rest strains.
void fill_step_metrics(const Sheet& sheet, const Eigen::VectorXd& x,
                       const Eigen::VectorXd& rest_strains, bool keep_positions,
                       StepRecord& record);

/// The largest |hinge angle| of state x [deg], as StepRecord::max_fold_angle_deg.
double max_fold_angle_deg(const Sheet& sheet, const Eigen::VectorXd& x);

/// x with its centroid moved to the origin.
Eigen::VectorXd centred(const Eigen::VectorXd& x);

}  // namespace modalfold
