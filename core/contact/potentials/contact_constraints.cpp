#include "core/contact/potentials/contact_constraints.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/contact/distance/edge_edge_distance.h"
#include "core/contact/distance/edge_edge_mollifier.h"
#include "core/contact/distance/point_edge_distance.h"
#include "core/contact/distance/point_triangle_distance.h"
#include "core/contact/potentials/barrier.h"
#include "core/contact/potentials/projected_barrier_hessian.h"
#include "core/energy/psd_projection.h"

namespace modalfold {
namespace {

Eigen::Vector3d at(const Eigen::VectorXd& x, int v) { return x.segment<3>(3 * v); }

ContactConstraint vertex_vertex(int a, int b) {
  ContactConstraint c;
  c.kind = ContactKind::kVertexVertex;
  c.vertices = {std::min(a, b), std::max(a, b), -1, -1};
  return c;
}

ContactConstraint edge_vertex(int v, int e0, int e1) {
  ContactConstraint c;
  c.kind = ContactKind::kEdgeVertex;
  c.vertices = {v, std::min(e0, e1), std::max(e0, e1), -1};
  return c;
}

bool same_constraint(const ContactConstraint& a, const ContactConstraint& b) {
  return a.kind == b.kind && a.vertices == b.vertices;
}

bool constraint_less(const ContactConstraint& a, const ContactConstraint& b) {
  if (a.kind != b.kind) return a.kind < b.kind;
  return a.vertices < b.vertices;
}

/// Squared distance and its first two derivatives (local 12-vector) of a constraint; no
/// Hessian where `H` is null.
void distance_derivatives(const ContactConstraint& c, const Eigen::VectorXd& x, double& d2,
                          Vector12d& g, Matrix12d* H) {
  const auto& v = c.vertices;
  g.setZero();
  if (H != nullptr) H->setZero();
  switch (c.kind) {
    case ContactKind::kVertexVertex: {
      const Eigen::Vector3d p = at(x, v[0]), q = at(x, v[1]);
      d2 = point_point_distance(p, q);
      g.head<6>() = point_point_distance_gradient(p, q);
      if (H != nullptr) H->topLeftCorner<6, 6>() = point_point_distance_hessian(p, q);
      return;
    }
    case ContactKind::kEdgeVertex: {
      const Eigen::Vector3d p = at(x, v[0]), a = at(x, v[1]), b = at(x, v[2]);
      d2 = point_line_distance(p, a, b);
      g.head<9>() = point_line_distance_gradient(p, a, b);
      if (H != nullptr) H->topLeftCorner<9, 9>() = point_line_distance_hessian(p, a, b);
      return;
    }
    case ContactKind::kFaceVertex: {
      const Eigen::Vector3d p = at(x, v[0]), a = at(x, v[1]), b = at(x, v[2]), t = at(x, v[3]);
      d2 = point_plane_distance(p, a, b, t);
      g = point_plane_distance_gradient(p, a, b, t);
      if (H != nullptr) *H = point_plane_distance_hessian(p, a, b, t);
      return;
    }
    case ContactKind::kEdgeEdge: {
      const Eigen::Vector3d a0 = at(x, v[0]), a1 = at(x, v[1]), b0 = at(x, v[2]), b1 = at(x, v[3]);
      if (c.mollifier_threshold > 0.0) {
        const EdgeEdgeDistanceType type = edge_edge_distance_type(a0, a1, b0, b1);
        d2 = edge_edge_distance(a0, a1, b0, b1, type);
        g = edge_edge_distance_gradient(a0, a1, b0, b1, type);
        if (H != nullptr) *H = edge_edge_distance_hessian(a0, a1, b0, b1, type);
      } else {
        d2 = line_line_distance(a0, a1, b0, b1);
        g = line_line_distance_gradient(a0, a1, b0, b1);
        if (H != nullptr) *H = line_line_distance_hessian(a0, a1, b0, b1);
      }
      return;
    }
  }
}

/// Relative slack of the box filter below: a pair is left unmeasured only when its box gap
/// exceeds the thresholds by far more than the round-off of a measured squared distance
/// (about 1e-16 (L / d̂)² relative for coordinates of size L), so that the measurement could
/// not have decided otherwise.
constexpr double kBoxGapSlack = 1e-6;

/// Squared gap between two axis-aligned boxes: a lower bound on the squared distance between
/// any points inside them, at a fraction of a distance's cost.
double box_gap2(const Eigen::Vector3d& low_a, const Eigen::Vector3d& high_a,
                const Eigen::Vector3d& low_b, const Eigen::Vector3d& high_b) {
  return (low_b - high_a).cwiseMax(low_a - high_b).cwiseMax(0.0).squaredNorm();
}

/// Whether a pair whose squared distance is at least `gap2` can neither be a constraint
/// (below s_hat) nor lower the smallest squared distance measured so far: most candidates
/// of the kept lists (three quarters on a folded 40x40 sheet) are never measured, and the
/// constraints and the smallest distance are exactly those of measuring them all.
bool cannot_matter(double gap2, double s_hat, double min_d2) {
  return gap2 >= (1.0 + kBoxGapSlack) * std::max(s_hat, min_d2);
}

}  // namespace

int ContactConstraint::vertex_count() const {
  switch (kind) {
    case ContactKind::kVertexVertex:
      return 2;
    case ContactKind::kEdgeVertex:
      return 3;
    case ContactKind::kFaceVertex:
    case ContactKind::kEdgeEdge:
      return 4;
  }
  return 4;
}

ContactConstraint point_triangle_constraint(int vertex, const std::array<int, 3>& triangle,
                                            PointTriangleDistanceType type) {
  const int v = vertex;
  const auto& t = triangle;
  using T = PointTriangleDistanceType;
  switch (type) {
    case T::kP_T0:
      return vertex_vertex(v, t[0]);
    case T::kP_T1:
      return vertex_vertex(v, t[1]);
    case T::kP_T2:
      return vertex_vertex(v, t[2]);
    case T::kP_E0:
      return edge_vertex(v, t[0], t[1]);
    case T::kP_E1:
      return edge_vertex(v, t[1], t[2]);
    case T::kP_E2:
      return edge_vertex(v, t[2], t[0]);
    case T::kP_T:
      break;
  }
  ContactConstraint c;
  c.kind = ContactKind::kFaceVertex;
  c.vertices = {v, t[0], t[1], t[2]};
  return c;
}

ContactConstraint edge_edge_constraint(const std::array<int, 2>& a, const std::array<int, 2>& b,
                                       EdgeEdgeDistanceType type) {
  using T = EdgeEdgeDistanceType;
  switch (type) {
    case T::kEA0_EB0:
      return vertex_vertex(a[0], b[0]);
    case T::kEA0_EB1:
      return vertex_vertex(a[0], b[1]);
    case T::kEA1_EB0:
      return vertex_vertex(a[1], b[0]);
    case T::kEA1_EB1:
      return vertex_vertex(a[1], b[1]);
    case T::kEA_EB0:
      return edge_vertex(b[0], a[0], a[1]);
    case T::kEA_EB1:
      return edge_vertex(b[1], a[0], a[1]);
    case T::kEA0_EB:
      return edge_vertex(a[0], b[0], b[1]);
    case T::kEA1_EB:
      return edge_vertex(a[1], b[0], b[1]);
    case T::kEA_EB:
      break;
  }
  ContactConstraint c;
  c.kind = ContactKind::kEdgeEdge;
  c.vertices = {a[0], a[1], b[0], b[1]};
  return c;
}

std::vector<ContactConstraint> merge_duplicate_constraints(
    std::vector<ContactConstraint> constraints) {
  std::sort(constraints.begin(), constraints.end(), constraint_less);
  std::vector<ContactConstraint> merged;
  merged.reserve(constraints.size());
  for (const auto& c : constraints) {
    if (!merged.empty() && same_constraint(merged.back(), c)) {
      ++merged.back().multiplicity;
    } else {
      merged.push_back(c);
    }
  }
  return merged;
}

std::vector<ContactConstraint> build_contact_constraints(
    const ContactMesh& mesh, const ContactCandidates& candidates, const Eigen::VectorXd& x,
    double s_hat, const std::vector<double>& rest_edge_length2, double& min_distance) {
  std::vector<ContactConstraint> out;
  double min_d2 = std::numeric_limits<double>::infinity();
  for (const auto& pair : candidates.point_triangle) {
    const int v = pair.vertex;
    const std::array<int, 3> t = {mesh.faces(pair.face, 0), mesh.faces(pair.face, 1),
                                  mesh.faces(pair.face, 2)};
    const Eigen::Vector3d p = at(x, v), t0 = at(x, t[0]), t1 = at(x, t[1]), t2 = at(x, t[2]);
    const Eigen::Vector3d t_low = t0.cwiseMin(t1).cwiseMin(t2),
                          t_high = t0.cwiseMax(t1).cwiseMax(t2);
    if (cannot_matter(box_gap2(p, p, t_low, t_high), s_hat, min_d2)) continue;
    const PointTriangleDistanceType type = point_triangle_distance_type(p, t0, t1, t2);
    const double d2 = point_triangle_distance(p, t0, t1, t2, type);
    min_d2 = std::min(min_d2, d2);
    if (!(d2 < s_hat)) continue;
    out.push_back(point_triangle_constraint(v, t, type));
  }
  for (const auto& pair : candidates.edge_edge) {
    const auto& a = mesh.edges[pair.edge0];
    const auto& b = mesh.edges[pair.edge1];
    const Eigen::Vector3d a0 = at(x, a[0]), a1 = at(x, a[1]), b0 = at(x, b[0]), b1 = at(x, b[1]);
    if (cannot_matter(box_gap2(a0.cwiseMin(a1), a0.cwiseMax(a1), b0.cwiseMin(b1), b0.cwiseMax(b1)),
                      s_hat, min_d2))
      continue;
    const EdgeEdgeDistanceType type = edge_edge_distance_type(a0, a1, b0, b1);
    const double d2 = edge_edge_distance(a0, a1, b0, b1, type);
    min_d2 = std::min(min_d2, d2);
    if (!(d2 < s_hat)) continue;
    const double eps_x =
        kMollifierFraction * rest_edge_length2[pair.edge0] * rest_edge_length2[pair.edge1];
    if (edge_edge_cross_squarednorm(a0, a1, b0, b1) < eps_x) {
      ContactConstraint c;
      c.kind = ContactKind::kEdgeEdge;
      c.vertices = {a[0], a[1], b[0], b[1]};
      c.mollifier_threshold = eps_x;
      out.push_back(c);
      continue;
    }
    out.push_back(edge_edge_constraint(a, b, type));
  }
  min_distance = std::sqrt(min_d2);
  return merge_duplicate_constraints(std::move(out));
}

double constraint_distance2(const ContactConstraint& c, const Eigen::VectorXd& x) {
  const auto& v = c.vertices;
  switch (c.kind) {
    case ContactKind::kVertexVertex:
      return point_point_distance(at(x, v[0]), at(x, v[1]));
    case ContactKind::kEdgeVertex:
      return point_line_distance(at(x, v[0]), at(x, v[1]), at(x, v[2]));
    case ContactKind::kFaceVertex:
      return point_plane_distance(at(x, v[0]), at(x, v[1]), at(x, v[2]), at(x, v[3]));
    case ContactKind::kEdgeEdge:
      if (c.mollifier_threshold > 0.0)
        return edge_edge_distance(at(x, v[0]), at(x, v[1]), at(x, v[2]), at(x, v[3]));
      return line_line_distance(at(x, v[0]), at(x, v[1]), at(x, v[2]), at(x, v[3]));
  }
  return 0.0;
}

double constraint_barrier(const ContactConstraint& c, const Eigen::VectorXd& x, double s_hat) {
  const double d2 = constraint_distance2(c, x);
  if (!(d2 > 0.0)) return std::numeric_limits<double>::infinity();
  double value = c.multiplicity * barrier(d2, s_hat);
  if (c.kind == ContactKind::kEdgeEdge && c.mollifier_threshold > 0.0) {
    const auto& v = c.vertices;
    value *= edge_edge_mollifier(at(x, v[0]), at(x, v[1]), at(x, v[2]), at(x, v[3]),
                                 c.mollifier_threshold);
  }
  return value;
}

void constraint_barrier_gradient(const ContactConstraint& c, const Eigen::VectorXd& x, double s_hat,
                                 Vector12d& gradient) {
  double d2 = 0.0;
  Vector12d g;
  distance_derivatives(c, x, d2, g, nullptr);
  gradient = barrier_first_derivative(d2, s_hat) * g;
  if (c.kind == ContactKind::kEdgeEdge && c.mollifier_threshold > 0.0) {
    const auto& v = c.vertices;
    const Eigen::Vector3d a0 = at(x, v[0]), a1 = at(x, v[1]), b0 = at(x, v[2]), b1 = at(x, v[3]);
    const double m = edge_edge_mollifier(a0, a1, b0, b1, c.mollifier_threshold);
    const Vector12d dm = edge_edge_mollifier_gradient(a0, a1, b0, b1, c.mollifier_threshold);
    gradient = m * gradient + barrier(d2, s_hat) * dm;
  }
  gradient *= c.multiplicity;
}

void constraint_barrier_derivatives(const ContactConstraint& c, const Eigen::VectorXd& x,
                                    double s_hat, bool project, Vector12d& gradient,
                                    Matrix12d& hessian) {
  const bool mollified = c.kind == ContactKind::kEdgeEdge && c.mollifier_threshold > 0.0;
  // Projected, a fixed-type distance's term has its closed form (projected_barrier_hessian.h),
  // which needs no distance Hessian unless the closest-point problem is degenerate.
  const bool closed_form = project && !mollified;
  double d2 = 0.0;
  Vector12d g;
  Matrix12d H;
  distance_derivatives(c, x, d2, g, closed_form ? nullptr : &H);
  const double b = barrier(d2, s_hat);
  const double db = barrier_first_derivative(d2, s_hat);
  const double ddb = barrier_second_derivative(d2, s_hat);
  // ∇b(d²) = b′ ∇d², ∇²b(d²) = b″ ∇d² ∇d²ᵀ + b′ ∇²d².
  gradient = db * g;
  if (closed_form) {
    const double m = c.multiplicity;
    if (projected_barrier_hessian(c, x, m * db, m * ddb, hessian)) {
      gradient *= m;
      hessian = 0.5 * (hessian + hessian.transpose()).eval();
      return;
    }
    distance_derivatives(c, x, d2, g, &H);
  }
  hessian = ddb * (g * g.transpose()) + db * H;
  if (c.kind == ContactKind::kEdgeEdge && c.mollifier_threshold > 0.0) {
    const auto& v = c.vertices;
    const Eigen::Vector3d a0 = at(x, v[0]), a1 = at(x, v[1]), b0 = at(x, v[2]), b1 = at(x, v[3]);
    const double m = edge_edge_mollifier(a0, a1, b0, b1, c.mollifier_threshold);
    const Vector12d dm = edge_edge_mollifier_gradient(a0, a1, b0, b1, c.mollifier_threshold);
    const Matrix12d ddm = edge_edge_mollifier_hessian(a0, a1, b0, b1, c.mollifier_threshold);
    // ∇(m b) = m ∇b + b ∇m, ∇²(m b) = m ∇²b + ∇m ∇bᵀ + ∇b ∇mᵀ + b ∇²m.
    const Matrix12d cross = dm * gradient.transpose();
    hessian = m * hessian + cross + cross.transpose() + b * ddm;
    gradient = m * gradient + b * dm;
  }
  gradient *= c.multiplicity;
  hessian *= c.multiplicity;
  // Distances (and the mollifier) do not see a common translation of the stencil.
  if (project) project_translation_invariant_to_psd(hessian, c.vertex_count());
  // Exactly symmetric (the blocks above and the projection's V D Vᵀ agree only to rounding),
  // so that both triangles of the assembled matrix carry the same values.
  hessian = 0.5 * (hessian + hessian.transpose()).eval();
}

}  // namespace modalfold
