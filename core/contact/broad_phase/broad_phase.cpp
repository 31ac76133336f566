#include "core/contact/broad_phase/broad_phase.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>

#include "core/contact/ccd/bounding_sphere.h"
#include "core/contact/ccd/separating_axis.h"
#include "core/contact/distance/edge_edge_distance.h"
#include "core/contact/distance/point_triangle_distance.h"

namespace modalfold {
namespace {

/// Swept searches use the grid while no vertex moves (after removing the common translation)
/// more than this many mean edge lengths, and the trees beyond: the grid's absolute swept
/// boxes grow with the motion, the trees compare nearby primitives by their relative motion;
/// one edge length is about where the two cost the same (docs/contact.md).
constexpr double kGridSweptMotion = 1.0;

/// Cells per axis are capped so that a key fits 21 bits per axis.
constexpr std::int64_t kMaxCellsPerAxis = std::int64_t{1} << 20;

/// A uniform grid over the union of all boxes.
struct Grid {
  Eigen::Vector3d origin;
  double cell = 1.0;
  std::array<std::int64_t, 3> cells{1, 1, 1};

  double inverse_cell = 1.0;

  /// Coordinates are at or above the origin, so truncation is the floor.
  std::int64_t coordinate(double v, int axis) const {
    const double c = (v - origin[axis]) * inverse_cell;
    return c <= 0.0 ? 0 : std::min<std::int64_t>(static_cast<std::int64_t>(c), cells[axis] - 1);
  }
  std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return (i * cells[1] + j) * cells[2] + k;
  }
};

Grid make_grid(const std::vector<Aabb>& a, const std::vector<Aabb>& b) {
  Aabb all = Aabb::empty();
  double extent_sum = 0.0;
  for (const auto* list : {&a, &b}) {
    for (const Aabb& box : *list) {
      all.grow(box);
      extent_sum += (box.max - box.min).maxCoeff();
    }
  }
  const Eigen::Vector3d lo = all.min, hi = all.max;
  Grid grid;
  grid.origin = lo;
  const double span = (hi - lo).maxCoeff();
  const size_t count = a.size() + b.size();
  // The mean box size keeps a typical box in a few cells; points alone fall back to a
  // fraction of the span.
  double cell = count > 0 ? extent_sum / static_cast<double>(count) : 0.0;
  if (!(cell > 0.0)) cell = span > 0.0 ? span / 64.0 : 1.0;
  cell = std::max(cell, span / static_cast<double>(kMaxCellsPerAxis));
  grid.cell = cell;
  grid.inverse_cell = 1.0 / cell;
  for (int axis = 0; axis < 3; ++axis) {
    grid.cells[axis] = std::clamp<std::int64_t>(
        static_cast<std::int64_t>(std::floor((hi[axis] - lo[axis]) / cell)) + 1, 1,
        kMaxCellsPerAxis);
  }
  return grid;
}

/// Cells a box covers, as integer ranges per axis.
struct CellRange {
  std::int64_t lo[3], hi[3];
};

CellRange cells_of(const Grid& grid, const Aabb& box) {
  CellRange r;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = grid.coordinate(box.min[a], a);
    r.hi[a] = grid.coordinate(box.max[a], a);
  }
  return r;
}

