// Fuzz target: a scene file's proto3 JSON as the CLI and the daemon take it: parse, validate
// and convert to core (scene/), build the Sheet, check contact against it. What parses must
// print back to JSON that parses.
//
// A mesh.path is pointed at a small OBJ of this target's own, so that conversion reads a real
// file but the input cannot make the fuzzer read the machine's files.
#include <fstream>

#include "core/mesh/mesh_generators.h"
#include "core/mesh/mesh_io.h"
#include "core/model/sheet.h"
#include "scene/scene_contact.h"
#include "scene/scene_convert.h"
#include "scene/scene_json.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

/// Larger meshes are refused by conversion (as the daemon's --max-vertices does; the check
/// comes before any mesh is made), so that one input builds its Sheet and checks contact in
/// about a millisecond under ASan: a 9×9-vertex grid. Building a larger sheet runs the same
/// code longer (the seeds' 20×20 examples took 0.9 CPU-s each), and every configuration of
/// the examples has a coarse seed (`*_coarse.json`, 6×6 cells) that is built.
constexpr int kMaxVertices = 100;

std::string& mesh_file() {
  static std::string path;
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  modalfold::fuzz::quiet_logs();
  modalfold::fuzz::quiet_protobuf_logs();
  const std::filesystem::path dir = modalfold::fuzz::scratch_dir("scene");
  mesh_file() = (dir / "sheet.obj").string();
  auto mesh = modalfold::rectangle_sheet(0.1, 0.1, 4, 4, modalfold::TriangulationPattern::kUniform);
  modalfold::fuzz::require(mesh.ok() && modalfold::write_obj(*mesh, mesh_file()).ok(),
                           "scratch mesh written");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace scene = modalfold::scene;
  auto parsed = scene::parse_scene_json(std::string(modalfold::fuzz::as_text(data, size)));
  if (!parsed.ok()) return 0;
  modalfold::fuzz::require(scene::parse_scene_json(scene::to_scene_json(*parsed)).ok(),
                           "a parsed scene prints back to JSON that parses");
  if (parsed->mesh().has_path()) parsed->mutable_mesh()->set_path(mesh_file());
  scene::ConvertOptions options;
  options.max_vertices = kMaxVertices;
  auto converted = scene::to_sheet_spec(*parsed, "", options);
  if (!converted.ok()) return 0;
  auto sheet = modalfold::Sheet::create(std::move(converted->spec));
  if (!sheet.ok()) return 0;
  (void)scene::check_activation_distance(parsed->contact(), *sheet);
  return 0;
}
