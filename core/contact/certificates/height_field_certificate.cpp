#include "core/contact/certificates/height_field_certificate.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace modalfold {
namespace {

using Vector2 = Eigen::Vector2d;

/// Relative slack on a projected face's signed area, far above the rounding of the quadratic
/// (a few ulps of its coefficients): a face is taken as positively oriented on the path only
/// when its area stays clear of zero by this fraction of the coefficients' size.
constexpr double kAreaSlack = 1e-9;

double cross(const Vector2& a, const Vector2& b) { return a.x() * b.y() - a.y() * b.x(); }

double point_segment_distance(const Vector2& p, const Vector2& a, const Vector2& b) {
  const Vector2 ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (p - a - t * ab).norm();
}

/// Projected positions at both ends of a path and the projected displacement.
struct Projection {
  std::vector<Vector2> start, motion;
  bool moving = false;
  Vector2 end(int v) const { return start[v] + motion[v]; }
};

/// Whether p is farther than d from the segment (a, b), without a division or a root: past
/// an end the distance is to that end; beside the segment, its square times |ab|² is the
/// squared cross product.
bool farther_than(const Vector2& p, const Vector2& a, const Vector2& b, double d) {
  const Vector2 ab = b - a, ap = p - a;
  const double along = ap.dot(ab);
  if (along <= 0.0) return ap.squaredNorm() > d * d;
  const double length2 = ab.squaredNorm();
  if (along >= length2) return (p - b).squaredNorm() > d * d;
  const double c = cross(ab, ap);
  return c * c > d * d * length2;
}

/// Whether vertex v stays farther than d from the segment (a, b) on the whole path. The
/// distance moves no faster than m = the largest projected relative motion of v against a
/// and b, so it stays above max(d(0) − m t, d(1) − m (1 − t)), smallest where the two
/// cross; both ends beyond d + m is the quick sufficient case.
bool stays_farther(const Projection& q, int v, int a, int b, double d) {
  if (!q.moving) return farther_than(q.start[v], q.start[a], q.start[b], d);
  const double m = std::sqrt(std::max((q.motion[v] - q.motion[a]).squaredNorm(),
                                      (q.motion[v] - q.motion[b]).squaredNorm()));
  if (farther_than(q.start[v], q.start[a], q.start[b], d + m) &&
      farther_than(q.end(v), q.end(a), q.end(b), d + m)) {
    return true;
  }
  const double d0 = point_segment_distance(q.start[v], q.start[a], q.start[b]);
  const double d1 = point_segment_distance(q.end(v), q.end(a), q.end(b));
  if (!(m > 0.0)) return std::min(d0, d1) > d;
  const double t = std::clamp((d0 - d1 + m) / (2.0 * m), 0.0, 1.0);
  return std::max(d0 - m * t, d1 - m * (1.0 - t)) > d;
}

/// Whether the projected face (a, b, c) keeps a positive signed area on the whole path: the
/// area is A0 + B t + C t² with t in [0, 1].
bool stays_positive(const Projection& q, int a, int b, int c) {
  const Vector2 e1 = q.start[b] - q.start[a], e2 = q.start[c] - q.start[a];
  const double a0 = cross(e1, e2);
  if (!q.moving) return a0 > 0.0;
  const Vector2 g1 = q.motion[b] - q.motion[a], g2 = q.motion[c] - q.motion[a];
  const double b1 = cross(e1, g2) + cross(g1, e2);
  const double c2 = cross(g1, g2);
  const double slack = kAreaSlack * (std::abs(a0) + std::abs(b1) + std::abs(c2));
  double smallest = std::min(a0, a0 + b1 + c2);
  if (c2 > 0.0) {
    const double t = -b1 / (2.0 * c2);
    if (t > 0.0 && t < 1.0) smallest = std::min(smallest, a0 - b1 * b1 / (4.0 * c2));
  }
  return smallest > slack;
}

/// Whether segments (a, b) and (c, d) cross at the path's start; called only for segments
/// whose endpoints keep clear of the other segment, so touching is not a case.
bool cross_at_start(const Projection& q, int a, int b, int c, int d) {
  const Vector2 &pa = q.start[a], &pb = q.start[b], &pc = q.start[c], &pd = q.start[d];
  const double s1 = cross(pb - pa, pc - pa), s2 = cross(pb - pa, pd - pa);
  const double s3 = cross(pd - pc, pa - pc), s4 = cross(pd - pc, pb - pc);
  return ((s1 > 0.0) != (s2 > 0.0)) && ((s3 > 0.0) != (s4 > 0.0));
}

/// Part 2 of the proof: the projected boundary polygon stays simple on the whole path, and
/// each boundary vertex farther than `distance` from the boundary edges not at it; with
/// `listing`, a vertex that comes within the distance (but not to 0, which would end the
/// embedding) is handed to mark_thin instead, whose false ends the proof. Pairs whose boxes
/// (over the path, grown by half the distance) do not overlap are farther apart than the
/// distance throughout.
template <typename MarkThin>
bool boundary_keeps_apart(const std::vector<std::array<int, 2>>& boundary, const Projection& q,
                          double distance, bool listing, MarkThin&& mark_thin) {
  const double half = 0.5 * distance;
  std::vector<Aabb> boxes(boundary.size());
  for (size_t i = 0; i < boundary.size(); ++i) {
    Aabb& box = boxes[i];
    const Vector2 a0 = q.start[boundary[i][0]], b0 = q.start[boundary[i][1]];
    const Vector2 a1 = q.end(boundary[i][0]), b1 = q.end(boundary[i][1]);
    const Vector2 lo = a0.cwiseMin(b0).cwiseMin(a1).cwiseMin(b1).array() - half;
    const Vector2 hi = a0.cwiseMax(b0).cwiseMax(a1).cwiseMax(b1).array() + half;
    box.min = {lo.x(), lo.y(), 0.0};
    box.max = {hi.x(), hi.y(), 0.0};
  }
  auto keeps_clear = [&](int v, int a, int b) {
    if (stays_farther(q, v, a, b, distance)) return true;
    return listing && stays_farther(q, v, a, b, 0.0) && mark_thin(v);
  };
  for (const auto& [i, j] : overlapping_boxes(boxes)) {
    const auto& e = boundary[static_cast<size_t>(i)];
    const auto& g = boundary[static_cast<size_t>(j)];
    if (e[1] == g[0] || e[0] == g[1]) {
      // Consecutive along the loop: each far endpoint against the other edge.
      const int e_far = e[1] == g[0] ? e[0] : e[1];
      const int g_far = e[1] == g[0] ? g[1] : g[0];
      if (!keeps_clear(e_far, g[0], g[1]) || !keeps_clear(g_far, e[0], e[1])) return false;
      continue;
    }
    if (!keeps_clear(e[0], g[0], g[1]) || !keeps_clear(e[1], g[0], g[1]) ||
        !keeps_clear(g[0], e[0], e[1]) || !keeps_clear(g[1], e[0], e[1]) ||
        cross_at_start(q, e[0], e[1], g[0], g[1])) {
      return false;
    }
  }
  return true;
}

}  // namespace