/// Calls emit(q, t) once for every query box q and target box t that overlap (t > q only
/// when `self`). Targets are binned into the grid's cells by a counting sort (a dense
/// cell table when the grid is small against the number of entries, sorted keys otherwise);
/// each query visits its cells and marks the targets it has seen, so a pair spanning
/// several shared cells is tested once.
template <typename Emit>
void visit_overlaps(const std::vector<Aabb>& queries, const std::vector<Aabb>& targets, bool self,
                    Emit&& emit) {
  if (queries.empty() || targets.empty()) return;
  const Grid grid = make_grid(queries, targets);
  const int target_count = static_cast<int>(targets.size());
  std::vector<CellRange> target_cells(target_count);
  std::size_t entry_count = 0;
  for (int t = 0; t < target_count; ++t) {
    const CellRange& r = target_cells[t] = cells_of(grid, targets[t]);
    entry_count += static_cast<std::size_t>((r.hi[0] - r.lo[0] + 1) * (r.hi[1] - r.lo[1] + 1) *
                                            (r.hi[2] - r.lo[2] + 1));
  }
  const std::int64_t cell_count = grid.cells[0] * grid.cells[1] * grid.cells[2];
  // Cell key → [begin, end) of the targets listed in it.
  std::vector<std::int64_t> keys;  // sorted distinct keys (sparse table only)
  std::vector<std::uint32_t> begin;
  std::vector<int> ids(entry_count);
  const bool dense = cell_count <= static_cast<std::int64_t>(4 * entry_count + 4096);
  auto for_cells = [&](const CellRange& r, auto&& f) {
    for (std::int64_t i = r.lo[0]; i <= r.hi[0]; ++i)
      for (std::int64_t j = r.lo[1]; j <= r.hi[1]; ++j)
        for (std::int64_t k = r.lo[2]; k <= r.hi[2]; ++k) f(grid.key(i, j, k));
  };
  if (dense) {
    begin.assign(static_cast<std::size_t>(cell_count) + 1, 0);
    for (int t = 0; t < target_count; ++t)
      for_cells(target_cells[t], [&](std::int64_t key) { ++begin[key + 1]; });
    for (std::int64_t c = 0; c < cell_count; ++c) begin[c + 1] += begin[c];
    std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
    for (int t = 0; t < target_count; ++t)
      for_cells(target_cells[t], [&](std::int64_t key) { ids[fill[key]++] = t; });
  } else {
    std::vector<std::pair<std::int64_t, int>> entries;
    entries.reserve(entry_count);
    for (int t = 0; t < target_count; ++t)
      for_cells(target_cells[t], [&](std::int64_t key) { entries.emplace_back(key, t); });
    std::sort(entries.begin(), entries.end());
    for (std::size_t e = 0; e < entries.size(); ++e) {
      if (e == 0 || entries[e].first != entries[e - 1].first) {
        keys.push_back(entries[e].first);
        begin.push_back(static_cast<std::uint32_t>(e));
      }
      ids[e] = entries[e].second;
    }
    begin.push_back(static_cast<std::uint32_t>(entries.size()));
  }
  std::vector<int> seen(target_count, -1);
  for (int q = 0; q < static_cast<int>(queries.size()); ++q) {
    const Aabb& box = queries[q];
    for_cells(cells_of(grid, box), [&](std::int64_t key) {
      std::uint32_t b = 0, e = 0;
      if (dense) {
        b = begin[key], e = begin[key + 1];
      } else {
        const auto it = std::lower_bound(keys.begin(), keys.end(), key);
        if (it == keys.end() || *it != key) return;
        const std::size_t slot = static_cast<std::size_t>(it - keys.begin());
        b = begin[slot], e = begin[slot + 1];
      }
      for (std::uint32_t n = b; n < e; ++n) {
        const int t = ids[n];
        if ((self && t <= q) || seen[t] == q) continue;
        seen[t] = q;
        if (box.overlaps(targets[t])) emit(q, t);
      }
    });
  }
}

Eigen::Vector3d vertex(const Eigen::VectorXd& x, int v) { return x.segment<3>(3 * v); }

template <int N>
Aabb box_of(const Eigen::VectorXd& x, const std::array<int, N>& vertices, double half_inflation) {
  Aabb box{vertex(x, vertices[0]), vertex(x, vertices[0])};
  for (int i = 1; i < N; ++i) box.grow(vertex(x, vertices[i]));
  box.min.array() -= half_inflation;
  box.max.array() += half_inflation;
  return box;
}

template <int N>
Aabb swept_box_of(const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                  const std::array<int, N>& vertices, double half_inflation) {
  Aabb a = box_of<N>(x, vertices, half_inflation);
  a.grow(box_of<N>(y, vertices, half_inflation));
  return a;
}

/// Candidate pairs from per-primitive boxes (boxes of the contact points, edges and faces).
ContactCandidates candidates_from_boxes(const ContactMesh& mesh,
                                        const std::vector<Aabb>& point_boxes,
                                        const std::vector<Aabb>& edge_boxes,
                                        const std::vector<Aabb>& face_boxes) {
  ContactCandidates out;
  visit_overlaps(point_boxes, face_boxes, false, [&](int p, int f) {
    const int v = mesh.points[static_cast<size_t>(p)];
    if (face_has_vertex(mesh, f, v)) return;
    out.point_triangle.push_back({v, f});
  });
  visit_overlaps(edge_boxes, edge_boxes, true, [&](int a, int b) {
    if (edges_share_vertex(mesh, a, b)) return;
    out.edge_edge.push_back({a, b});
  });
  return out;
}

}  // namespace

