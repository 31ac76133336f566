#include "core/solve/rotation_following_path.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

#include "core/mesh/triangle_mesh.h"
#include "core/model/dof_map.h"

namespace modalfold {
namespace {

/// Weight of the pull of each free vertex toward the straight path's point, relative to one
/// edge's: it makes the fit definite on axes with no fixed DOF (a free translation) while
/// moving the answer by a relative 1e-9 of the fitted edges at most.
constexpr double kAnchorWeight = 1e-9;

/// The three edges of a face, as (from, to) corner indices.
constexpr int kEdges[3][2] = {{0, 1}, {1, 2}, {2, 0}};

/// exp(αW)(I + αS) for a face: G maps its edges to the step's edge displacements and its
/// normal n to the normal's first-order change −Gᵀn restricted to the plane.
Eigen::Matrix3d face_map(const Eigen::Matrix3d& corners, const Eigen::Matrix3d& steps,
                         double alpha) {
  Eigen::Matrix3d frame;
  frame.col(0) = corners.col(1) - corners.col(0);
  frame.col(1) = corners.col(2) - corners.col(0);
  const Eigen::Vector3d normal = frame.col(0).cross(frame.col(1)).normalized();
  frame.col(2) = normal;
  Eigen::Matrix3d moved = Eigen::Matrix3d::Zero();
  moved.col(0) = steps.col(1) - steps.col(0);
  moved.col(1) = steps.col(2) - steps.col(0);
  const Eigen::Matrix3d inverse = frame.inverse();
  const Eigen::Matrix3d in_plane = moved * inverse;
  moved.col(2) = -in_plane.transpose() * normal;
  const Eigen::Matrix3d gradient = moved * inverse;
  const Eigen::Matrix3d skew = 0.5 * (gradient - gradient.transpose());
  const Eigen::Vector3d omega(skew(2, 1), skew(0, 2), skew(1, 0));
  const double angle = alpha * omega.norm();
  const Eigen::Matrix3d rotation =
      angle > 0.0 ? Eigen::AngleAxisd(angle, omega.normalized()).toRotationMatrix()
                  : Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d stretch = 0.5 * (gradient + gradient.transpose());
  return rotation * (Eigen::Matrix3d::Identity() + alpha * stretch);
}

}  // namespace

RotationFollowingPath::RotationFollowingPath(const TriangleMesh& mesh, const DofMap& dofs)
    : faces_(mesh.faces), vertex_count_(mesh.vertex_count()) {
  usable_ =
      !dofs.has_identified_dofs() && !dofs.is_weighted() && dofs.dof_count() == 3 * vertex_count_;
  if (!usable_) return;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<int>& unknown = unknown_[axis];
    unknown.assign(vertex_count_, -1);
    int count = 0;
    for (int v = 0; v < vertex_count_; ++v)
      if (dofs.reduced_index(3 * v + axis) >= 0) unknown[v] = count++;
    std::vector<Eigen::Triplet<double>> entries;
    for (int v = 0; v < vertex_count_; ++v)
      if (unknown[v] >= 0) entries.emplace_back(unknown[v], unknown[v], kAnchorWeight);
    for (int f = 0; f < faces_.rows(); ++f) {
      for (const auto& edge : kEdges) {
        const int a = unknown[faces_(f, edge[0])];
        const int b = unknown[faces_(f, edge[1])];
        if (a >= 0) entries.emplace_back(a, a, 1.0);
        if (b >= 0) entries.emplace_back(b, b, 1.0);
        if (a >= 0 && b >= 0) {
          entries.emplace_back(a, b, -1.0);
          entries.emplace_back(b, a, -1.0);
        }
      }
    }
    Eigen::SparseMatrix<double> laplacian(count, count);
    laplacian.setFromTriplets(entries.begin(), entries.end());
    factor_[axis].compute(laplacian);
    usable_ = usable_ && factor_[axis].info() == Eigen::Success;
  }
}

void RotationFollowingPath::positions(const Eigen::VectorXd& x, const Eigen::VectorXd& p,
                                      double alpha, Eigen::VectorXd& out) const {
  out = x + alpha * p;
  std::array<Eigen::VectorXd, 3> rhs;
  for (int axis = 0; axis < 3; ++axis) {
    rhs[axis] = Eigen::VectorXd::Zero(factor_[axis].rows());
    for (int v = 0; v < vertex_count_; ++v)
      if (unknown_[axis][v] >= 0) rhs[axis][unknown_[axis][v]] = kAnchorWeight * out[3 * v + axis];
  }
  for (int f = 0; f < faces_.rows(); ++f) {
    Eigen::Matrix3d corners, steps;
    for (int c = 0; c < 3; ++c) {
      corners.col(c) = x.segment<3>(3 * faces_(f, c));
      steps.col(c) = p.segment<3>(3 * faces_(f, c));
    }
    const Eigen::Matrix3d map = face_map(corners, steps, alpha);
    for (const auto& edge : kEdges) {
      const int i = faces_(f, edge[0]), j = faces_(f, edge[1]);
      // The edge i→j wants x'_j − x'_i = target; fixed ends contribute their known value.
      const Eigen::Vector3d target = map * (x.segment<3>(3 * j) - x.segment<3>(3 * i));
      for (int axis = 0; axis < 3; ++axis) {
        const int a = unknown_[axis][i], b = unknown_[axis][j];
        if (a >= 0) rhs[axis][a] -= target[axis] - (b >= 0 ? 0.0 : out[3 * j + axis]);
        if (b >= 0) rhs[axis][b] += target[axis] + (a >= 0 ? 0.0 : out[3 * i + axis]);
      }
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::VectorXd solution = factor_[axis].solve(rhs[axis]);
    for (int v = 0; v < vertex_count_; ++v)
      if (unknown_[axis][v] >= 0) out[3 * v + axis] = solution[unknown_[axis][v]];
  }
}

}  // namespace modalfold
