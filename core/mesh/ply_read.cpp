// parse_ply of mesh_io.h: the header, then the body read by one template over the two
// value sources (ASCII tokens, little-endian bytes).
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh/mesh_builder.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/ply_header.h"
#include "core/mesh/ply_values.h"

namespace modalfold {
namespace {

using mesh_detail::PlyElement;
using mesh_detail::PlyHeader;
using mesh_detail::PlyProperty;

/// Where the mesh data sits in the header's elements and properties.
struct PlyLayout {
  const PlyElement* vertex = nullptr;
  int xyz[3] = {-1, -1, -1};  ///< property indices of x, y, z in `vertex`
  const PlyElement* face = nullptr;
  int indices = -1;  ///< property index of the vertex index list in `face`
};

StatusOr<PlyLayout> find_layout(const PlyHeader& header) {
  PlyLayout layout;
  layout.vertex = header.find("vertex");
  if (layout.vertex == nullptr) return invalid_argument("PLY has no 'vertex' element");
  constexpr const char* kAxes[] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    layout.xyz[k] = layout.vertex->find(kAxes[k]);
    if (layout.xyz[k] < 0 || layout.vertex->properties[layout.xyz[k]].is_list) {
      return invalid_argument("PLY vertex element needs scalar properties x, y and z");
    }
  }
  layout.face = header.find("face");
  if (layout.face == nullptr) return layout;
  layout.indices = layout.face->find("vertex_indices");
  if (layout.indices < 0) layout.indices = layout.face->find("vertex_index");
  if (layout.indices < 0 || !layout.face->properties[layout.indices].is_list) {
    return invalid_argument("PLY face element has no 'vertex_indices' list");
  }
  if (!mesh_detail::is_integer_type(layout.face->properties[layout.indices].type)) {
    return invalid_argument("PLY face list 'vertex_indices' needs an integer item type");
  }
  return layout;
}

/// Fewest bytes one entry of `element` can take: each value at least one byte in ASCII
/// (a digit), its type's size in binary; a face's index list at least three items.
int64_t min_entry_bytes(const PlyElement& element, const PlyLayout& layout, bool binary) {
  int64_t bytes = 0;
  for (size_t k = 0; k < element.properties.size(); ++k) {
    const PlyProperty& property = element.properties[k];
    const bool is_indices = &element == layout.face && static_cast<int>(k) == layout.indices;
    const int64_t items = is_indices ? kMinPolygonSize : 0;
    if (!binary) {
      bytes += 1 + (property.is_list ? items : 0);
    } else if (property.is_list) {
      bytes += ply_type_size(property.count_type) + items * ply_type_size(property.type);
    } else {
      bytes += ply_type_size(property.type);
    }
  }
  return bytes;
}

/// Rejects headers whose counts the body cannot hold, before anything is allocated.
Status check_counts_fit(const PlyHeader& header, const PlyLayout& layout, int64_t body_bytes) {
  const bool binary = header.format == PlyFormat::kBinaryLittleEndian;
  int64_t left = body_bytes;
  for (const PlyElement& element : header.elements) {
    const int64_t per_entry = min_entry_bytes(element, layout, binary);
    if (per_entry > 0 && element.count > left / per_entry) {
      return invalid_argument("PLY element '" + element.name + "' declares " +
                              std::to_string(element.count) + " entries, more than the " +
                              std::to_string(body_bytes) + "-byte body can hold");
    }
    left -= element.count * per_entry;
  }
  return Status::ok_status();
}

Status located(const std::string& where, const Status& status) {
  return {status.code(), where + ": " + status.message()};
}

/// Reads one entry: scalar property k into scalars[k]; lists are read past, except the
/// one at `kept_list`, whose items go to `list`.
template <class Values>
Status read_entry(const PlyElement& element, int kept_list, Values& values,
                  std::vector<double>& scalars, std::vector<double>& list) {
  list.clear();
  for (size_t k = 0; k < element.properties.size(); ++k) {
    const PlyProperty& property = element.properties[k];
    if (!property.is_list) {
      MODALFOLD_RETURN_IF_ERROR(values.read(property.type, scalars[k]));
      continue;
    }
    double length = 0.0;
    MODALFOLD_RETURN_IF_ERROR(values.read(property.count_type, length));
    if (length < 0) return invalid_argument("negative length of list '" + property.name + "'");
    const auto items = static_cast<int64_t>(length);
    double item = 0.0;
    for (int64_t i = 0; i < items; ++i) {
      MODALFOLD_RETURN_IF_ERROR(values.read(property.type, item));
      if (static_cast<int>(k) == kept_list) list.push_back(item);
    }
  }
  return Status::ok_status();
}

Status to_polygon(const std::vector<double>& list, int vertex_count, std::vector<int>& polygon) {
  if (list.size() < kMinPolygonSize) {
    return invalid_argument("face with " + std::to_string(list.size()) +
                            " vertices (need at least 3)");
  }
  polygon.resize(list.size());
  for (size_t k = 0; k < list.size(); ++k) {
    if (list[k] < 0 || list[k] >= vertex_count) {
      return invalid_argument("face index " + std::to_string(static_cast<int64_t>(list[k])) +
                              " out of range (" + std::to_string(vertex_count) + " vertices)");
    }
    polygon[k] = static_cast<int>(list[k]);
  }
  return Status::ok_status();
}

template <class Values>
StatusOr<TriangleMesh> read_body(const PlyHeader& header, const PlyLayout& layout, Values& values) {
  mesh_detail::MeshBuilder builder;
  const int face_count = layout.face ? layout.face->count : 0;
  builder.reserve(static_cast<size_t>(layout.vertex->count), static_cast<size_t>(face_count));
  std::vector<double> scalars;
  std::vector<double> list;
  std::vector<int> polygon;
  for (const PlyElement& element : header.elements) {
    if (element.properties.empty()) continue;
    const bool is_vertex = &element == layout.vertex;
    const bool is_face = &element == layout.face;
    scalars.assign(element.properties.size(), 0.0);
    for (int entry = 0; entry < element.count; ++entry) {
      const Status read = read_entry(element, is_face ? layout.indices : -1, values, scalars, list);
      if (!read.ok()) return located(values.where(element.name, entry), read);
      if (is_vertex) {
        builder.add_vertex(scalars[layout.xyz[0]], scalars[layout.xyz[1]], scalars[layout.xyz[2]]);
      } else if (is_face) {
        const Status face = to_polygon(list, layout.vertex->count, polygon);
        if (!face.ok()) return located(values.where(element.name, entry), face);
        builder.add_polygon(polygon);
      }
    }
  }
  return builder.finish();
}

}  // namespace

StatusOr<TriangleMesh> parse_ply(std::string_view bytes) {
  StatusOr<PlyHeader> header = mesh_detail::parse_ply_header(bytes);
  if (!header.ok()) return header.status();
  StatusOr<PlyLayout> layout = find_layout(*header);
  if (!layout.ok()) return layout.status();
  const std::string_view body = bytes.substr(header->body_offset);
  MODALFOLD_RETURN_IF_ERROR(check_counts_fit(*header, *layout, static_cast<int64_t>(body.size())));
  if (header->format == PlyFormat::kAscii) {
    mesh_detail::AsciiPlyValues values(body, header->body_line);
    return read_body(*header, *layout, values);
  }
  mesh_detail::BinaryPlyValues values(body, header->body_offset);
  return read_body(*header, *layout, values);
}

}  // namespace modalfold