HeightFieldCertificate::HeightFieldCertificate(const ContactMesh& mesh)
    : faces_(mesh.faces), vertex_count_(mesh.vertex_count), on_boundary_(mesh.vertex_count, 0) {
  const int face_count = static_cast<int>(faces_.rows());
  if (face_count == 0) return;
  // A consistently oriented manifold lists each directed edge once; its reverse is there
  // unless the edge is on the boundary.
  std::vector<std::array<int, 2>> directed;
  directed.reserve(3 * static_cast<size_t>(face_count));
  for (int f = 0; f < face_count; ++f)
    for (int i = 0; i < 3; ++i) directed.push_back({faces_(f, i), faces_(f, (i + 1) % 3)});
  std::sort(directed.begin(), directed.end());
  if (std::adjacent_find(directed.begin(), directed.end()) != directed.end()) return;
  std::vector<int> next(vertex_count_, -1);  // along the boundary loop
  for (const auto& e : directed) {
    if (std::binary_search(directed.begin(), directed.end(), std::array<int, 2>{e[1], e[0]}))
      continue;
    if (next[e[0]] >= 0) return;  // two boundary arcs meet at a vertex: not a disk
    next[e[0]] = e[1];
    boundary_.push_back(e);
  }
  if (boundary_.empty()) return;  // closed surface
  // One boundary loop through every boundary edge.
  size_t loop_length = 0;
  int v = boundary_.front()[0];
  do {
    v = next[v];
    ++loop_length;
  } while (v >= 0 && v != boundary_.front()[0] && loop_length <= boundary_.size());
  if (v != boundary_.front()[0] || loop_length != boundary_.size()) return;
  // Connected, with Euler characteristic 1.
  std::vector<int> root(vertex_count_);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  std::vector<char> used(vertex_count_, 0);
  for (const auto& e : directed) {
    used[e[0]] = 1;
    root[find(e[0])] = find(e[1]);
  }
  int used_count = 0, components = 0;
  for (int u = 0; u < vertex_count_; ++u) {
    if (!used[u]) continue;
    ++used_count;
    if (find(u) == u) ++components;
  }
  const size_t edge_count = (directed.size() + boundary_.size()) / 2;
  if (components != 1 || used_count - static_cast<long>(edge_count) + face_count != 1) {
    return;
  }
  for (const auto& e : boundary_) on_boundary_[e[0]] = 1;
  interior_.reserve(static_cast<size_t>(used_count));
  for (int u = 0; u < vertex_count_; ++u)
    if (used[u] && !on_boundary_[u]) interior_.push_back(u);
  available_ = true;
}

