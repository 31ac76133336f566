#include "scene/scene_mesh.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>

#include "core/common/log_escape.h"
#include "core/mesh/mesh_generators.h"
#include "core/mesh/mesh_io.h"
#include "scene/field_error.h"

namespace modalfold::scene {
namespace {

// Sanity bounds that hold before any server limit: nobody means a 10^5 x 10^5 grid.
constexpr int kMaxGridCells = 100000;
constexpr int kMaxDiskResolution = 10000;
constexpr std::int64_t kMaxVerticesWithoutLimit = 50'000'000;

Status positive_length(std::string_view path, double value) {
  if (!std::isfinite(value)) return field_error(path, fmt::format("must be finite, got {}", value));
  if (value <= 0) return field_error(path, fmt::format("must be > 0 [m], got {}", value));
  return {};
}

Status count_in_range(std::string_view path, int value, int min, int max) {
  if (value < min) return field_error(path, fmt::format("must be >= {}, got {}", min, value));
  if (value > max) return field_error(path, fmt::format("must be <= {}, got {}", max, value));
  return {};
}

Status within_limit(std::string_view path, std::int64_t vertices, int max_vertices) {
  const std::int64_t limit = max_vertices > 0 ? max_vertices : kMaxVerticesWithoutLimit;
  if (vertices > limit) {
    return field_error(path, fmt::format("{} vertices exceed the limit of {}", vertices, limit));
  }
  return {};
}

std::optional<TriangulationPattern> parse_pattern(const std::string& name) {
  if (name.empty() || name == "uniform") return TriangulationPattern::kUniform;
  if (name == "alternating") return TriangulationPattern::kAlternating;
  if (name == "rotational") return TriangulationPattern::kRotational;
  if (name == "cross") return TriangulationPattern::kCross;
  return std::nullopt;
}

StatusOr<TriangleMesh> build_inline(const v1::InlineMesh& in, int max_vertices) {
  constexpr std::string_view kVertices = "mesh.inline_mesh.vertices";
  constexpr std::string_view kFaces = "mesh.inline_mesh.faces";
  if (in.vertices_size() % 3 != 0 || in.vertices_size() < 9) {
    return field_error(kVertices, fmt::format("length must be a multiple of 3 and >= 9, got {}",
                                              in.vertices_size()));
  }
  if (in.faces_size() % 3 != 0 || in.faces_size() < 3) {
    return field_error(
        kFaces, fmt::format("length must be a multiple of 3 and >= 3, got {}", in.faces_size()));
  }
  const int n = in.vertices_size() / 3;
  MODALFOLD_RETURN_IF_ERROR(within_limit("mesh.inline_mesh", n, max_vertices));
  TriangleMesh mesh;
  mesh.vertices.resize(n, 3);
  for (int i = 0; i < in.vertices_size(); ++i) {
    const double value = in.vertices(i);
    if (!std::isfinite(value)) {
      return field_error(indexed(kVertices, i), fmt::format("must be finite, got {}", value));
    }
    mesh.vertices.data()[i] = value;
  }
  mesh.faces.resize(in.faces_size() / 3, 3);
  for (int i = 0; i < in.faces_size(); ++i) {
    const int index = in.faces(i);
    if (index < 0 || index >= n) {
      return field_error(indexed(kFaces, i),
                         fmt::format("{} out of range ({} vertices)", index, n));
    }
    mesh.faces.data()[i] = index;
  }
  return mesh;
}

StatusOr<TriangleMesh> build_from_file(const std::string& path, const std::string& base_dir,
                                       int max_vertices) {
  if (path.empty()) return field_error("mesh.path", "must not be empty");
  std::filesystem::path file(path);
  if (file.is_relative() && !base_dir.empty()) file = std::filesystem::path(base_dir) / file;
  auto mesh = read_mesh(file.string());
  if (!mesh.ok()) return with_field("mesh.path", mesh.status());
  MODALFOLD_RETURN_IF_ERROR(within_limit("mesh.path", mesh->vertex_count(), max_vertices));
  return mesh;
}

StatusOr<TriangleMesh> build_rectangle(const v1::RectangleGenerator& r, int max_vertices) {
  MODALFOLD_RETURN_IF_ERROR(positive_length("mesh.rectangle.width", r.width()));
  MODALFOLD_RETURN_IF_ERROR(positive_length("mesh.rectangle.height", r.height()));
  MODALFOLD_RETURN_IF_ERROR(count_in_range("mesh.rectangle.nx", r.nx(), 1, kMaxGridCells));
  MODALFOLD_RETURN_IF_ERROR(count_in_range("mesh.rectangle.ny", r.ny(), 1, kMaxGridCells));
  const auto pattern = parse_pattern(r.pattern());
  if (!pattern) {
    return field_error("mesh.rectangle.pattern",
                       fmt::format("must be one of \"uniform\", \"alternating\", \"rotational\", "
                                   "\"cross\", got \"{}\"",
                                   escape_for_log(r.pattern())));
  }
  // Grid corners, plus one centre per cell for the cross pattern (mesh_generators.h).
  const std::int64_t cells = std::int64_t{r.nx()} * r.ny();
  const std::int64_t vertices = std::int64_t{r.nx() + 1} * (r.ny() + 1) +
                                (*pattern == TriangulationPattern::kCross ? cells : 0);
  MODALFOLD_RETURN_IF_ERROR(within_limit("mesh.rectangle", vertices, max_vertices));
  auto mesh = rectangle_sheet(r.width(), r.height(), r.nx(), r.ny(), *pattern);
  if (!mesh.ok()) return with_field("mesh.rectangle", mesh.status());
  return mesh;
}

StatusOr<TriangleMesh> build_disk(const v1::DiskGenerator& d, int max_vertices) {
  MODALFOLD_RETURN_IF_ERROR(positive_length("mesh.disk.radius", d.radius()));
  MODALFOLD_RETURN_IF_ERROR(
      count_in_range("mesh.disk.resolution", d.resolution(), 1, kMaxDiskResolution));
  const std::int64_t rings = d.resolution();
  MODALFOLD_RETURN_IF_ERROR(within_limit("mesh.disk", 1 + 3 * rings * (rings + 1), max_vertices));
  auto mesh = disk_sheet(d.radius(), d.resolution());
  if (!mesh.ok()) return with_field("mesh.disk", mesh.status());
  return mesh;
}

}  // namespace

StatusOr<TriangleMesh> build_scene_mesh(const v1::Mesh& mesh, const std::string& base_dir,
                                        int max_vertices) {
  const double scale = mesh.scale() == 0 ? 1.0 : mesh.scale();
  if (!std::isfinite(scale) || scale <= 0) {
    return field_error("mesh.scale", fmt::format("must be > 0 (0 = 1), got {}", mesh.scale()));
  }
  StatusOr<TriangleMesh> built = Status(invalid_argument(""));
  switch (mesh.source_case()) {
    case v1::Mesh::kInlineMesh:
      built = build_inline(mesh.inline_mesh(), max_vertices);
      break;
    case v1::Mesh::kPath:
      built = build_from_file(mesh.path(), base_dir, max_vertices);
      break;
    case v1::Mesh::kRectangle:
      built = build_rectangle(mesh.rectangle(), max_vertices);
      break;
    case v1::Mesh::kDisk:
      built = build_disk(mesh.disk(), max_vertices);
      break;
    case v1::Mesh::SOURCE_NOT_SET:
      return field_error("mesh", "no source given (set inline_mesh, path, rectangle or disk)");
  }
  if (!built.ok()) return built;
  if (scale != 1.0) built->vertices *= scale;
  return built;
}

}  // namespace modalfold::scene

namespace modalfold::scene {

v1::InlineMesh to_inline_mesh(const TriangleMesh& mesh) {
  v1::InlineMesh out;
  out.mutable_vertices()->Add(mesh.vertices.data(), mesh.vertices.data() + mesh.vertices.size());
  out.mutable_faces()->Add(mesh.faces.data(), mesh.faces.data() + mesh.faces.size());
  return out;
}

}  // namespace modalfold::scene
