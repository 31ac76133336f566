#pragma once
/// ArrayChunk (packed little-endian float64 or float32 values, see service.proto) back to
/// doubles: one chunk at a time into a growing array (GetMode), or a whole array sent in one
/// chunk (Step.positions, DesignResult.positions).

#include <vector>

#include "core/common/status.h"
#include "modalfold/v1/service.pb.h"

namespace modalfold {

/// Copies `chunk` into `array`: the first chunk sizes it from `total`, later ones must agree.
/// INTERNAL for a byte count that is not a whole number of values, or a chunk that overruns
/// the array (the server broke the format).
Status place_chunk(const v1::ArrayChunk& chunk, std::vector<double>& array, bool first);

/// Values in one chunk (float32 widened).
std::size_t chunk_value_count(const v1::ArrayChunk& chunk);

/// A whole array in one chunk; an empty chunk gives an empty vector.
StatusOr<std::vector<double>> decode_array(const v1::ArrayChunk& chunk);

}  // namespace modalfold
