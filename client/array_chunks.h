#pragma once
/// ArrayChunk (packed little-endian float64 or float32 values, see service.proto) back to
/// doubles: chunk by chunk into one array (GetMode), or a whole array sent in one chunk
/// (Step.positions, DesignResult.positions).
///
/// A server's word is not trusted for memory: a claimed total above kMaxArrayValues is refused,
/// and an array grows only as far as the values actually received reach, so a server that
/// claims a huge array and sends little costs what it sent.

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "modalfold/v1/service.pb.h"

namespace modalfold {

/// The largest array a client accepts: three values per triangle (a strain-space mode of the
/// shape-operator model) at the server's default face cap (--max-faces 8000000).
inline constexpr std::int64_t kMaxArrayValues = 3 * std::int64_t{8'000'000};

/// One array reassembled from its chunks, in any order.
class ArrayAssembly {
 public:
  /// INTERNAL for a byte count that is not a whole number of values, a total that is negative,
  /// above kMaxArrayValues or unlike the first chunk's, or a chunk that overruns the total
  /// (the server broke the format).
  Status add(const v1::ArrayChunk& chunk);
  /// The whole array; INTERNAL unless every value arrived (`what` names it in the message).
  StatusOr<std::vector<double>> finish(const std::string& what) &&;

 private:
  bool started_ = false;
  std::int64_t total_ = 0;
  std::int64_t received_ = 0;
  std::vector<double> values_;
};

/// Values in one chunk (float32 widened).
std::size_t chunk_value_count(const v1::ArrayChunk& chunk);

/// A whole array in one chunk; an empty chunk gives an empty vector.
StatusOr<std::vector<double>> decode_array(const v1::ArrayChunk& chunk);

}  // namespace modalfold
