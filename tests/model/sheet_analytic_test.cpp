#include <gtest/gtest.h>

#include <cmath>

#include "core/energy/shape_operator_bending.h"
#include "core/model/sheet_elements.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::make_sheet;
using testing::paper_material;
using testing::square_mesh;

/// The flat sheet (x, y, 0) wrapped onto a cylinder of radius R with its axis along y:
/// curvature 1/R across x, 0 along the axis.
Eigen::VectorXd on_cylinder(const Sheet& sheet, double radius) {
  Eigen::VectorXd x = sheet.reference_positions();
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    const double s = x[3 * v];
    x[3 * v] = radius * std::sin(s / radius);
    x[3 * v + 2] = radius * (1.0 - std::cos(s / radius));
  }
  return x;
}

double bending_stiffness(const IsotropicMaterial& m) {
  return m.youngs_modulus * std::pow(m.thickness, 3) /
         (24.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
}

TEST(SheetAnalytic, EquibiaxialStretchOfExampleSquare) {
  // docs/model.md#membrane: 1 % equibiaxial stretch of square20x20 gives 2.020050e-2 J.
  const Sheet sheet = make_sheet(testing::example_mesh("square20x20.obj"));
  const double energy =
      sheet.energy(1.01 * sheet.reference_positions(), sheet.reference_rest_strains()).membrane;
  EXPECT_NEAR(energy, 2.020050e-2, 0.5e-7);
  // And the closed form A h Y eps² / (1 − nu), eps = (1.01² − 1)/2.
  const double eps = 0.5 * (1.01 * 1.01 - 1.0);
  EXPECT_NEAR(energy, 0.04 * 1e-3 * 4e6 * eps * eps / 0.8, 1e-12 * energy);
}

TEST(SheetAnalytic, HingeCylinderIsThreeNMinusOneOverNTimesContinuum) {
  const IsotropicMaterial material = paper_material();
  for (int cells : {10, 20, 40}) {
    const Sheet sheet = make_sheet(square_mesh(cells), material);
    for (double radius : {0.5, 0.1}) {
      const double energy =
          sheet.energy(on_cylinder(sheet, radius), sheet.reference_rest_strains()).bending;
      const double continuum = bending_stiffness(material) * 0.04 / (radius * radius);
      EXPECT_NEAR(energy / continuum, 3.0 * (cells - 1) / cells, 1e-9) << cells << " " << radius;
    }
  }
}

TEST(SheetAnalytic, HingeCylinderDependsOnBendDirectionOnUniformGrid) {
  // Bent along the diagonal the hinge model counts other edges: the mesh dependence of §2.2.
  const IsotropicMaterial material = paper_material();
  const Sheet sheet = make_sheet(square_mesh(20), material);
  const double radius = 0.5;
  Eigen::VectorXd x = sheet.reference_positions();
  const double c = std::sqrt(0.5);
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    const double s = c * (x[3 * v] + x[3 * v + 1]), t = c * (x[3 * v + 1] - x[3 * v]);
    const double bent = radius * std::sin(s / radius);
    x[3 * v] = c * (bent - t);
    x[3 * v + 1] = c * (bent + t);
    x[3 * v + 2] = radius * (1.0 - std::cos(s / radius));
  }
  const double energy = sheet.energy(x, sheet.reference_rest_strains()).bending;
  const double continuum = bending_stiffness(material) * 0.04 / (radius * radius);
  EXPECT_GT(std::abs(energy / continuum - 2.85), 0.1);
}

