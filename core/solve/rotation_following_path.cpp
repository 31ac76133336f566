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

/// A face's displacement gradient G under the step: it maps the face's edges to the step's
/// edge displacements and its normal n to the normal's first-order change −Gᵀn restricted to
/// the plane.
Eigen::Matrix3d face_gradient(const Eigen::Matrix3d& corners, const Eigen::Matrix3d& steps) {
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
  return moved * inverse;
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

RotationFollowingPath::Step RotationFollowingPath::along(const Eigen::VectorXd& x,
                                                         const Eigen::VectorXd& p) const {
  return Step(*this, x, p);
}

void RotationFollowingPath::positions(const Eigen::VectorXd& x, const Eigen::VectorXd& p,
                                      double alpha, Eigen::VectorXd& out) const {
  along(x, p).positions(alpha, out);
}

RotationFollowingPath::Step::Step(const RotationFollowingPath& path, const Eigen::VectorXd& x,
                                  const Eigen::VectorXd& p)
    : path_(&path), x_(x), p_(p), faces_(path.faces_.rows()) {
  const Eigen::MatrixX3i& faces = path.faces_;
  for (int f = 0; f < faces.rows(); ++f) {
    Eigen::Matrix3d corners, steps;
    for (int c = 0; c < 3; ++c) {
      corners.col(c) = x.segment<3>(3 * faces(f, c));
      steps.col(c) = p.segment<3>(3 * faces(f, c));
    }
    const Eigen::Matrix3d gradient = face_gradient(corners, steps);
    const Eigen::Matrix3d skew = 0.5 * (gradient - gradient.transpose());
    const Eigen::Vector3d omega(skew(2, 1), skew(0, 2), skew(1, 0));
    FaceMotion& motion = faces_[f];
    motion.rate = omega.norm();
    if (motion.rate > 0.0) motion.axis = omega.normalized();
    motion.stretch = 0.5 * (gradient + gradient.transpose());
    for (int e = 0; e < 3; ++e) {
      const int i = faces(f, kEdges[e][0]), j = faces(f, kEdges[e][1]);
      motion.edges[e] = x.segment<3>(3 * j) - x.segment<3>(3 * i);
    }
  }
}

void RotationFollowingPath::Step::positions(double alpha, Eigen::VectorXd& out) const {
  const RotationFollowingPath& path = *path_;
  const auto& unknown = path.unknown_;
  out = x_ + alpha * p_;
  std::array<Eigen::VectorXd, 3> rhs;
  for (int axis = 0; axis < 3; ++axis) {
    rhs[axis] = Eigen::VectorXd::Zero(path.factor_[axis].rows());
    for (int v = 0; v < path.vertex_count_; ++v)
      if (unknown[axis][v] >= 0) rhs[axis][unknown[axis][v]] = kAnchorWeight * out[3 * v + axis];
  }
  for (int f = 0; f < path.faces_.rows(); ++f) {
    const FaceMotion& motion = faces_[f];
    // exp(αW)(I + αS): the face's edges turned by its rotation, stretched by its stretch.
    const double angle = alpha * motion.rate;
    const Eigen::Matrix3d rotation = angle > 0.0
                                         ? Eigen::AngleAxisd(angle, motion.axis).toRotationMatrix()
                                         : Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d map = rotation * (Eigen::Matrix3d::Identity() + alpha * motion.stretch);
    for (int e = 0; e < 3; ++e) {
      const int i = path.faces_(f, kEdges[e][0]), j = path.faces_(f, kEdges[e][1]);
      // The edge i→j wants x'_j − x'_i = target; fixed ends contribute their known value.
      const Eigen::Vector3d target = map * motion.edges[e];
      for (int axis = 0; axis < 3; ++axis) {
        const int a = unknown[axis][i], b = unknown[axis][j];
        if (a >= 0) rhs[axis][a] -= target[axis] - (b >= 0 ? 0.0 : out[3 * j + axis]);
        if (b >= 0) rhs[axis][b] += target[axis] + (a >= 0 ? 0.0 : out[3 * i + axis]);
      }
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::VectorXd solution = path.factor_[axis].solve(rhs[axis]);
    for (int v = 0; v < path.vertex_count_; ++v)
      if (unknown[axis][v] >= 0) out[3 * v + axis] = solution[unknown[axis][v]];
  }
}

}  // namespace modalfold
