#pragma once
/// Wire messages → the client library's own types (modes results, extrapolation summaries);
/// client/core_convert.h turns steps and arrays into core's types.

#include "client/client.h"
#include "modalfold/v1/service.pb.h"

namespace modalfold {

/// Degenerate groups unflattened from (sizes, members).
ModesResult to_modes_result(const v1::ModesResult& wire);

ExtrapolationSummary to_extrapolation_summary(const v1::ExtrapolationSummary& wire);

}  // namespace modalfold
