#include "scene/scene_boundary.h"

#include <Eigen/Geometry>
#include <cmath>
#include <map>

#include "core/common/log_escape.h"
#include "scene/field_error.h"

namespace modalfold::scene {
namespace {

constexpr double kDefaultClampFraction = 0.01;  ///< of the mean edge length

double mean_edge_length(const TriangleMesh& mesh) {
  double sum = 0.0;
  for (int f = 0; f < mesh.face_count(); ++f) {
    for (int i = 0; i < 3; ++i) {
      sum += (mesh.vertices.row(mesh.faces(f, i)) - mesh.vertices.row(mesh.faces(f, (i + 1) % 3)))
                 .norm();
    }
  }
  return mesh.face_count() > 0 ? sum / (3.0 * mesh.face_count()) : 0.0;
}

/// The vertices within the tolerance of the line `prefix`_from → `prefix`_to ("clamped_edge"
/// or "hinged_edge"); empty when neither field is set.
StatusOr<std::vector<int>> vertices_on_line(
    const std::string& prefix, const google::protobuf::RepeatedField<double>& from_field,
    const google::protobuf::RepeatedField<double>& to_field, double tolerance,
    const TriangleMesh& mesh) {
  if (from_field.empty() && to_field.empty()) return std::vector<int>{};
  const std::string from_name = "boundary." + prefix + "_from",
                    to_name = "boundary." + prefix + "_to";
  auto from = field_vector3(from_name, from_field);
  if (!from.ok()) return from.status();
  auto to = field_vector3(to_name, to_field);
  if (!to.ok()) return to.status();
  const Eigen::Vector3d direction = *to - *from;
  if (direction.norm() == 0) {
    return field_error(to_name, fmt::format("must differ from {}_from", prefix));
  }
  const Eigen::Vector3d axis = direction.normalized();
  std::vector<int> vertices;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const Eigen::Vector3d offset = mesh.vertices.row(v).transpose() - *from;
    if (offset.cross(axis).norm() <= tolerance) vertices.push_back(v);
  }
  if (vertices.empty()) {
    return field_error(
        from_name,
        fmt::format("no vertex lies within {} m of the line from ({}, {}, {}) to "
                    "({}, {}, {})",
                    tolerance, (*from)[0], (*from)[1], (*from)[2], (*to)[0], (*to)[1], (*to)[2]));
  }
  return vertices;
}

/// The hinged edge's vertices become pins on all axes (`pins`: vertex -> axes held); the
/// clamped edge's, a core ClampedEdge (held on all axes, and the rotation about the edge).
Status add_supported_edges(const v1::BoundaryConditions& b, const TriangleMesh& mesh,
                           std::map<int, VertexPin>& pins, BoundaryConditions& out) {
  const bool any = !b.clamped_edge_from().empty() || !b.clamped_edge_to().empty() ||
                   !b.hinged_edge_from().empty() || !b.hinged_edge_to().empty();
  if (!any) {
    if (b.clamp_tolerance() != 0) {
      return field_error(
          "boundary.clamp_tolerance",
          fmt::format("set without clamped_edge_from/to or hinged_edge_from/to, got {}",
                      b.clamp_tolerance()));
    }
    return {};
  }
  if (!std::isfinite(b.clamp_tolerance()) || b.clamp_tolerance() < 0) {
    return field_error("boundary.clamp_tolerance",
                       fmt::format("must be >= 0 [m] (0 = derived), got {}", b.clamp_tolerance()));
  }
  const double tolerance = b.clamp_tolerance() > 0 ? b.clamp_tolerance()
                                                   : kDefaultClampFraction * mean_edge_length(mesh);
  auto hinged =
      vertices_on_line("hinged_edge", b.hinged_edge_from(), b.hinged_edge_to(), tolerance, mesh);
  if (!hinged.ok()) return hinged.status();
  for (int v : *hinged) {
    VertexPin& pin = pins[v];
    pin.vertex = v;
    pin.axis[0] = pin.axis[1] = pin.axis[2] = true;
  }
  auto clamped =
      vertices_on_line("clamped_edge", b.clamped_edge_from(), b.clamped_edge_to(), tolerance, mesh);
  if (!clamped.ok()) return clamped.status();
  if (!clamped->empty()) out.clamped_edges.push_back(ClampedEdge{*clamped});
  return {};
}

}  // namespace

