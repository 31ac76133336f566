#include "core/contact/potentials/mirror_plane_contact.h"

#include <algorithm>
#include <limits>

#include "core/contact/potentials/barrier.h"
#include "core/model/sheet.h"

namespace modalfold {

MirrorPlaneContact::MirrorPlaneContact(const Sheet& sheet) {
  const Eigen::VectorXd& X = sheet.reference_positions();
  std::vector<bool> fixed(static_cast<size_t>(sheet.dof_count()), false);
  for (const int dof : sheet.fixed_dofs()) fixed[static_cast<size_t>(dof)] = true;
  for (const MirrorPlane& plane : sheet.spec().boundary.mirror_planes) {
    Eigen::Vector3d normal = plane.normal.normalized();
    int axis = 0;
    normal.cwiseAbs().maxCoeff(&axis);
    // The sheet lies on one side (Sheet::create checked it): the side of its farthest vertex.
    double farthest = 0.0;
    for (int v = 0; v < sheet.vertex_count(); ++v) {
      const double g = normal.dot(X.segment<3>(3 * v) - plane.point);
      if (std::abs(g) > std::abs(farthest)) farthest = g;
    }
    if (farthest < 0.0) normal = -normal;
    const double offset = normal.dot(plane.point);
    for (int v = 0; v < sheet.vertex_count(); ++v) {
      if (fixed[static_cast<size_t>(3 * v + axis)]) continue;  // held on the plane
      gaps_.push_back(Gap{v, normal, offset});
    }
  }
}

double MirrorPlaneContact::min_gap(const Eigen::VectorXd& x) const {
  double g = std::numeric_limits<double>::infinity();
  for (const Gap& gap : gaps_) g = std::min(g, gap.at(x));
  return g;
}

double MirrorPlaneContact::energy(const Eigen::VectorXd& x, double s_hat) const {
  double sum = 0.0;
  for (const Gap& gap : gaps_) {
    const double g = gap.at(x);
    if (g <= 0.0) return std::numeric_limits<double>::infinity();
    sum += barrier(g * g, s_hat);
  }
  return sum;
}

void MirrorPlaneContact::add_derivatives(const Eigen::VectorXd& x, double s_hat, double scale,
                                         bool project, Eigen::VectorXd& gradient,
                                         std::vector<Eigen::Triplet<double>>& hessian) const {
  for (const Gap& gap : gaps_) {
    const double g = gap.at(x);
    const double s = g * g;
    if (g <= 0.0 || s >= s_hat) continue;
    const double b1 = barrier_first_derivative(s, s_hat);
    const double b2 = barrier_second_derivative(s, s_hat);
    gradient.segment<3>(3 * gap.vertex) += scale * 2.0 * g * b1 * gap.normal;
    double curvature = 4.0 * s * b2 + 2.0 * b1;
    if (project) curvature = std::max(curvature, 0.0);
    for (int a = 0; a < 3; ++a) {
      for (int b = a; b < 3; ++b) {
        hessian.emplace_back(3 * gap.vertex + a, 3 * gap.vertex + b,
                             scale * curvature * gap.normal[a] * gap.normal[b]);
      }
    }
  }
}

void MirrorPlaneContact::add_gradient(const Eigen::VectorXd& x, double s_hat, double scale,
                                      Eigen::VectorXd& gradient) const {
  for (const Gap& gap : gaps_) {
    const double g = gap.at(x);
    const double s = g * g;
    if (g <= 0.0 || s >= s_hat) continue;
    gradient.segment<3>(3 * gap.vertex) +=
        scale * 2.0 * g * barrier_first_derivative(s, s_hat) * gap.normal;
  }
}

double MirrorPlaneContact::time_of_impact(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                                          double xi) const {
  double t = 1.0;
  for (const Gap& gap : gaps_) {
    const double g = gap.at(x) - xi;
    if (g <= 0.0) return 0.0;
    const double rate = gap.normal.dot(dx.segment<3>(3 * gap.vertex));
    if (g + rate < 0.0) t = std::min(t, g / -rate);
  }
  return t;
}

}  // namespace modalfold
