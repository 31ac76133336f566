#pragma once
/// Checks a design request before any solve; INVALID_ARGUMENT naming the field and value.

#include <string_view>

#include "core/common/status.h"
#include "core/design/design_job.h"

namespace modalfold {

class Sheet;
struct LinearModes;

/// The request's own rules, which need no computed modes: at least one objective; each
/// weight finite and > 0; a sphere's radius > 0 and centre finite; a box's min below its max
/// on every axis; a target mesh of 3n finite numbers and a tolerance >= 0; objective lengths
/// and points within a factor kObjectiveScaleRange of the sheet's size; margins in [0, 1);
/// at least one mode, none negative or repeated; a sheet with a hinge; initial coefficients
/// (one per mode) and rigid parameters (6, with rigid_parameters on) finite; max_iterations
/// >= 1; tolerances finite and >= 0. Field paths follow the wire's DesignSpec after `prefix`
/// (`objective.sphere.radius`, `modes[1]`): the service checks a spec with it before its job
/// starts ("spec."), and the job checks it again.
Status validate_design_request(const Sheet& sheet, const DesignOptions& options,
                               std::string_view prefix = {});

/// validate_design_request, then the rules that need the computed modes: modes computed for
/// this sheet, indices in range and not rigid, the initial fold below a full turn per hinge.
Status validate_design_options(const Sheet& sheet, const LinearModes& modes,
                               const DesignOptions& options);

}  // namespace modalfold
