// Fuzz target: OBJ text as read_mesh() reads a .obj file, then mesh validation; what parses
// must write back to OBJ and read as the same mesh.
#include "tests/fuzz/mesh_fuzz_support.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  modalfold::fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using modalfold::TriangleMesh;
  modalfold::fuzz::check_mesh_reader(
      modalfold::parse_obj(modalfold::fuzz::as_text(data, size)),
      {[](const TriangleMesh& mesh) { return modalfold::parse_obj(modalfold::format_obj(mesh)); }});
  return 0;
}
