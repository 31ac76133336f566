#pragma once
/// Reading and writing triangle meshes as Wavefront OBJ and Stanford PLY.
///
/// Readers accept what common tools write and reject the rest with INVALID_ARGUMENT
/// naming the line (text) or element entry (binary): "line 12: face index 900 out of
/// range (441 vertices)". They never crash on garbage: counts in a PLY header are checked
/// against the bytes present before anything is allocated. Polygons are fan-triangulated
/// (p0 p1 p2, p0 p2 p3, ...). Readers only parse; geometric and topological checks
/// (empty mesh, degenerate faces, orientation ...) belong to validate_mesh().
/// Writers emit every double with 17 significant digits (OBJ, ASCII PLY) or as raw
/// doubles (binary PLY), so write-then-read gives back the same bits.

#include <string>
#include <string_view>

#include "core/common/status.h"
#include "core/mesh/triangle_mesh.h"

namespace modalfold {

/// The fewest corners a face of either format may have (fewer is refused, more are fanned).
inline constexpr int kMinPolygonSize = 3;

enum class PlyFormat { kAscii, kBinaryLittleEndian };

/// Reads a mesh file, by extension (.obj or .ply, any case). NOT_FOUND if the file does
/// not exist; INVALID_ARGUMENT for another extension or malformed content. Errors are
/// prefixed with the path.
StatusOr<TriangleMesh> read_mesh(const std::string& path);

/// Parses OBJ text: `v x y z [...]` and `f i j k ...` with indices `a`, `a/b`, `a//c` or
/// `a/b/c` (1-based, or negative = relative to the last vertex so far). A face may only
/// use vertices defined above it. `vt vn vp g o s mtllib usemtl l p`, comments and any
/// unknown keyword are ignored. Line continuations ('\') are not supported.
StatusOr<TriangleMesh> parse_obj(std::string_view text);

/// Parses PLY (ascii or binary_little_endian; big-endian is rejected). Needs an `element
/// vertex` with scalar x y z (any numeric type; other properties, lists included, are
/// skipped); an `element face` with an integer list `vertex_indices` (or `vertex_index`)
/// gives the faces (none if absent). Other elements are skipped.
StatusOr<TriangleMesh> parse_ply(std::string_view bytes);

/// OBJ text of the mesh: `v` lines with %.17g coordinates, then 1-based `f` lines.
std::string format_obj(const TriangleMesh& mesh);
/// PLY bytes of the mesh: double x y z, faces as `list uchar int vertex_indices`.
std::string format_ply(const TriangleMesh& mesh, PlyFormat format);

/// Writes format_obj(mesh) to `path` (overwriting). NOT_FOUND if the directory does not
/// exist, INVALID_ARGUMENT if the file cannot be opened, RESOURCE_EXHAUSTED if writing fails.
Status write_obj(const TriangleMesh& mesh, const std::string& path);
/// Writes format_ply(mesh, format) to `path`; errors as write_obj.
Status write_ply(const TriangleMesh& mesh, const std::string& path, PlyFormat format);

}  // namespace modalfold
