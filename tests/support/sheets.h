#pragma once
/// Sheets the tests share: the paper's material on generated or example meshes.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_generators.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/mesh_validation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"

namespace modalfold::testing {

inline IsotropicMaterial paper_material(double thickness = 1e-3) {
  return IsotropicMaterial{4e6, 0.2, thickness, 500.0};
}

inline TriangleMesh square_mesh(int cells,
                                TriangulationPattern pattern = TriangulationPattern::kUniform,
                                double size = 0.2) {
  auto mesh = rectangle_sheet(size, size, cells, cells, pattern);
  EXPECT_TRUE(mesh.ok()) << mesh.status().to_string();
  return *mesh;
}

/// One triangle with legs `side` along x and y: no hinge.
inline TriangleMesh single_triangle(double side) {
  TriangleMesh mesh;
  mesh.vertices.resize(3, 3);
  mesh.vertices << 0, 0, 0, side, 0, 0, 0, side, 0;
  mesh.faces.resize(1, 3);
  mesh.faces << 0, 1, 2;
  return mesh;
}

/// A `side` × `side` square in the xy plane as two triangles sharing its diagonal: one hinge.
inline TriangleMesh two_triangle_square(double side) {
  TriangleMesh mesh;
  mesh.vertices.resize(4, 3);
  mesh.vertices << 0, 0, 0, side, 0, 0, side, side, 0, 0, side, 0;
  mesh.faces.resize(2, 3);
  mesh.faces << 0, 1, 2, 0, 2, 3;
  return mesh;
}

inline TriangleMesh example_mesh(const std::string& name) {
  auto mesh = read_mesh(std::string(MODALFOLD_EXAMPLES_DIR) + "/meshes/" + name);
  EXPECT_TRUE(mesh.ok()) << mesh.status().to_string();
  auto report = validate_mesh(*mesh);
  EXPECT_TRUE(report.ok()) << report.status().to_string();
  return *mesh;
}

inline Sheet make_sheet(TriangleMesh mesh, Material material = paper_material(),
                        BendingModel bending = BendingModel::kHinge) {
  SheetSpec spec;
  spec.mesh = std::move(mesh);
  spec.material = material;
  spec.bending = bending;
  auto sheet = Sheet::create(std::move(spec));
  EXPECT_TRUE(sheet.ok()) << sheet.status().to_string();
  return std::move(sheet).value();
}

/// The `count` lowest modes (lumped mass), expected to converge.
inline LinearModes modes_of(const Sheet& sheet, int count) {
  ModeOptions options;
  options.count = count;
  auto modes = compute_linear_modes(sheet, options);
  EXPECT_TRUE(modes.ok()) << modes.status().to_string();
  return modes.ok() ? *modes : LinearModes{};
}

/// A fold along one mode (weight 1) to `degrees` of linearised fold angle in `steps` steps.
inline ExtrapolationRequest one_mode_fold(int mode, double degrees, int steps) {
  ExtrapolationRequest request;
  request.modes = {{mode, 1.0}};
  request.max_linearised_fold_angle_deg = degrees;
  request.steps = steps;
  return request;
}

/// Squared M-norm share of `u` in the span of the M-orthogonal modes `columns` of `a`: 1 when
/// those modes hold u.
inline double share_in_modes(const LinearModes& a, const std::vector<int>& columns,
                             const Eigen::VectorXd& u, const Eigen::VectorXd& mass) {
  double captured = 0.0;
  for (int j : columns) {
    const Eigen::VectorXd v = a.vectors.col(j);
    const double p = v.dot(mass.cwiseProduct(u));
    captured += p * p / v.dot(mass.cwiseProduct(v));
  }
  return captured / u.dot(mass.cwiseProduct(u));
}

/// Squared M-norm share of mode i of `b` that lies in the eigenspace of `a` at the same
/// eigenvalue (the modes of `a` within `cluster` relative of it): 1 when a holds that mode.
inline double share_in_eigenspace(const LinearModes& a, const LinearModes& b, int i,
                                  const Eigen::VectorXd& mass, double cluster) {
  std::vector<int> columns;
  for (int j = 0; j < a.eigenvalues.size(); ++j) {
    if (std::abs(a.eigenvalues[j] - b.eigenvalues[i]) <= cluster * std::abs(b.eigenvalues[i]))
      columns.push_back(j);
  }
  return share_in_modes(a, columns, b.vectors.col(i), mass);
}

/// Reference positions with their centroid at the origin.
inline Eigen::VectorXd centred_reference(const Sheet& sheet) {
  Eigen::VectorXd x = sheet.reference_positions();
  const Eigen::Index n = x.size() / 3;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (Eigen::Index v = 0; v < n; ++v) c += x.segment<3>(3 * v);
  c /= static_cast<double>(n);
  for (Eigen::Index v = 0; v < n; ++v) x.segment<3>(3 * v) -= c;
  return x;
}

}  // namespace modalfold::testing
