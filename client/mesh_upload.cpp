#include "client/mesh_upload.h"

#include "scene/scene_mesh.h"

namespace modalfold {

StatusOr<v1::Scene> with_inline_mesh(const v1::Scene& scene) {
  if (scene.mesh().source_case() != v1::Mesh::kPath) return scene;
  StatusOr<TriangleMesh> mesh = scene::build_scene_mesh(scene.mesh(), /*base_dir=*/"");
  if (!mesh.ok()) return mesh.status();
  v1::Scene sent = scene;
  v1::Mesh* wire_mesh = sent.mutable_mesh();
  *wire_mesh->mutable_inline_mesh() = scene::to_inline_mesh(*mesh);
  wire_mesh->set_scale(0.0);  // build_scene_mesh applied it already
  return sent;
}

}  // namespace modalfold