std::vector<std::pair<int, int>> overlapping_boxes(const std::vector<Aabb>& queries,
                                                   const std::vector<Aabb>& targets) {
  std::vector<std::pair<int, int>> out;
  visit_overlaps(queries, targets, false, [&](int q, int t) { out.emplace_back(q, t); });
  return out;
}

std::vector<std::pair<int, int>> overlapping_boxes(const std::vector<Aabb>& boxes) {
  std::vector<std::pair<int, int>> out;
  visit_overlaps(boxes, boxes, true, [&](int q, int t) { out.emplace_back(q, t); });
  return out;
}

double smallest_squared_distance(const ContactMesh& mesh, const Eigen::VectorXd& x,
                                 const ContactCandidates& pairs) {
  double d2 = std::numeric_limits<double>::infinity();
  for (const auto& c : pairs.point_triangle) d2 = std::min(d2, squared_distance(mesh, x, c));
  for (const auto& c : pairs.edge_edge) d2 = std::min(d2, squared_distance(mesh, x, c));
  return d2;
}

ContactCandidates box_candidates(const ContactMesh& mesh, const Eigen::VectorXd& x,
                                 double inflation) {
  const double h = 0.5 * inflation;
  const std::vector<int>& points = mesh.points;
  std::vector<Aabb> point_boxes(points.size()), edge_boxes(mesh.edges.size()),
      face_boxes(mesh.faces.rows());
  for (size_t p = 0; p < points.size(); ++p) point_boxes[p] = box_of<1>(x, {points[p]}, h);
  for (size_t e = 0; e < mesh.edges.size(); ++e) edge_boxes[e] = box_of<2>(x, mesh.edges[e], h);
  for (int f = 0; f < mesh.faces.rows(); ++f)
    face_boxes[f] = box_of<3>(x, face_vertices(mesh, f), h);
  return candidates_from_boxes(mesh, point_boxes, edge_boxes, face_boxes);
}

ContactCandidates swept_box_candidates(const ContactMesh& mesh, const Eigen::VectorXd& x,
                                       const Eigen::VectorXd& dx, double inflation) {
  const double h = 0.5 * inflation;
  const Eigen::VectorXd y = x + dx;
  const std::vector<int>& points = mesh.points;
  std::vector<Aabb> point_boxes(points.size()), edge_boxes(mesh.edges.size()),
      face_boxes(mesh.faces.rows());
  for (size_t p = 0; p < points.size(); ++p) point_boxes[p] = swept_box_of<1>(x, y, {points[p]}, h);
  for (size_t e = 0; e < mesh.edges.size(); ++e)
    edge_boxes[e] = swept_box_of<2>(x, y, mesh.edges[e], h);
  for (int f = 0; f < mesh.faces.rows(); ++f)
    face_boxes[f] = swept_box_of<3>(x, y, face_vertices(mesh, f), h);
  return candidates_from_boxes(mesh, point_boxes, edge_boxes, face_boxes);
}

ContactMesh make_contact_mesh(int vertex_count, FaceMatrix faces,
                              std::vector<std::array<int, 2>> edges) {
  ContactMesh mesh;
  mesh.vertex_count = vertex_count;
  const std::vector<char> used = vertices_used_by(faces, vertex_count);
  for (int v = 0; v < vertex_count; ++v)
    if (used[static_cast<size_t>(v)]) mesh.points.push_back(v);
  mesh.faces = std::move(faces);
  mesh.edges = std::move(edges);
  return mesh;
}

double squared_distance(const ContactMesh& mesh, const Eigen::VectorXd& x,
                        const PointTriangleCandidate& pair) {
  const auto f = face_vertices(mesh, pair.face);
  return point_triangle_distance(vertex(x, pair.vertex), vertex(x, f[0]), vertex(x, f[1]),
                                 vertex(x, f[2]));
}

double squared_distance(const ContactMesh& mesh, const Eigen::VectorXd& x,
                        const EdgeEdgeCandidate& pair) {
  const auto& a = mesh.edges[static_cast<size_t>(pair.edge0)];
  const auto& b = mesh.edges[static_cast<size_t>(pair.edge1)];
  return edge_edge_distance(vertex(x, a[0]), vertex(x, a[1]), vertex(x, b[0]), vertex(x, b[1]));
}

