// Fuzz target: what the client decodes from a server's replies (wire_convert.h,
// array_chunks.h, core_convert.h): a modes result, an extrapolation step with its positions, a
// design job's result positions, and a GetMode stream of ArrayChunks reassembled as
// Client::get_mode does.
//
// Input: byte 0 picks the reply (mod 4); for a GetMode stream the rest is a sequence of
// chunks, each a 2-byte little-endian length and that many bytes of ArrayChunk.
#include <utility>
#include <vector>

#include "client/array_chunks.h"
#include "client/core_convert.h"
#include "client/wire_convert.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

namespace v1 = modalfold::v1;

template <typename Message>
bool parse(const std::uint8_t* data, std::size_t size, Message& message) {
  return message.ParseFromArray(data, static_cast<int>(size));
}

void modes_result(const std::uint8_t* data, std::size_t size) {
  v1::ModesResult wire;
  if (!parse(data, size, wire)) return;
  const modalfold::ModesResult result = modalfold::to_modes_result(wire);
  std::size_t members = 0;
  for (const auto& group : result.degenerate_groups) members += group.size();
  modalfold::fuzz::require(
      members <= static_cast<std::size_t>(wire.degenerate_group_members_size()),
      "groups hold only members sent");
}

void step(const std::uint8_t* data, std::size_t size) {
  v1::Step wire;
  if (!parse(data, size, wire)) return;
  auto record = modalfold::to_step_record(wire);
  if (record.ok() && wire.has_positions()) {
    modalfold::fuzz::require(record->positions.size() == wire.positions().total(),
                             "positions as many as the chunk's total");
  }
}

void design_result(const std::uint8_t* data, std::size_t size) {
  v1::Job job;
  if (!parse(data, size, job)) return;
  (void)modalfold::decode_array(job.result().positions());
}

/// Client::get_mode's loop: each chunk added to one assembly, which trusts no claimed size.
void mode_stream(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kLengthBytes = 2;
  modalfold::ArrayAssembly array;
  modalfold::Status assembly;
  for (std::size_t at = 0; at + kLengthBytes <= size && assembly.ok();) {
    const std::size_t length =
        std::min<std::size_t>(data[at] | (data[at + 1] << 8), size - at - kLengthBytes);
    v1::ArrayChunk chunk;
    const bool parsed = parse(data + at + kLengthBytes, length, chunk);
    at += kLengthBytes + length;
    if (!parsed) continue;
    assembly = array.add(chunk);
  }
  if (assembly.ok()) (void)std::move(array).finish("mode");
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  modalfold::fuzz::quiet_protobuf_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  constexpr int kReplies = 4;
  switch (data[0] % kReplies) {
    case 0:
      modes_result(data + 1, size - 1);
      break;
    case 1:
      step(data + 1, size - 1);
      break;
    case 2:
      design_result(data + 1, size - 1);
      break;
    default:
      mode_stream(data + 1, size - 1);
      break;
  }
  return 0;
}
