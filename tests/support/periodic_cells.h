#pragma once
/// Periodic square cells the tests share, with a fixed or a free lattice.

#include <Eigen/Core>

#include "core/model/sheet.h"
#include "support/sheets.h"

namespace modalfold::testing {

/// A size × size cell of cells × cells quads with lattice vectors (size, 0, 0), (0, size, 0),
/// all turned by `rotation`.
inline Sheet periodic_cell(int cells, double size, bool free_lattice,
                           BendingModel bending = BendingModel::kHinge,
                           const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity(),
                           TriangulationPattern pattern = TriangulationPattern::kUniform) {
  SheetSpec spec;
  spec.mesh = square_mesh(cells, pattern, size);
  spec.mesh.vertices = spec.mesh.vertices * rotation.transpose();
  spec.material = paper_material();
  spec.bending = bending;
  PeriodicBoundary periodic;
  periodic.lattice_vector_0 = rotation * Eigen::Vector3d(size, 0, 0);
  periodic.lattice_vector_1 = rotation * Eigen::Vector3d(0, size, 0);
  periodic.free_lattice = free_lattice;
  spec.boundary.periodic = periodic;
  auto sheet = Sheet::create(std::move(spec));
  EXPECT_TRUE(sheet.ok()) << sheet.status().to_string();
  return std::move(sheet).value();
}

}  // namespace modalfold::testing
