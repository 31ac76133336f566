#include "core/modes/strain_space_mode.h"

#include <gtest/gtest.h>

#include "core/model/sheet.h"
#include "support/finite_difference.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

TEST(StrainSpaceMode, IsTheDirectionalDerivativeOfTheRestStrains) {
  auto& rng = testing::test_rng();
  for (BendingModel model : {BendingModel::kHinge, BendingModel::kShapeOperator}) {
    const Sheet sheet =
        testing::make_sheet(testing::square_mesh(5), testing::paper_material(), model);
    Eigen::VectorXd u = testing::random_vector(sheet.dof_count(), 1.0, rng);
    u.normalize();
    const Eigen::VectorXd eps = strain_space_mode(sheet, u);
    ASSERT_EQ(eps.size(), sheet.strain_count());
    // The rest strains of X + t u (measured as the sheet's own strains) change at rate eps.
    const double t = 1e-6;
    auto strains_at = [&](double s) {
      SheetSpec spec = sheet.spec();
      spec.mesh.vertices = unflatten(sheet.reference_positions() + s * u);
      return Sheet::create(spec)->reference_rest_strains();
    };
    const Eigen::VectorXd fd = (strains_at(t) - strains_at(-t)) / (2 * t);
    EXPECT_LT(testing::relative_error(eps, fd, 1e-30), 1e-6);
  }
}

}  // namespace
}  // namespace modalfold