bool HeightFieldCertificate::certifies(const Eigen::VectorXd& x, double distance) const {
  return examine(x, nullptr, distance, 0, nullptr);
}

bool HeightFieldCertificate::certifies(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                                       double distance) const {
  return examine(x, &dx, distance, 0, nullptr);
}

bool HeightFieldCertificate::embeds(const Eigen::VectorXd& x, const Eigen::VectorXd* dx,
                                    double distance, size_t max_thin,
                                    std::vector<int>& thin) const {
  thin.clear();
  return examine(x, dx, distance, max_thin, &thin);
}

bool HeightFieldCertificate::examine(const Eigen::VectorXd& x, const Eigen::VectorXd* dx,
                                     double distance, size_t max_thin,
                                     std::vector<int>* thin) const {
  if (!available_) return false;
  // A vertex–segment bound at or below the distance: without a thin list the proof fails;
  // with one, the vertex is listed (once) and the proof fails only beyond max_thin. The
  // embedding itself needs only the faces, windings, fans and a boundary that keeps apart.
  std::vector<char> listed(thin != nullptr ? vertex_count_ : 0, 0);
  auto mark_thin = [&](int v) {
    if (thin == nullptr) return false;
    if (!listed[v]) {
      listed[v] = 1;
      thin->push_back(v);
    }
    return thin->size() <= max_thin;
  };
  const int face_count = static_cast<int>(faces_.rows());
  auto position = [&](int v) -> Eigen::Vector3d { return x.segment<3>(3 * v); };
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (int f = 0; f < face_count; ++f) {
    const Eigen::Vector3d p0 = position(faces_(f, 0));
    normal += (position(faces_(f, 1)) - p0).cross(position(faces_(f, 2)) - p0);
  }
  if (!(normal.norm() > 0.0)) return false;
  normal.normalize();
  const Eigen::Vector3d u = normal.unitOrthogonal(), w = normal.cross(u);
  Projection q;
  q.moving = dx != nullptr;
  q.start.resize(vertex_count_);
  q.motion.assign(vertex_count_, Vector2::Zero());
  for (int v = 0; v < vertex_count_; ++v) {
    const Eigen::Vector3d p = position(v);
    q.start[v] = {p.dot(u), p.dot(w)};
    if (q.moving) {
      const Eigen::Vector3d d = dx->segment<3>(3 * v);
      q.motion[v] = {d.dot(u), d.dot(w)};
    }
  }
  // 1. Faces positive on the whole path; stars and fans at the start; link distances.
  std::vector<int> winding(vertex_count_, 0);
  std::vector<double> fan_angle(vertex_count_, 0.0);
  for (int f = 0; f < face_count; ++f) {
    if (!stays_positive(q, faces_(f, 0), faces_(f, 1), faces_(f, 2))) return false;
    for (int i = 0; i < 3; ++i) {
      // Corner v with its link edge a → b, counter-clockwise about v.
      const int v = faces_(f, i), a = faces_(f, (i + 1) % 3), b = faces_(f, (i + 2) % 3);
      if (!stays_farther(q, v, a, b, distance) && !mark_thin(v)) return false;
      const Vector2 ra = q.start[a] - q.start[v], rb = q.start[b] - q.start[v];
      if (on_boundary_[v]) {
        fan_angle[v] += std::atan2(cross(ra, rb), ra.dot(rb));
      } else if ((ra.y() <= 0.0) != (rb.y() <= 0.0)) {
        // The link edge crosses the line through v along the first axis; count it where it
        // crosses on the positive side (signed: the winding number of the link about v).
        const double crossing = ra.x() + (rb.x() - ra.x()) * (-ra.y() / (rb.y() - ra.y()));
        if (crossing > 0.0) winding[v] += rb.y() > ra.y() ? 1 : -1;
      }
    }
  }
  for (int v : interior_)
    if (winding[v] != 1) return false;
  for (const auto& e : boundary_)
    if (!(fan_angle[e[0]] < 2.0 * std::numbers::pi)) return false;
  return boundary_keeps_apart(boundary_, q, distance, thin != nullptr, mark_thin);
}

}  // namespace modalfold
