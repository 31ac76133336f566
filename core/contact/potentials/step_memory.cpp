#include "core/contact/potentials/step_memory.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace modalfold {

namespace {

/// Largest vertex distance of the displacement d from s dx, s the projection of d on dx
/// (clamped to [0, 1]: a point of the path x + t dx, relative to x).
double offset_from_step(const Eigen::VectorXd& d, const Eigen::VectorXd& dx) {
  const double dx2 = dx.squaredNorm();
  const double s = dx2 > 0.0 ? std::clamp(d.dot(dx) / dx2, 0.0, 1.0) : 0.0;
  double offset2 = 0.0;
  for (Eigen::Index v = 0; v < d.size() / 3; ++v) {
    offset2 = std::max(offset2, (d.segment<3>(3 * v) - s * dx.segment<3>(3 * v)).squaredNorm());
  }
  return std::sqrt(offset2);
}

}  // namespace

double offset_from_path(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                        const Eigen::VectorXd& y) {
  return offset_from_step(y - x, dx);
}

bool on_path(const Eigen::VectorXd& x, const Eigen::VectorXd& dx, const Eigen::VectorXd& y,
             double slack) {
  return y.size() == x.size() && 2.0 * offset_from_path(x, dx, y) < slack;
}

void ContactStepMemory::remember_path(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                                      double inflation, ContactCandidates candidates) {
  path_.valid = true;
  path_.x = x;
  path_.dx = dx;
  path_.inflation = inflation;
  path_.candidates = std::move(candidates);
}

double ContactStepMemory::path_coverage(const Eigen::VectorXd& y) const {
  if (!path_.valid || y.size() != path_.x.size()) return -1.0;
  // A pair left out is farther than the inflation at the path point nearest y; each vertex
  // of y is within the offset of that point.
  return path_.inflation - 2.0 * offset_from_path(path_.x, path_.dx, y);
}

double ContactStepMemory::segment_coverage(const Eigen::VectorXd& x,
                                           const Eigen::VectorXd& dx) const {
  if (!path_.valid || x.size() != path_.x.size() || dx.size() != x.size() || x != path_.x)
    return -1.0;
  // The segment's point at t is within t |dxᵥ − s dx_pathᵥ| of the path's point at s t, with
  // s the segment's projection on the path (clamped, so that s t stays on it).
  return path_.inflation - 2.0 * offset_from_step(dx, path_.dx);
}

void ContactStepMemory::remember_certified_step(const Eigen::VectorXd& x,
                                                const Eigen::VectorXd& dx) {
  certified_ = {true, x, dx};
}

bool ContactStepMemory::on_certified_step(const Eigen::VectorXd& y, double slack) const {
  return certified_.valid && on_path(certified_.x, certified_.dx, y, slack);
}

void ContactStepMemory::remember_held_step(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                                           int build) {
  held_ = {true, x, dx};
  held_build_ = build;
}

bool ContactStepMemory::on_held_step(const Eigen::VectorXd& y, double slack, int build) const {
  return held_.valid && held_build_ == build && on_path(held_.x, held_.dx, y, slack);
}

}  // namespace modalfold