ContactBroadPhase::ContactBroadPhase(ContactMesh mesh, double reach, double margin)
    : mesh_(std::move(mesh)), reach_(reach), margin_(margin) {}

namespace {

/// Centre of the bounding box of the vertex displacements y − x (x == nullptr: of y itself):
/// the common translation removed from motion bounds (any fixed vector is valid; this one
/// makes the largest remaining motion at most the box's half diagonal).
Eigen::Vector3d translation_of(const Eigen::VectorXd& y, const Eigen::VectorXd* x,
                               int vertex_count) {
  Aabb box = Aabb::empty();
  for (int v = 0; v < vertex_count; ++v) {
    box.grow(x ? Eigen::Vector3d(y.segment<3>(3 * v) - x->segment<3>(3 * v))
               : Eigen::Vector3d(y.segment<3>(3 * v)));
  }
  return vertex_count > 0 ? Eigen::Vector3d(0.5 * (box.min + box.max)) : Eigen::Vector3d::Zero();
}

}  // namespace

ContactCandidates box_candidates_involving(const ContactMesh& mesh, const Eigen::VectorXd& x,
                                           const Eigen::VectorXd* dx, double inflation,
                                           const std::vector<char>& marked) {
  const double h = 0.5 * inflation;
  Eigen::VectorXd end;
  if (dx != nullptr) {
    const Eigen::Vector3d c = translation_of(*dx, nullptr, mesh.vertex_count);
    end = x + *dx;
    for (int v = 0; v < mesh.vertex_count; ++v) end.segment<3>(3 * v) -= c;
  }
  auto box = [&](auto vertices) {
    constexpr int n = static_cast<int>(std::tuple_size_v<decltype(vertices)>);
    return dx != nullptr ? swept_box_of<n>(x, end, vertices, h) : box_of<n>(x, vertices, h);
  };
  auto is_marked = [&](int v) { return marked[static_cast<size_t>(v)] != 0; };
  ContactCandidates out;
  // Marked points against every face.
  std::vector<int> points;
  std::vector<Aabb> point_boxes;
  for (int v : mesh.points) {
    if (!is_marked(v)) continue;
    points.push_back(v);
    point_boxes.push_back(box(std::array<int, 1>{v}));
  }
  std::vector<Aabb> face_boxes(mesh.faces.rows());
  for (int f = 0; f < mesh.faces.rows(); ++f) face_boxes[f] = box(face_vertices(mesh, f));
  visit_overlaps(point_boxes, face_boxes, false, [&](int p, int f) {
    const int v = points[static_cast<size_t>(p)];
    if (face_has_vertex(mesh, f, v)) return;
    out.point_triangle.push_back({v, f});
  });
  // Edges with a marked endpoint against every edge; a pair of two such edges once.
  std::vector<int> marked_edges;
  std::vector<Aabb> marked_boxes, edge_boxes(mesh.edges.size());
  std::vector<char> edge_marked(mesh.edges.size(), 0);
  for (size_t e = 0; e < mesh.edges.size(); ++e) {
    edge_boxes[e] = box(mesh.edges[e]);
    if (is_marked(mesh.edges[e][0]) || is_marked(mesh.edges[e][1])) {
      edge_marked[e] = 1;
      marked_edges.push_back(static_cast<int>(e));
      marked_boxes.push_back(edge_boxes[e]);
    }
  }
  visit_overlaps(marked_boxes, edge_boxes, false, [&](int q, int b) {
    const int a = marked_edges[static_cast<size_t>(q)];
    if ((edge_marked[static_cast<size_t>(b)] && b <= a) || edges_share_vertex(mesh, a, b)) return;
    out.edge_edge.push_back({std::min(a, b), std::max(a, b)});
  });
  return out;
}

double ContactBroadPhase::motion_since_build(const Eigen::VectorXd& y) const {
  if (!built_) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d c = translation_of(y, &x_build_, mesh_.vertex_count);
  double motion2 = 0.0;
  for (int v = 0; v < mesh_.vertex_count; ++v) {
    motion2 =
        std::max(motion2, (y.segment<3>(3 * v) - x_build_.segment<3>(3 * v) - c).squaredNorm());
  }
  return std::sqrt(motion2);
}

