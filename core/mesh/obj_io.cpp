// parse_obj and format_obj of mesh_io.h.
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh/mesh_builder.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/text_format.h"

namespace modalfold {
namespace {

using mesh_detail::at_line;
using mesh_detail::parse_double;
using mesh_detail::parse_int64;

constexpr int kCoordinatesPerVertex = 3;

/// The optional "/vt", "/vt/vn" or "//vn" after a face's vertex index: read, then ignored.
bool is_valid_index_tail(std::string_view tail) {
  int64_t ignored = 0;
  const size_t slash = tail.find('/');
  if (slash == std::string_view::npos) return parse_int64(tail, ignored);
  const std::string_view texture = tail.substr(0, slash);
  return (texture.empty() || parse_int64(texture, ignored)) &&
         parse_int64(tail.substr(slash + 1), ignored);
}

/// Resolves one face token against the vertices defined so far; 0-based into `index`.
Status read_face_index(std::string_view token, int defined_vertices, int line, int& index) {
  const size_t slash = token.find('/');
  int64_t raw = 0;
  if (!parse_int64(token.substr(0, slash), raw) ||
      (slash != std::string_view::npos && !is_valid_index_tail(token.substr(slash + 1)))) {
    return invalid_argument(
        at_line(line, "cannot read face index " + mesh_detail::quote_excerpt(token)));
  }
  if (raw == 0) return invalid_argument(at_line(line, "face index 0 (OBJ indices start at 1)"));
  const int64_t resolved = raw > 0 ? raw - 1 : defined_vertices + raw;
  if (resolved < 0 || resolved >= defined_vertices) {
    return invalid_argument(at_line(line, "face index " + std::to_string(raw) + " out of range (" +
                                              std::to_string(defined_vertices) + " vertices)"));
  }
  index = static_cast<int>(resolved);
  return Status::ok_status();
}

Status read_vertex(const std::vector<std::string_view>& tokens, int line,
                   mesh_detail::MeshBuilder& builder) {
  const int given = static_cast<int>(tokens.size()) - 1;
  if (given < kCoordinatesPerVertex) {
    return invalid_argument(
        at_line(line, "vertex needs 3 coordinates, got " + std::to_string(given)));
  }
  double xyz[kCoordinatesPerVertex];
  for (int k = 0; k < kCoordinatesPerVertex; ++k) {
    if (!parse_double(tokens[k + 1], xyz[k])) {
      return invalid_argument(at_line(
          line, "cannot read vertex coordinate " + mesh_detail::quote_excerpt(tokens[k + 1])));
    }
  }
  builder.add_vertex(xyz[0], xyz[1], xyz[2]);
  return Status::ok_status();
}

Status read_face(const std::vector<std::string_view>& tokens, int line,
                 mesh_detail::MeshBuilder& builder, std::vector<int>& polygon) {
  const int given = static_cast<int>(tokens.size()) - 1;
  if (given < kMinPolygonSize) {
    return invalid_argument(
        at_line(line, "face needs at least 3 vertices, got " + std::to_string(given)));
  }
  polygon.resize(given);
  for (int k = 0; k < given; ++k) {
    MODALFOLD_RETURN_IF_ERROR(
        read_face_index(tokens[k + 1], builder.vertex_count(), line, polygon[k]));
  }
  builder.add_polygon(polygon);
  return Status::ok_status();
}

}  // namespace

StatusOr<TriangleMesh> parse_obj(std::string_view text) {
  mesh_detail::MeshBuilder builder;
  mesh_detail::LineScanner lines(text);
  std::vector<std::string_view> tokens;
  std::vector<int> polygon;
  std::string_view line;
  while (lines.next(line)) {
    mesh_detail::split_whitespace(line.substr(0, line.find('#')), tokens);
    if (tokens.empty()) continue;
    if (tokens[0] == "v") {
      MODALFOLD_RETURN_IF_ERROR(read_vertex(tokens, lines.line_number(), builder));
    } else if (tokens[0] == "f") {
      MODALFOLD_RETURN_IF_ERROR(read_face(tokens, lines.line_number(), builder, polygon));
    }  // vt vn vp g o s mtllib usemtl l p and unknown keywords carry nothing we keep
  }
  return builder.finish();
}

std::string format_obj(const TriangleMesh& mesh) {
  constexpr int kObjIndexBase = 1;
  std::string out = "# modalfold mesh: " + std::to_string(mesh.vertex_count()) + " vertices, " +
                    std::to_string(mesh.face_count()) + " faces\n";
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    mesh_detail::append_vertex_line(out, "v ", mesh.vertices, v);
  }
  for (int f = 0; f < mesh.face_count(); ++f) {
    mesh_detail::append_face_line(out, "f ", mesh.faces, f, kObjIndexBase);
  }
  return out;
}

}  // namespace modalfold
