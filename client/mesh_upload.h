#pragma once
/// A remote server refuses meshes given by file path (it cannot see this machine's files), so
/// what goes to one carries the file's content instead. Outside the installed client library:
/// reading mesh files needs scene and core.

#include "core/common/status.h"
#include "modalfold/v1/scene.pb.h"

namespace modalfold {

/// `scene` with a `mesh.path` replaced by the mesh read from that file, inline and already
/// scaled; any other scene unchanged. Relative paths are read from the working directory.
StatusOr<v1::Scene> with_inline_mesh(const v1::Scene& scene);

}  // namespace modalfold
