#pragma once
/// The contact primitives of a triangle mesh, as the contact term builds them from a sheet.

#include "core/contact/broad_phase/broad_phase.h"
#include "core/mesh/mesh_topology.h"
#include "core/mesh/triangle_mesh.h"

namespace modalfold::testing {

inline ContactMesh contact_mesh(const TriangleMesh& mesh) {
  return make_contact_mesh(mesh.vertex_count(), mesh.faces, build_topology(mesh).edges);
}

}  // namespace modalfold::testing
