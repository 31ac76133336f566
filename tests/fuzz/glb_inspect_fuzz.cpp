// Fuzz target: a .glb as the client's glTF inspection reads it back (inspect_glb_bytes:
// header, chunks, the JSON chunk and its accessors, views and buffers).
#include <vector>

#include "client/export/gltf_export.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> bytes(data, data + size);
  auto summary = modalfold::inspect_glb_bytes(bytes);
  if (!summary.ok()) {
    modalfold::fuzz::require(!summary.status().message().empty(), "a refusal names what is wrong");
    return 0;
  }
  modalfold::fuzz::require(summary->file_length == size, "the summary measures the bytes given");
  return 0;
}
