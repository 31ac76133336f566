#pragma once
/// Request validation and request → core conversion, one function per RPC that computes.
/// Every field is checked; errors are INVALID_ARGUMENT naming the field path and the value
/// ("count: must be in [1, 108], got 0", "modes[1].mode: 500 out of range (dof_count 108)").
///
/// Solver settings of a call = the scene's, with every non-zero field of the request's
/// `solver` on top (protobuf merge semantics). Mass model = the request's `mass` if set, else
/// the merged settings' mass, else lumped.
/// Extrapolation defaults: no schedule end = max_fold_angle_deg 90 (as RunPlan); steps 0 = the
/// quality preset's; adaptive unless fixed_steps; contact from the scene (scene_contact.h).

#include <string>
#include <string_view>

#include "core/common/status.h"
#include "core/design/design_job.h"
#include "core/folding/extrapolation.h"
#include "core/modes/linear_modes.h"
#include "modalfold/v1/service.pb.h"
#include "scene/run_defaults.h"

namespace modalfold {
class Sheet;
}

namespace modalfold::server {

/// Empty → INVALID_ARGUMENT "<field>: must not be empty".
Status check_id_given(std::string_view field, const std::string& id);
/// page_size in [0, 1000].
Status check_page_size(std::string_view field, int page_size);

/// Modes computed on demand (Extrapolate, StartDesignJob) when the cache does not cover the
/// highest mode index asked for: at least this many.
inline constexpr int kMinOnDemandModes = scene::kDefaultModeCount;

/// How many modes a sheet has to ask for: its free modal DOFs (pins, mirror planes and
/// vertices no face uses fixed) less one, as a Krylov eigensolver cannot return them all.
struct ModeLimit {
  int free_dofs = 0;
  int count = 0;  ///< modes 0 .. count - 1 can be computed
};
ModeLimit mode_limit(const Sheet& sheet);

struct ModesPlan {
  ModeOptions options;  ///< count, mass, tolerance, Krylov size, threads
};
StatusOr<ModesPlan> plan_compute_modes(const v1::ComputeModesRequest& request,
                                       const v1::Scene& scene, const ModeLimit& limit);

struct ModeReadPlan {
  int mode = 0;
  bool strain_space = false;
  MassModel mass = MassModel::kLumped;
  v1::Precision precision = v1::PRECISION_DOUBLE;
  int chunk_values = 65536;
};
StatusOr<ModeReadPlan> plan_get_mode(const v1::GetModeRequest& request, const v1::Scene& scene,
                                     const ModeLimit& limit);

struct ExtrapolationPlan {
  ExtrapolationRequest request;
  ModeOptions mode_options;  ///< used if the cache holds fewer than mode_options.count modes
  int positions_every = 0;
  v1::Precision precision = v1::PRECISION_DOUBLE;
};
StatusOr<ExtrapolationPlan> plan_extrapolation(const v1::ExtrapolateRequest& request,
                                               const v1::Scene& scene, const Sheet& sheet);

struct DesignPlan {
  DesignOptions options;
  ModeOptions mode_options;
};
/// Field paths start with "spec.".
StatusOr<DesignPlan> plan_design(const v1::DesignSpec& spec, const v1::Scene& scene,
                                 const Sheet& sheet);

}  // namespace modalfold::server
