#include "client/array_chunks.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <string>

namespace modalfold {
namespace {

std::size_t value_width(const v1::ArrayChunk& chunk) {
  return chunk.precision() == v1::PRECISION_FLOAT ? sizeof(float) : sizeof(double);
}

/// Little-endian float64/float32 bytes → doubles.
StatusOr<std::vector<double>> decode_values(const v1::ArrayChunk& chunk) {
  static_assert(std::endian::native == std::endian::little, "the wire format is little-endian");
  const std::size_t width = value_width(chunk);
  const std::string& bytes = chunk.values();
  if (bytes.size() % width != 0) {
    return internal_error("array chunk at offset " + std::to_string(chunk.offset()) + ": " +
                          std::to_string(bytes.size()) + " bytes is not a whole number of values");
  }
  std::vector<double> values(bytes.size() / width);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (width == sizeof(float)) {
      float value;
      std::memcpy(&value, bytes.data() + i * width, width);
      values[i] = value;
    } else {
      std::memcpy(&values[i], bytes.data() + i * width, width);
    }
  }
  return values;
}

}  // namespace

std::size_t chunk_value_count(const v1::ArrayChunk& chunk) {
  return chunk.values().size() / value_width(chunk);
}

Status ArrayAssembly::add(const v1::ArrayChunk& chunk) {
  if (!started_) {
    if (chunk.total() < 0) return internal_error("array chunk: negative total");
    if (chunk.total() > kMaxArrayValues) {
      return internal_error("array chunk claims " + std::to_string(chunk.total()) +
                            " values, more than a client accepts (" +
                            std::to_string(kMaxArrayValues) + ")");
    }
    started_ = true;
    total_ = chunk.total();
  } else if (chunk.total() != total_) {
    return internal_error("array chunks disagree on the total size");
  }
  StatusOr<std::vector<double>> values = decode_values(chunk);
  if (!values.ok()) return values.status();
  const auto count = static_cast<std::int64_t>(values->size());
  if (chunk.offset() < 0 || chunk.offset() > total_ - count) {
    return internal_error("array chunk at offset " + std::to_string(chunk.offset()) +
                          " overruns the array of " + std::to_string(total_) + " values");
  }
  const auto end = static_cast<std::size_t>(chunk.offset() + count);
  if (values_.size() < end) values_.resize(end, 0.0);
  std::copy(values->begin(), values->end(), values_.begin() + chunk.offset());
  received_ += count;
  return Status::ok_status();
}

StatusOr<std::vector<double>> ArrayAssembly::finish(const std::string& what) && {
  if (received_ != total_) {
    return internal_error(what + ": received " + std::to_string(received_) + " of " +
                          std::to_string(total_) + " values");
  }
  values_.resize(static_cast<std::size_t>(total_), 0.0);
  return std::move(values_);
}

StatusOr<std::vector<double>> decode_array(const v1::ArrayChunk& chunk) {
  ArrayAssembly assembly;
  MODALFOLD_RETURN_IF_ERROR(assembly.add(chunk));
  return std::move(assembly).finish("array chunk");
}

}  // namespace modalfold