double ContactBroadPhase::path_motion_since_build(const Eigen::VectorXd& x,
                                                  const Eigen::VectorXd& dx) const {
  if (!built_) return std::numeric_limits<double>::infinity();
  // With the translation c(t) = c_x + t c_dx, a vertex's remaining motion
  // (x_v − x_build,v − c_x) + t (dx_v − c_dx) is affine in t, so its norm peaks at an end.
  const Eigen::Vector3d c_x = translation_of(x, &x_build_, mesh_.vertex_count);
  const Eigen::Vector3d c_dx = translation_of(dx, nullptr, mesh_.vertex_count);
  double motion2 = 0.0;
  for (int v = 0; v < mesh_.vertex_count; ++v) {
    const Eigen::Vector3d start = x.segment<3>(3 * v) - x_build_.segment<3>(3 * v) - c_x;
    const Eigen::Vector3d end = start + dx.segment<3>(3 * v) - c_dx;
    motion2 = std::max({motion2, start.squaredNorm(), end.squaredNorm()});
  }
  return std::sqrt(motion2);
}

bool ContactBroadPhase::covers(const Eigen::VectorXd& y, double distance) const {
  // Pairs left out had distance > radius at the build.
  return built_ && 2.0 * motion_since_build(y) <= radius_ - distance;
}

bool ContactBroadPhase::covers_path(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                                    double distance) const {
  return built_ && 2.0 * path_motion_since_build(x, dx) < radius_ - distance;
}

ContactCandidates ContactBroadPhase::search(const Eigen::VectorXd& x, const Eigen::VectorXd* dx,
                                            double inflation, const SweptPairFilter* keep) const {
  ++searches_;
  if (!(typical_edge_length_ > 0.0)) {
    double sum = 0.0;
    for (const auto& e : mesh_.edges) sum += (vertex(x, e[1]) - vertex(x, e[0])).norm();
    typical_edge_length_ =
        mesh_.edges.empty() ? 0.0 : sum / static_cast<double>(mesh_.edges.size());
  }
  if (dx == nullptr) return box_candidates(mesh_, x, inflation);
  // Distances do not see a common translation: sweeping x + t (dx − c) moves every state of
  // the path x + t dx by −t c, so the same pairs come within any distance, and a step that
  // mostly carries the sheet along does not inflate every box.
  const Eigen::Vector3d c = translation_of(*dx, nullptr, mesh_.vertex_count);
  Eigen::VectorXd relative = *dx;
  double motion2 = 0.0;
  for (int v = 0; v < mesh_.vertex_count; ++v) {
    relative.segment<3>(3 * v) -= c;
    motion2 = std::max(motion2, relative.segment<3>(3 * v).squaredNorm());
  }
  if (std::sqrt(motion2) <= kGridSweptMotion * typical_edge_length_) {
    return swept_box_candidates(mesh_, x, relative, inflation);
  }
  return tree_search(x, *dx, inflation, keep);
}

ContactCandidates ContactBroadPhase::tree_search(const Eigen::VectorXd& x,
                                                 const Eigen::VectorXd& dx, double inflation,
                                                 const SweptPairFilter* keep) const {
  if (!trees_built_) {
    std::vector<PrimitiveTree::Item> points(mesh_.points.size()), edges(mesh_.edges.size()),
        faces(mesh_.faces.rows());
    for (size_t p = 0; p < mesh_.points.size(); ++p) points[p] = {mesh_.points[p], -1, -1};
    for (size_t e = 0; e < mesh_.edges.size(); ++e)
      edges[e] = {mesh_.edges[e][0], mesh_.edges[e][1], -1};
    for (int f = 0; f < mesh_.faces.rows(); ++f) faces[f] = face_vertices(mesh_, f);
    vertex_tree_ = PrimitiveTree(std::move(points), x);
    edge_tree_ = PrimitiveTree(std::move(edges), x);
    face_tree_ = PrimitiveTree(std::move(faces), x);
    trees_built_ = true;
  }
  vertex_tree_.refit(x, &dx);
  edge_tree_.refit(x, &dx);
  face_tree_.refit(x, &dx);
  ContactCandidates out;
  PrimitiveTree::pairs(
      vertex_tree_, face_tree_, false, inflation,
      [&](int p, int f) {
        return face_has_vertex(mesh_, f, vertex_tree_.items()[static_cast<size_t>(p)][0]);
      },
      [&](int p, int f) {
        const PointTriangleCandidate pair{vertex_tree_.items()[static_cast<size_t>(p)][0], f};
        if (keep == nullptr || keep->point_triangle(pair)) out.point_triangle.push_back(pair);
      });
  PrimitiveTree::pairs(
      edge_tree_, edge_tree_, true, inflation,
      [&](int a, int b) { return edges_share_vertex(mesh_, a, b); },
      [&](int a, int b) {
        const EdgeEdgeCandidate pair{a, b};
        if (keep == nullptr || keep->edge_edge(pair)) out.edge_edge.push_back(pair);
      });
  return out;
}

