// Fuzz target: PLY bytes (ASCII or binary little-endian) as read_mesh() reads a .ply file,
// then mesh validation; what parses must write back in both formats and read as the same mesh.
#include "tests/fuzz/mesh_fuzz_support.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  modalfold::fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using modalfold::PlyFormat;
  using modalfold::TriangleMesh;
  const auto round_trip = [](PlyFormat format) {
    return [format](const TriangleMesh& mesh) {
      return modalfold::parse_ply(modalfold::format_ply(mesh, format));
    };
  };
  modalfold::fuzz::check_mesh_reader(
      modalfold::parse_ply(modalfold::fuzz::as_text(data, size)),
      {round_trip(PlyFormat::kAscii), round_trip(PlyFormat::kBinaryLittleEndian)});
  return 0;
}
