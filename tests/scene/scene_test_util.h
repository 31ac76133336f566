#pragma once
// A small valid scene for the scene tests: a 0.2 m square of 4 x 4 cells (25 vertices), and
// a valid orthotropic material for it.

#include "modalfold/v1/scene.pb.h"

namespace modalfold::scene::testing {

inline v1::Scene small_scene() {
  v1::Scene scene;
  scene.set_name("small");
  v1::RectangleGenerator* r = scene.mutable_mesh()->mutable_rectangle();
  r->set_width(0.2);
  r->set_height(0.2);
  r->set_nx(4);
  r->set_ny(4);
  return scene;
}

/// Makes the scene's material a valid orthotropic one (E0 = 0.4 MPa, E1 = 4 MPa, 1 mm) with
/// the shape-operator bending model it needs; returns it for the test to change.
inline v1::OrthotropicMaterial* orthotropic_material(v1::Scene& scene) {
  v1::OrthotropicMaterial* m = scene.mutable_material()->mutable_orthotropic();
  m->set_youngs_modulus_0(4e5);
  m->set_youngs_modulus_1(4e6);
  m->set_poisson_ratio_01(0.2);
  m->set_shear_modulus_01(5e5);
  m->set_thickness(1e-3);
  m->set_density(500);
  scene.set_bending(v1::BENDING_MODEL_SHAPE_OPERATOR);
  return m;
}

}  // namespace modalfold::scene::testing
