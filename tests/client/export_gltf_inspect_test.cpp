// inspect_glb_bytes against hostile .glb files: every malformed JSON member is a refusal
// naming it, never an exception or a wrapped size (inputs the glb_inspect fuzz target found
// or that are its corpus's regressions, tests/fuzz/corpus/glb_inspect/).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "client/export/glb_layout.h"
#include "client/export/gltf_export.h"

namespace modalfold {
namespace {

/// A GLB holding `json` (padded with spaces) and a BIN chunk of `bin_bytes` zero bytes.
std::vector<uint8_t> glb_of(std::string json, size_t bin_bytes) {
  json.resize(glb::padded(json.size()), ' ');
  const size_t bin = glb::padded(bin_bytes);
  std::vector<uint8_t> bytes;
  glb::append_u32(bytes, glb::kMagic);
  glb::append_u32(bytes, glb::kVersion);
  glb::append_u32(bytes, static_cast<uint32_t>(glb::kHeaderBytes + 2 * glb::kChunkHeaderBytes +
                                               json.size() + bin));
  glb::append_u32(bytes, static_cast<uint32_t>(json.size()));
  glb::append_u32(bytes, glb::kChunkTypeJson);
  bytes.insert(bytes.end(), json.begin(), json.end());
  glb::append_u32(bytes, static_cast<uint32_t>(bin));
  glb::append_u32(bytes, glb::kChunkTypeBin);
  bytes.resize(bytes.size() + bin, 0);
  return bytes;
}

constexpr size_t kBinBytes = 12;  // one float VEC3

TEST(GltfInspect, AWellFormedFileIsSummarised) {
  const auto summary = inspect_glb_bytes(glb_of(
      R"({"asset":{"version":"2.0","generator":"test"},"buffers":[{"byteLength":12}],
          "bufferViews":[{"buffer":0,"byteLength":12}],
          "accessors":[{"bufferView":0,"componentType":5126,"type":"VEC3","count":1,"min":[0,0,0],"max":[0,0,0]}],
          "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]})",
      kBinBytes));
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  EXPECT_EQ(summary->generator, "test");
  EXPECT_EQ(summary->vertex_count, 1);
}

TEST(GltfInspect, MembersOfTheWrongJsonTypeAreRefusedNotThrown) {
  const char* documents[] = {
      R"({"asset":"2.0"})",
      R"({"asset":{"version":2}})",
      R"({"asset":{"version":"2.0"},"buffers":5})",
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":"12"}]})",
      R"({"asset":{"version":"2.0"},"bufferViews":[7]})",
      R"({"asset":{"version":"2.0"},"bufferViews":[{"byteLength":1.5e300}]})",
      R"({"asset":{"version":"2.0"},"bufferViews":[{"byteLength":12}],
          "accessors":[{"bufferView":0,"componentType":"float","type":"VEC3"}]})",
      R"({"asset":{"version":"2.0"},"bufferViews":[{"byteLength":12}],
          "accessors":[{"bufferView":0,"componentType":5126,"type":3}]})",
      R"({"asset":{"version":"2.0"},"meshes":[{"primitives":3}]})",
      R"({"asset":{"version":"2.0"},"meshes":{"primitives":[]}})",
      R"({"asset":{"version":"2.0"},"animations":[{"samplers":{"input":0}}]})",
  };
  for (const char* document : documents) {
    Status status;
    ASSERT_NO_THROW(status = inspect_glb_bytes(glb_of(document, kBinBytes)).status()) << document;
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << document;
    EXPECT_FALSE(status.message().empty()) << document;
  }
}

TEST(GltfInspect, SizesWhoseSumOrProductWrapsAroundAreRefused) {
  // 12-byte elements times this count is 2^64 + 8: wrapped, it would fit the 12-byte view.
  const auto accessor = inspect_glb_bytes(glb_of(
      R"({"asset":{"version":"2.0"},"bufferViews":[{"byteLength":12}],
          "accessors":[{"bufferView":0,"componentType":5126,"type":"VEC3","count":1537228672809129302}]})",
      kBinBytes));
  EXPECT_EQ(accessor.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(accessor.status().message().find("accessors[0]"), std::string::npos)
      << accessor.status().message();
  // An offset of 2^64 - 1 plus a length of 1 wraps to 0.
  const auto view = inspect_glb_bytes(glb_of(
      R"({"asset":{"version":"2.0"},"bufferViews":[{"byteOffset":18446744073709551615,"byteLength":1}]})",
      kBinBytes));
  EXPECT_EQ(view.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(view.status().message().find("bufferViews[0]"), std::string::npos)
      << view.status().message();
}

}  // namespace
}  // namespace modalfold
