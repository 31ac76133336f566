#pragma once
/// The active set of self-contact and its barrier terms (kernels: local energy, gradient and
/// PSD-projected Hessian of one constraint; assembly into global vectors is in
/// self_contact_potential.cpp).
///
/// Every candidate pair closer than d̂ becomes a constraint on its closest features, IPC's
/// standard treatment of duplicates: a point–triangle pair whose closest feature is an edge
/// or a vertex becomes a point–edge or point–point constraint, and so does an edge–edge pair
/// whose closest features include an endpoint; identical constraints coming from different
/// pairs (a point near an edge shared by two triangles, a point near a vertex of its fan, the
/// same point–edge from a point–triangle and an edge–edge pair) are merged and counted with
/// their multiplicity. The energy is therefore exactly Σ over candidate pairs of the barrier
/// of each pair's distance — continuous as closest features change — evaluated once per
/// distinct constraint. Edge–edge pairs within the mollifier's range (|ea × eb|² < ε) stay
/// whole edge–edge constraints, m(x) b(d²) with the distance's own case analysis, so that the
/// mollifier covers them wherever the parallel-case switch happens.
///
/// Stencils and DOF order: vertex–vertex [v0 v1], edge–vertex [v e0 e1], face–vertex
/// [v t0 t1 t2], edge–edge [ea0 ea1 eb0 eb1]; local vectors are 12 long with the unused tail
/// zero.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/contact/broad_phase/broad_phase.h"
#include "core/contact/distance/edge_edge_distance.h"
#include "core/contact/distance/point_triangle_distance.h"
#include "core/energy/stencil_types.h"

namespace modalfold {

enum class ContactKind { kVertexVertex, kEdgeVertex, kFaceVertex, kEdgeEdge };

struct ContactConstraint {
  ContactKind kind = ContactKind::kFaceVertex;
  std::array<int, 4> vertices{-1, -1, -1, -1};
  int multiplicity = 1;
  /// Edge–edge only: mollifier threshold ε when mollified, 0 for a plain line–line term.
  double mollifier_threshold = 0.0;

  int vertex_count() const;
};

/// The constraint on the closest features of a point–triangle pair whose distance has case
/// `type`: point–point, point–edge or point–face (edge and vertex indices sorted).
ContactConstraint point_triangle_constraint(int vertex, const std::array<int, 3>& triangle,
                                            PointTriangleDistanceType type);

/// The constraint on the closest features of an edge–edge pair whose distance has case `type`
/// (not mollified): point–point, point–edge or the whole edge–edge.
ContactConstraint edge_edge_constraint(const std::array<int, 2>& a, const std::array<int, 2>& b,
                                       EdgeEdgeDistanceType type);

/// The constraints sorted by kind and vertices, identical ones merged into one whose
/// multiplicity counts them.
std::vector<ContactConstraint> merge_duplicate_constraints(
    std::vector<ContactConstraint> constraints);

/// Builds the constraints of the candidates at x with squared distance below s_hat = d̂².
/// `edge_mollifier_threshold[e0][e1]` is computed from the rest lengths: pass the squared
/// rest length of every edge. Also returns the smallest distance over all candidates
/// (infinity if none). Deterministic order (sorted by kind and vertices).
std::vector<ContactConstraint> build_contact_constraints(
    const ContactMesh& mesh, const ContactCandidates& candidates, const Eigen::VectorXd& x,
    double s_hat, const std::vector<double>& rest_edge_length2, double& min_distance);

/// Squared distance of a constraint at x (its own case: point–point, point–line,
/// point–plane, line–line, or the edge–edge case analysis when mollified).
double constraint_distance2(const ContactConstraint& c, const Eigen::VectorXd& x);

/// multiplicity · m · b(d²; ŝ) without κ; +∞ if d² <= 0.
double constraint_barrier(const ContactConstraint& c, const Eigen::VectorXd& x, double s_hat);

/// Gradient of constraint_barrier in the constraint's local DOFs (12, zero tail): the same
/// values as constraint_barrier_derivatives', without the Hessian's work.
void constraint_barrier_gradient(const ContactConstraint& c, const Eigen::VectorXd& x, double s_hat,
                                 Vector12d& gradient);

/// Gradient and Hessian of constraint_barrier in the constraint's local DOFs (12, zero tail);
/// with `project`, the Hessian is clamped to its PSD part (per constraint).
void constraint_barrier_derivatives(const ContactConstraint& c, const Eigen::VectorXd& x,
                                    double s_hat, bool project, Vector12d& gradient,
                                    Matrix12d& hessian);

}  // namespace modalfold