bool ContactBroadPhase::update(const Eigen::VectorXd& x) {
  if (covers(x, reach_)) return false;
  const double radius = reach_ + margin_;
  keep_within(search(x, nullptr, radius), x, radius);
  return true;
}

void ContactBroadPhase::adopt(const ContactCandidates& superset, const Eigen::VectorXd& x,
                              double superset_radius) {
  keep_within(superset, x, std::min(superset_radius, reach_ + margin_));
}

void ContactBroadPhase::keep_within(const ContactCandidates& superset, const Eigen::VectorXd& x,
                                    double radius) {
  const double radius2 = radius * radius;
  double clearance2 = radius2;
  ContactCandidates kept;
  // Bounding spheres of the faces and edges at x, then the axis through a pair's centres
  // (separating_axis.h): a pair that either test keeps farther apart than `radius` cannot be
  // within it, so its exact distance is never needed (and would not change the kept list or the
  // clearance, both of which only see distances up to `radius`). Most of a box superset is
  // such pairs: boxes overlap well beyond their primitives, and the axis clears the
  // neighbours side by side in the sheet that the spheres do not.
  std::vector<BoundingSphere> face_spheres(static_cast<size_t>(mesh_.faces.rows()));
  for (int f = 0; f < mesh_.faces.rows(); ++f)
    face_spheres[f] = bounding_sphere<3>(x, face_vertices(mesh_, f));
  std::vector<BoundingSphere> edge_spheres(mesh_.edges.size());
  for (size_t e = 0; e < mesh_.edges.size(); ++e) {
    edge_spheres[e] = bounding_sphere<2>(x, {mesh_.edges[e][0], mesh_.edges[e][1]});
  }
  // A pair past both tests is kept if its exact distance is within `radius`.
  const auto keep_if_within = [&](const auto& c, auto& list) {
    const double d2 = squared_distance(mesh_, x, c);
    if (d2 <= radius2) {
      list.push_back(c);
      clearance2 = std::min(clearance2, d2);
    }
  };
  for (const auto& c : superset.point_triangle) {
    const BoundingSphere point = bounding_sphere<1>(x, {c.vertex});
    const BoundingSphere& face = face_spheres[static_cast<size_t>(c.face)];
    if (farther_than(point, face, radius) ||
        centre_axis_separation<1, 3>(x, {c.vertex}, face_vertices(mesh_, c.face), point.center,
                                     face.center) > radius) {
      continue;
    }
    keep_if_within(c, kept.point_triangle);
  }
  for (const auto& c : superset.edge_edge) {
    const BoundingSphere& sphere_a = edge_spheres[static_cast<size_t>(c.edge0)];
    const BoundingSphere& sphere_b = edge_spheres[static_cast<size_t>(c.edge1)];
    if (farther_than(sphere_a, sphere_b, radius) ||
        centre_axis_separation<2, 2>(x, mesh_.edges[static_cast<size_t>(c.edge0)],
                                     mesh_.edges[static_cast<size_t>(c.edge1)], sphere_a.center,
                                     sphere_b.center) > radius) {
      continue;
    }
    keep_if_within(c, kept.edge_edge);
  }
  candidates_ = std::move(kept);
  x_build_ = x;
  radius_ = radius;
  clearance_ = std::sqrt(clearance2);
  built_ = true;
  ++builds_;
}

const ContactCandidates& ContactBroadPhase::swept_candidates(const Eigen::VectorXd& x,
                                                             const Eigen::VectorXd& dx,
                                                             double needed, double inflation,
                                                             ContactCandidates& storage,
                                                             const SweptPairFilter* keep) const {
  if (covers_path(x, dx, needed)) return candidates_;
  storage = search(x, &dx, std::max(needed, inflation), keep);
  return storage;
}

}  // namespace modalfold
