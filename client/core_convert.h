#pragma once
/// Wire messages → core's types, for the CLI and the tests, which compute on what the server
/// sends: the inverse of server/convert.h for steps and packed arrays. Outside the installed
/// client library, which depends on gRPC and the proto code only.

#include <Eigen/Core>

#include "core/common/status.h"
#include "core/folding/extrapolation.h"
#include "modalfold/v1/service.pb.h"

namespace modalfold {

/// A step; positions decoded when the step carries them (else left empty). INTERNAL for a
/// malformed positions chunk.
StatusOr<StepRecord> to_step_record(const v1::Step& wire);

/// A whole array sent in one chunk (Step.positions, DesignResult.positions).
StatusOr<Eigen::VectorXd> decode_vector(const v1::ArrayChunk& chunk);

}  // namespace modalfold
