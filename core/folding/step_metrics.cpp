#include "core/folding/step_metrics.h"

#include <numbers>

#include "core/model/sheet.h"

namespace modalfold {

Eigen::VectorXd centred(const Eigen::VectorXd& x) {
  const Eigen::Index n = x.size() / 3;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (Eigen::Index v = 0; v < n; ++v) centroid += x.segment<3>(3 * v);
  centroid /= static_cast<double>(n);
  Eigen::VectorXd y = x;
  for (Eigen::Index v = 0; v < n; ++v) y.segment<3>(3 * v) -= centroid;
  return y;
}

double max_fold_angle_deg(const Sheet& sheet, const Eigen::VectorXd& x) {
  const Eigen::VectorXd angles = sheet.hinge_angles(x);
  return angles.size() ? angles.cwiseAbs().maxCoeff() * 180.0 / std::numbers::pi : 0.0;
}

void fill_step_metrics(const Sheet& sheet, const Eigen::VectorXd& x,
                       const Eigen::VectorXd& rest_strains, bool keep_positions,
                       StepRecord& record) {
  record.energy = sheet.energy(x, rest_strains);
  const Eigen::VectorXd strain = sheet.face_in_plane_strain(x);
  record.max_in_plane_strain = strain.size() ? strain.maxCoeff() : 0.0;
  const Eigen::VectorXd xc = centred(x);
  record.displacement_norm = (xc - centred(sheet.reference_positions())).norm();
  record.max_fold_angle_deg = max_fold_angle_deg(sheet, x);
  if (keep_positions) record.positions = xc;
  record.lattice_vectors = sheet.lattice_vectors(x);
}

}  // namespace modalfold
