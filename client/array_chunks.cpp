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

Status place_chunk(const v1::ArrayChunk& chunk, std::vector<double>& array, bool first) {
  if (first) {
    if (chunk.total() < 0) return internal_error("array chunk: negative total");
    array.assign(static_cast<std::size_t>(chunk.total()), 0.0);
  } else if (static_cast<std::size_t>(chunk.total()) != array.size()) {
    return internal_error("array chunks disagree on the total size");
  }
  StatusOr<std::vector<double>> values = decode_values(chunk);
  if (!values.ok()) return values.status();
  if (chunk.offset() < 0 ||
      static_cast<std::size_t>(chunk.offset()) + values->size() > array.size()) {
    return internal_error("array chunk at offset " + std::to_string(chunk.offset()) +
                          " overruns the array of " + std::to_string(array.size()) + " values");
  }
  std::copy(values->begin(), values->end(), array.begin() + chunk.offset());
  return Status::ok_status();
}

StatusOr<std::vector<double>> decode_array(const v1::ArrayChunk& chunk) {
  std::vector<double> values;
  MODALFOLD_RETURN_IF_ERROR(place_chunk(chunk, values, /*first=*/true));
  if (chunk_value_count(chunk) != values.size()) {
    return internal_error("array chunk holds " + std::to_string(chunk_value_count(chunk)) + " of " +
                          std::to_string(values.size()) + " values");
  }
  return values;
}

}  // namespace modalfold