TEST(SheetAnalytic, ShapeOperatorCylinderCurvatureAndPlateEnergyConverge) {
  const IsotropicMaterial material = paper_material();
  const double radius = 0.3;
  const double D = material.youngs_modulus * std::pow(material.thickness, 3) /
                   (12.0 * (1.0 - material.poisson_ratio * material.poisson_ratio));
  const double plate = 0.5 * D * 0.04 / (radius * radius);
  double previous_error = 1.0;
  for (int cells : {10, 20, 40}) {
    const Sheet sheet = make_sheet(square_mesh(cells), material, BendingModel::kShapeOperator);
    const Eigen::VectorXd x = on_cylinder(sheet, radius);
    // Interior triangles (full stencil): curvature 1/R across the axis, 0 along it.
    const auto& elements = sheet.elements().shape_operators;
    double worst = 0.0;
    for (const auto& e : elements) {
      if (!(e.rest.has_flap[0] && e.rest.has_flap[1] && e.rest.has_flap[2])) continue;
      Vector18d local = Vector18d::Zero();
      for (int k = 0; k < 6; ++k) local.segment<3>(3 * k) = x.segment<3>(3 * e.vertices[k]);
      const Eigen::Vector3d S = shape_operator(local, e.rest);
      worst = std::max(worst, std::abs(std::abs(S[0]) * radius - 1.0) + std::abs(S[1]) * radius +
                                  std::abs(S[2]) * radius);
    }
    EXPECT_LT(worst, 1e-2) << cells;
    const double error =
        std::abs(sheet.energy(x, sheet.reference_rest_strains()).bending / plate - 1.0);
    EXPECT_LT(error, previous_error) << cells;
    previous_error = error;
  }
  EXPECT_LT(previous_error, 0.06);
}

TEST(SheetAnalytic, OrthotropicMaterialRequiresShapeOperators) {
  SheetSpec spec;
  spec.mesh = square_mesh(2);
  spec.material = OrthotropicMaterial{};
  spec.bending = BendingModel::kHinge;
  const auto sheet = Sheet::create(spec);
  ASSERT_FALSE(sheet.ok());
  EXPECT_EQ(sheet.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(sheet.status().message().find("shape_operator"), std::string::npos);
}

TEST(SheetAnalytic, MaterialScalesBeyondDoublePrecisionAreBadInputNamingWhich) {
  struct Case {
    IsotropicMaterial material;
    const char* quantity;
  };
  for (const Case& c : {Case{{1e300, 0.2, 1e-3, 500.0}, "membrane stiffness"},
                        Case{{1e-300, 0.2, 1e-3, 500.0}, "membrane stiffness"},
                        Case{{4e6, 0.2, 1e-3, 1e-300}, "vertex mass"},
                        Case{{1e90, 0.2, 1e-3, 1e-20}, "stiffness-to-mass"}}) {
    SheetSpec spec;
    spec.mesh = square_mesh(4);
    spec.material = c.material;
    const auto sheet = Sheet::create(spec);
    ASSERT_FALSE(sheet.ok()) << c.quantity;
    EXPECT_EQ(sheet.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(sheet.status().message().find(c.quantity), std::string::npos)
        << sheet.status().message();
  }
  // A "sheet" thicker than it is wide is no thin sheet (a unit slip: a millimetre sheet on a
  // mesh in kilometres' worth of metres, or the reverse).
  {
    SheetSpec spec;
    spec.mesh = square_mesh(4);
    spec.mesh.vertices *= 1e-3;
    const auto sheet = Sheet::create(spec);
    ASSERT_FALSE(sheet.ok());
    EXPECT_EQ(sheet.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(sheet.status().message().find("material.thickness"), std::string::npos)
        << sheet.status().message();
  }
  // Stiff, soft, light and heavy materials well inside the range still make sheets.
  for (const IsotropicMaterial& m :
       {IsotropicMaterial{1e12, 0.2, 1e-3, 500.0}, IsotropicMaterial{1.0, 0.2, 1e-3, 500.0},
        IsotropicMaterial{4e6, 0.2, 1e-9, 1e-3}, IsotropicMaterial{4e6, 0.2, 1e-3, 2e4}}) {
    SheetSpec spec;
    spec.mesh = square_mesh(4);
    spec.material = m;
    EXPECT_TRUE(Sheet::create(spec).ok())
        << m.youngs_modulus << " " << m.thickness << " " << m.density;
  }
}

TEST(SheetAnalytic, LumpedMassSumsToSheetMass) {
  const Sheet sheet = make_sheet(square_mesh(7));
  EXPECT_NEAR(sheet.lumped_mass().sum() / 3.0, 500.0 * 1e-3 * 0.04, 1e-15);
}

TEST(SheetAnalytic, RigidEliminationFixesSixDofs) {
  const Sheet sheet = make_sheet(square_mesh(6));
  EXPECT_TRUE(sheet.rigid_motion_eliminated());
  EXPECT_EQ(sheet.fixed_dofs().size(), 6u);
}

}  // namespace
}  // namespace modalfold
