#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "client/export/glb_layout.h"
#include "client/export/gltf_export.h"

namespace modalfold {
namespace {

using Json = nlohmann::json;
StatusOr<std::vector<uint8_t>> read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found("cannot open " + path);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

size_t component_bytes(int component_type) {
  switch (component_type) {
    case glb::kComponentByte:
    case glb::kComponentUnsignedByte:
      return 1;
    case glb::kComponentShort:
    case glb::kComponentUnsignedShort:
      return 2;
    case glb::kComponentUnsignedInt:
    case glb::kComponentFloat:
      return 4;
    default:
      return 0;
  }
}

size_t type_components(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4" || type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

/// `object[key]` as a byte count or index: `fallback` when absent, nullopt when it is there
/// but not a non-negative integer (or `object` is not an object).
std::optional<uint64_t> unsigned_member(const Json& object, const char* key, uint64_t fallback) {
  if (!object.is_object()) return std::nullopt;
  const auto found = object.find(key);
  if (found == object.end()) return fallback;
  if (!found->is_number_unsigned()) return std::nullopt;
  return found->get<uint64_t>();
}

/// `document[key]`: an empty array when absent, nullptr when it is not an array.
const Json* array_member(const Json& document, const char* key, const Json& empty) {
  const auto found = document.find(key);
  if (found == document.end()) return &empty;
  return found->is_array() ? &*found : nullptr;
}

/// `offset + length <= limit`, without the sum overflowing.
bool fits(uint64_t offset, uint64_t length, uint64_t limit) {
  return length <= limit && offset <= limit - length;
}

Status check_buffers(const Json& document, uint64_t bin_length) {
  const Json empty = Json::array();
  const Json* buffers = array_member(document, "buffers", empty);
  const Json* views = array_member(document, "bufferViews", empty);
  const Json* accessors = array_member(document, "accessors", empty);
  if (!buffers || !views || !accessors) {
    return invalid_argument("buffers, bufferViews and accessors must be arrays");
  }
  for (size_t i = 0; i < buffers->size(); ++i) {
    const std::string name = "buffers[" + std::to_string(i) + "]";
    const std::optional<uint64_t> length = unsigned_member((*buffers)[i], "byteLength", 0);
    if (!length) return invalid_argument(name + ".byteLength is not a byte count");
    if (*length > bin_length) return invalid_argument(name + ".byteLength exceeds the BIN chunk");
  }
  std::vector<uint64_t> view_lengths;
  for (size_t i = 0; i < views->size(); ++i) {
    const std::string name = "bufferViews[" + std::to_string(i) + "]";
    const std::optional<uint64_t> offset = unsigned_member((*views)[i], "byteOffset", 0);
    const std::optional<uint64_t> length = unsigned_member((*views)[i], "byteLength", 0);
    if (!offset || !length)
      return invalid_argument(name + " has a byteOffset or byteLength that is not a byte count");
    if (!fits(*offset, *length, bin_length))
      return invalid_argument(name + " ends past the BIN chunk");
    view_lengths.push_back(*length);
  }
  for (size_t i = 0; i < accessors->size(); ++i) {
    const Json& a = (*accessors)[i];
    const std::string name = "accessors[" + std::to_string(i) + "]";
    const std::optional<uint64_t> component = unsigned_member(a, "componentType", 0);
    const auto type = a.find("type");
    const size_t element =
        component && *component <= static_cast<uint64_t>(std::numeric_limits<int>::max()) &&
                type != a.end() && type->is_string()
            ? component_bytes(static_cast<int>(*component)) *
                  type_components(type->get<std::string>())
            : 0;
    if (element == 0) return invalid_argument(name + " has an unknown componentType or type");
    const std::optional<uint64_t> view_index =
        unsigned_member(a, "bufferView", std::numeric_limits<uint64_t>::max());
    if (!view_index || *view_index >= view_lengths.size()) {
      return invalid_argument(name + ".bufferView is out of range");
    }
    const std::optional<uint64_t> offset = unsigned_member(a, "byteOffset", 0);
    const std::optional<uint64_t> count = unsigned_member(a, "count", 0);
    if (!offset || !count)
      return invalid_argument(name + " has a byteOffset or count that is not a count");
    const uint64_t view_length = view_lengths[*view_index];
    if (*count > view_length / element || !fits(*offset, *count * element, view_length)) {
      return invalid_argument(name + " ends past its buffer view");
    }
  }
  return Status::ok_status();
}

/// The accessor an index refers to, or nullptr when the index is missing or out of range.
const Json* find_accessor(const Json& document, const Json& index) {
  if (!index.is_number_unsigned() || !document.contains("accessors")) return nullptr;
  const Json& accessors = document["accessors"];
  const size_t i = index.get<size_t>();
  return accessors.is_array() && i < accessors.size() ? &accessors[i] : nullptr;
}

int accessor_count(const Json& document, const Json& index) {
  const Json* accessor = find_accessor(document, index);
  return accessor ? accessor->value("count", 0) : 0;
}

/// The summary's fields read from the JSON chunk, once its buffers are checked. Throws
/// Json::exception when a member has the wrong JSON type (an array where an object belongs).
Status read_document(const Json& document, uint64_t bin_length, GlbSummary& summary) {
  if (!document.contains("asset") || document["asset"].value("version", "") != "2.0") {
    return invalid_argument("asset.version is not \"2.0\"");
  }
  MODALFOLD_RETURN_IF_ERROR(check_buffers(document, bin_length));
  summary.generator = document["asset"].value("generator", "");

  const Json& meshes = document.value("meshes", Json::array());
  if (!meshes.empty() && !meshes[0].value("primitives", Json::array()).empty()) {
    const Json& primitive = meshes[0]["primitives"][0];
    const Json& attributes = primitive.value("attributes", Json::object());
    const Json& position = attributes.value("POSITION", Json());
    const Json* position_accessor = find_accessor(document, position);
    if (!position_accessor) return invalid_argument("first primitive has no POSITION accessor");
    if (!position_accessor->contains("min") || !position_accessor->contains("max")) {
      return invalid_argument("POSITION accessor lacks min/max");
    }
    summary.vertex_count = position_accessor->value("count", 0);
    summary.index_count = accessor_count(document, primitive.value("indices", Json()));
    summary.morph_target_count = static_cast<int>(primitive.value("targets", Json::array()).size());
  }
  const Json& animations = document.value("animations", Json::array());
  summary.animation_count = static_cast<int>(animations.size());
  if (!animations.empty() && !animations[0].value("samplers", Json::array()).empty()) {
    summary.keyframe_count =
        accessor_count(document, animations[0]["samplers"][0].value("input", Json()));
  }
  return Status::ok_status();
}

}  // namespace

StatusOr<GlbSummary> inspect_glb(const std::string& path) {
  StatusOr<std::vector<uint8_t>> read = read_file_bytes(path);
  if (!read.ok()) return read.status();
  StatusOr<GlbSummary> summary = inspect_glb_bytes(*read);
  if (!summary.ok())
    return Status(summary.status().code(), path + ": " + summary.status().message());
  return summary;
}

StatusOr<GlbSummary> inspect_glb_bytes(const std::vector<uint8_t>& bytes) {
  if (bytes.size() < glb::kHeaderBytes) return invalid_argument("shorter than a GLB header");
  if (glb::read_u32(bytes, 0) != glb::kMagic) return invalid_argument("no glTF magic");
  GlbSummary summary;
  summary.version = glb::read_u32(bytes, 4);
  summary.declared_length = glb::read_u32(bytes, 8);
  summary.file_length = bytes.size();
  if (summary.version != glb::kVersion) {
    return invalid_argument("version is " + std::to_string(summary.version) + ", expected 2");
  }
  if (summary.declared_length != summary.file_length) {
    return invalid_argument("header length " + std::to_string(summary.declared_length) +
                            " differs from the file size " + std::to_string(summary.file_length));
  }
  std::string json_text;
  uint64_t bin_length = 0;
  for (size_t at = glb::kHeaderBytes; at < bytes.size();) {
    if (at + glb::kChunkHeaderBytes > bytes.size())
      return invalid_argument("truncated chunk header");
    const uint32_t length = glb::read_u32(bytes, at);
    const uint32_t type = glb::read_u32(bytes, at + 4);
    const size_t chunk = summary.chunk_lengths.size();
    if (length % glb::kChunkAlignment != 0) {
      return invalid_argument("chunk " + std::to_string(chunk) + " length " +
                              std::to_string(length) + " is not a multiple of 4");
    }
    if (at + glb::kChunkHeaderBytes + length > bytes.size()) {
      return invalid_argument("chunk " + std::to_string(chunk) + " runs past the end of the file");
    }
    if (chunk == 0 && type != glb::kChunkTypeJson)
      return invalid_argument("first chunk is not JSON");
    if (chunk == 0) {
      json_text.assign(
          bytes.begin() + static_cast<std::ptrdiff_t>(at + glb::kChunkHeaderBytes),
          bytes.begin() + static_cast<std::ptrdiff_t>(at + glb::kChunkHeaderBytes + length));
    } else if (chunk == 1 && type == glb::kChunkTypeBin) {
      bin_length = length;
    }
    summary.chunk_lengths.push_back(length);
    at += glb::kChunkHeaderBytes + length;
  }
  if (summary.chunk_lengths.empty()) return invalid_argument("no JSON chunk");

  const Json document = Json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded() || !document.is_object()) {
    return invalid_argument("JSON chunk does not parse");
  }
  try {
    MODALFOLD_RETURN_IF_ERROR(read_document(document, bin_length, summary));
  } catch (const Json::exception& error) {
    return invalid_argument(std::string("JSON chunk: ") + error.what());
  }
  return summary;
}

}  // namespace modalfold