StatusOr<BoundaryConditions> to_boundary(const v1::BoundaryConditions& b,
                                         const TriangleMesh& mesh) {
  BoundaryConditions out;
  if (b.has_periodic()) {
    auto l0 = field_vector3("boundary.periodic.lattice_vector_0", b.periodic().lattice_vector_0());
    if (!l0.ok()) return l0.status();
    auto l1 = field_vector3("boundary.periodic.lattice_vector_1", b.periodic().lattice_vector_1());
    if (!l1.ok()) return l1.status();
    PeriodicBoundary periodic;
    periodic.lattice_vector_0 = *l0;
    periodic.lattice_vector_1 = *l1;
    periodic.tolerance = b.periodic().tolerance();
    periodic.free_lattice = b.periodic().free_lattice();
    out.periodic = periodic;
  }
  for (int k = 0; k < b.mirror_planes_size(); ++k) {
    const std::string path = indexed("boundary.mirror_planes", k);
    auto point = field_vector3(path + ".point", b.mirror_planes(k).point());
    if (!point.ok()) return point.status();
    auto normal = field_vector3(path + ".normal", b.mirror_planes(k).normal());
    if (!normal.ok()) return normal.status();
    out.mirror_planes.push_back(MirrorPlane{*point, *normal});
  }
  if (out.periodic && out.periodic->free_lattice && !out.mirror_planes.empty()) {
    return field_error("boundary.periodic.free_lattice",
                       "cannot be combined with mirror_planes (a mirror plane holds the lattice)");
  }
  const int n = mesh.vertex_count();
  std::map<int, VertexPin> pins;  // sorted by vertex: deterministic DOF order
  std::map<int, int> pinned_by;   // vertex -> index in boundary.pins
  for (int i = 0; i < b.pins_size(); ++i) {
    const v1::VertexPin& in = b.pins(i);
    const std::string path = indexed("boundary.pins", i);
    if (in.vertex() < 0 || in.vertex() >= n) {
      return field_error(path + ".vertex",
                         fmt::format("{} out of range ({} vertices)", in.vertex(), n));
    }
    if (const auto it = pinned_by.find(in.vertex()); it != pinned_by.end()) {
      return field_error(path + ".vertex", fmt::format("{} is already pinned by boundary.pins[{}]",
                                                       in.vertex(), it->second));
    }
    pinned_by[in.vertex()] = i;
    VertexPin pin;
    pin.vertex = in.vertex();
    if (in.axes_size() > 0) {
      pin.axis[0] = pin.axis[1] = pin.axis[2] = false;
      for (int a = 0; a < in.axes_size(); ++a) {
        const std::string& letter = in.axes(a);
        int axis = -1;
        if (letter == "x" || letter == "X") axis = 0;
        if (letter == "y" || letter == "Y") axis = 1;
        if (letter == "z" || letter == "Z") axis = 2;
        if (axis < 0) {
          return field_error(
              indexed(path + ".axes", a),
              fmt::format("must be \"x\", \"y\" or \"z\", got \"{}\"", escape_for_log(letter)));
        }
        if (pin.axis[axis]) {
          return field_error(indexed(path + ".axes", a),
                             fmt::format("\"{}\" listed twice", letter));
        }
        pin.axis[axis] = true;
      }
    }
    pins[pin.vertex] = pin;
  }
  MODALFOLD_RETURN_IF_ERROR(add_supported_edges(b, mesh, pins, out));

  out.pins.reserve(pins.size());
  for (const auto& [vertex, pin] : pins) out.pins.push_back(pin);
  return out;
}

}  // namespace modalfold::scene
