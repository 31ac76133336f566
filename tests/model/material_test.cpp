#include "core/material/material.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace modalfold {
namespace {

TEST(Material, IsotropicDerivedConstants) {
  const auto c = derive_constants(IsotropicMaterial{4e6, 0.2, 1e-3, 500.0});
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ(c->lame_mu, 4e6 / 2.4);
  EXPECT_DOUBLE_EQ(c->lame_lambda, 4e6 * 0.2 / 0.96);
  EXPECT_DOUBLE_EQ(c->hinge_stiffness, 4e6 * 1e-9 / (24.0 * 0.96));
  // C = 2 mu I + lambda (1 1ᵀ) on the normal block.
  EXPECT_NEAR(c->plane_stress(0, 0), 2 * c->lame_mu + c->lame_lambda, 1e-6);
  EXPECT_NEAR(c->plane_stress(0, 1), c->lame_lambda, 1e-6);
}

struct BadMaterial {
  IsotropicMaterial material;
  const char* field;
};

TEST(Material, RejectsBadIsotropicInputWithFieldAndValue) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const BadMaterial& bad : {BadMaterial{{0.0, 0.2, 1e-3, 500}, "youngs_modulus"},
                                 BadMaterial{{-1.0, 0.2, 1e-3, 500}, "youngs_modulus"},
                                 BadMaterial{{nan, 0.2, 1e-3, 500}, "youngs_modulus"},
                                 BadMaterial{{4e6, 0.5, 1e-3, 500}, "poisson_ratio"},
                                 BadMaterial{{4e6, -1.0, 1e-3, 500}, "poisson_ratio"},
                                 BadMaterial{{4e6, 0.2, 0.0, 500}, "thickness"},
                                 BadMaterial{{4e6, 0.2, 1e-3, -5}, "density"}}) {
    const auto c = derive_constants(bad.material);
    ASSERT_FALSE(c.ok()) << bad.field;
    EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(c.status().message().find(bad.field), std::string::npos) << c.status().message();
    EXPECT_NE(c.status().message().find("got"), std::string::npos);
  }
}

TEST(Material, RejectsUnstableOrthotropic) {
  OrthotropicMaterial m;
  m.youngs_modulus_0 = 1e5;
  m.youngs_modulus_1 = 4e6;
  m.poisson_ratio_01 = 0.5;  // (nu01 Y1)^2 = 4e12 > Y0 Y1 = 4e11
  const auto c = derive_constants(m);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("stability"), std::string::npos);
  m.poisson_ratio_01 = 0.2;
  m.shear_modulus_01 = 0.0;
  EXPECT_FALSE(derive_constants(m).ok());
}

TEST(Material, OrthotropicDirectionAngleWithinOneTurn) {
  OrthotropicMaterial m;
  for (const double angle : {-kMaxDirectionAngle, 0.5, kMaxDirectionAngle}) {
    m.direction_angle = angle;
    EXPECT_TRUE(derive_constants(m).ok()) << angle;
  }
  // Finite, but no direction: cos and sin of 1e300 are rounding noise.
  for (const double angle : {1e300, -1e300, std::nextafter(kMaxDirectionAngle, 10.0),
                             std::numeric_limits<double>::quiet_NaN()}) {
    m.direction_angle = angle;
    const auto c = derive_constants(m);
    ASSERT_FALSE(c.ok()) << angle;
    EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(c.status().message().find("direction_angle"), std::string::npos)
        << c.status().message();
  }
}

TEST(Material, OrthotropicReducesToIsotropic) {
  OrthotropicMaterial m;
  m.youngs_modulus_0 = m.youngs_modulus_1 = 3e6;
  m.poisson_ratio_01 = 0.3;
  m.shear_modulus_01 = 3e6 / 2.6;
  const auto o = derive_constants(m);
  const auto i = derive_constants(IsotropicMaterial{3e6, 0.3, 1e-3, 500.0});
  ASSERT_TRUE(o.ok() && i.ok());
  EXPECT_LT((o->plane_stress - i->plane_stress).norm(), 1e-9 * i->plane_stress.norm());
}

}  // namespace
}  // namespace modalfold
