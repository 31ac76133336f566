#include "core/model/sheet_building.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/model/sheet.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

TEST(SheetBuilding, MeanEdgeLengthOfTheTwoTriangleSquare) {
  const TriangleMesh mesh = testing::two_triangle_square(0.1);
  const MeshTopology topology = build_topology(mesh);
  // Four sides of 0.1 and one diagonal of 0.1 √2.
  EXPECT_NEAR(mean_rest_edge_length(mesh, topology), 0.1 * (4.0 + std::sqrt(2.0)) / 5.0, 1e-15);
}

TEST(SheetBuilding, MembraneStepGivesEveryFaceAnElementAndLumpsTheMassEvenly) {
  const TriangleMesh mesh = testing::square_mesh(4);
  const auto material = derive_constants(testing::paper_material());
  ASSERT_TRUE(material.ok());
  SheetElements elements;
  Eigen::VectorXd lumped_mass = Eigen::VectorXd::Zero(3 * mesh.vertex_count());
  add_membrane_elements(mesh, *material, elements, lumped_mass);
  ASSERT_EQ(static_cast<int>(elements.membrane.size()), mesh.face_count());
  ASSERT_EQ(elements.face_frames.size(), elements.membrane.size());
  double area = 0.0;
  for (const MembraneElement& e : elements.membrane) area += e.rest.area;
  EXPECT_NEAR(area, 0.04, 1e-15);  // the 0.2 m square
  // Each DOF of a vertex carries the vertex's mass; all of them sum to 3 ρ h A.
  EXPECT_NEAR(lumped_mass.sum(), 3.0 * 500.0 * 1e-3 * 0.04, 1e-15);
}

TEST(SheetBuilding, StepsRebuildWhatSheetCreateHolds) {
  const Sheet sheet = testing::make_sheet(testing::square_mesh(4), testing::paper_material(),
                                          BendingModel::kShapeOperator);
  const TriangleMesh& mesh = sheet.mesh();
  const auto boundary =
      setup_boundary(mesh, sheet.topology(), sheet.spec().boundary, sheet.mean_edge_length());
  ASSERT_TRUE(boundary.ok()) << boundary.status().to_string();
  SheetElements elements;
  elements.vertex_count = mesh.vertex_count();
  elements.images = boundary->images;
  Eigen::VectorXd lumped_mass = Eigen::VectorXd::Zero(sheet.dof_count());
  add_membrane_elements(mesh, sheet.material(), elements, lumped_mass);
  add_hinge_elements(mesh, sheet.topology(), sheet.material(), *boundary, elements);
  add_shape_operator_elements(mesh, sheet.material(), *boundary, elements);
  EXPECT_EQ(lumped_mass, sheet.lumped_mass());
  EXPECT_EQ(elements.hinges.size(), sheet.topology().hinges.size());
  EXPECT_EQ(static_cast<int>(elements.shape_operators.size()), mesh.face_count());
  EXPECT_EQ(mean_rest_edge_length(mesh, sheet.topology()), sheet.mean_edge_length());
  EXPECT_EQ(shape_operator_strains(elements, sheet.reference_positions()),
            sheet.reference_rest_strains());
}

}  // namespace
}  // namespace modalfold
