// Every validation rule of scene conversion, as a table: mutation of a valid scene →
// status code and the exact message (or, for messages from core, a substring).

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "scene/scene_convert.h"
#include "scene_test_util.h"

namespace modalfold::scene {
namespace {

struct Rule {
  const char* name;
  std::function<void(v1::Scene&)> mutate;
  std::string message;  ///< exact, unless `substring`
  bool substring = false;
  StatusCode code = StatusCode::kInvalidArgument;
};

v1::IsotropicMaterial* iso(v1::Scene& s) {
  v1::IsotropicMaterial* m = s.mutable_material()->mutable_isotropic();
  m->set_youngs_modulus(4e6);
  m->set_poisson_ratio(0.2);
  m->set_thickness(1e-3);
  m->set_density(500);
  return m;
}

v1::OrthotropicMaterial* ortho(v1::Scene& s) { return testing::orthotropic_material(s); }

void inline_square(v1::Scene& s) {
  v1::InlineMesh* m = s.mutable_mesh()->mutable_inline_mesh();
  for (double v : {0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.}) m->add_vertices(v);
  for (int f : {0, 1, 2, 0, 2, 3}) m->add_faces(f);
}

const double kNan = std::numeric_limits<double>::quiet_NaN();

std::vector<Rule> rules() {
  return {
      // ---- mesh ----
      {"no source", [](v1::Scene& s) { s.clear_mesh(); },
       "mesh: no source given (set inline_mesh, path, rectangle or disk)"},
      {"scale", [](v1::Scene& s) { s.mutable_mesh()->set_scale(-1); },
       "mesh.scale: must be > 0 (0 = 1), got -1"},
      {"width", [](v1::Scene& s) { s.mutable_mesh()->mutable_rectangle()->set_width(0); },
       "mesh.rectangle.width: must be > 0 [m], got 0"},
      {"height", [](v1::Scene& s) { s.mutable_mesh()->mutable_rectangle()->set_height(-0.5); },
       "mesh.rectangle.height: must be > 0 [m], got -0.5"},
      {"width not finite",
       [](v1::Scene& s) { s.mutable_mesh()->mutable_rectangle()->set_width(kNan); },
       "mesh.rectangle.width: must be finite, got nan"},
      {"nx", [](v1::Scene& s) { s.mutable_mesh()->mutable_rectangle()->set_nx(0); },
       "mesh.rectangle.nx: must be >= 1, got 0"},
      {"ny", [](v1::Scene& s) { s.mutable_mesh()->mutable_rectangle()->set_ny(200000); },
       "mesh.rectangle.ny: must be <= 100000, got 200000"},
      {"pattern",
       [](v1::Scene& s) { s.mutable_mesh()->mutable_rectangle()->set_pattern("zigzag"); },
       "mesh.rectangle.pattern: must be one of \"uniform\", \"alternating\", \"rotational\", "
       "\"cross\", got \"zigzag\""},
      {"pattern constraint from core",
       [](v1::Scene& s) {
         s.mutable_mesh()->mutable_rectangle()->set_nx(3);
         s.mutable_mesh()->mutable_rectangle()->set_pattern("alternating");
       },
       "mesh.rectangle: ", true},
      {"disk radius", [](v1::Scene& s) { s.mutable_mesh()->mutable_disk()->set_resolution(3); },
       "mesh.disk.radius: must be > 0 [m], got 0"},
      {"disk resolution", [](v1::Scene& s) { s.mutable_mesh()->mutable_disk()->set_radius(0.1); },
       "mesh.disk.resolution: must be >= 1, got 0"},
      {"inline vertices length",
       [](v1::Scene& s) {
         inline_square(s);
         s.mutable_mesh()->mutable_inline_mesh()->add_vertices(1.0);
       },
       "mesh.inline_mesh.vertices: length must be a multiple of 3 and >= 9, got 13"},
      {"inline faces length",
       [](v1::Scene& s) {
         inline_square(s);
         s.mutable_mesh()->mutable_inline_mesh()->add_faces(1);
       },
       "mesh.inline_mesh.faces: length must be a multiple of 3 and >= 3, got 7"},
      {"inline face index",
       [](v1::Scene& s) {
         inline_square(s);
         s.mutable_mesh()->mutable_inline_mesh()->set_faces(5, 9);
       },
       "mesh.inline_mesh.faces[5]: 9 out of range (4 vertices)"},
      {"inline vertex finite",
       [](v1::Scene& s) {
         inline_square(s);
         s.mutable_mesh()->mutable_inline_mesh()->set_vertices(4, kNan);
       },
       "mesh.inline_mesh.vertices[4]: must be finite, got nan"},
      {"mesh validation (repeated vertex)",
       [](v1::Scene& s) {
         inline_square(s);
         s.mutable_mesh()->mutable_inline_mesh()->set_faces(1, 0);
       },
       "mesh: ", true},
      {"empty path", [](v1::Scene& s) { s.mutable_mesh()->set_path(""); },
       "mesh.path: must not be empty"},
      {"missing file", [](v1::Scene& s) { s.mutable_mesh()->set_path("no/such/mesh.obj"); },
       "mesh.path: ", true, StatusCode::kNotFound},
      // ---- material ----
      {"youngs modulus zero", [](v1::Scene& s) { iso(s)->set_youngs_modulus(0); },
       "material.isotropic.youngs_modulus: must be > 0 [Pa], got 0 (0 reads as unset; every "
       "field of a given material is required)"},
      {"youngs modulus infinite",
       [](v1::Scene& s) { iso(s)->set_youngs_modulus(std::numeric_limits<double>::infinity()); },
       "material.isotropic.youngs_modulus: must be finite, got inf"},
      {"poisson range", [](v1::Scene& s) { iso(s)->set_poisson_ratio(0.7); },
       "material.isotropic.poisson_ratio: must satisfy -1 < nu < 0.5, got 0.7"},
      {"poisson zero", [](v1::Scene& s) { iso(s)->set_poisson_ratio(0); },
       "material.isotropic.poisson_ratio: must be non-zero, got 0 (0 reads as unset; every field "
       "of a given material is required)"},
      {"thickness zero", [](v1::Scene& s) { iso(s)->set_thickness(0); },
       "material.isotropic.thickness: must be > 0 [m], got 0", true},
      {"density negative", [](v1::Scene& s) { iso(s)->set_density(-5); },
       "material.isotropic.density: must be > 0 [kg/m^3], got -5"},
      {"ortho modulus", [](v1::Scene& s) { ortho(s)->set_youngs_modulus_1(0); },
       "material.orthotropic.youngs_modulus_1: must be > 0 [Pa], got 0", true},
      {"ortho poisson", [](v1::Scene& s) { ortho(s)->set_poisson_ratio_01(0.5); },
       "material.orthotropic.poisson_ratio_01: must satisfy |nu_01| < sqrt(Y0 / Y1) = "
       "0.31622776601683794, got 0.5"},
      {"ortho shear", [](v1::Scene& s) { ortho(s)->set_shear_modulus_01(0); },
       "material.orthotropic.shear_modulus_01: must be > 0 [Pa], got 0", true},
      {"ortho angle", [](v1::Scene& s) { ortho(s)->set_direction_angle_deg(kNan); },
       "material.orthotropic.direction_angle_deg: must be within [-360, 360] degrees, got nan"},
      {"ortho angle beyond a turn", [](v1::Scene& s) { ortho(s)->set_direction_angle_deg(1e300); },
       "material.orthotropic.direction_angle_deg: must be within [-360, 360] degrees, got 1e+300"},
      {"ortho needs shape operator",
       [](v1::Scene& s) {
         ortho(s);
         s.set_bending(v1::BENDING_MODEL_HINGE);
       },
       "bending: an orthotropic material needs BENDING_MODEL_SHAPE_OPERATOR, got "
       "BENDING_MODEL_HINGE"},
      {"bending unknown", [](v1::Scene& s) { s.set_bending(static_cast<v1::BendingModel>(7)); },
       "bending: unknown value 7"},
      // ---- boundary ----
      {"pin out of range",
       [](v1::Scene& s) {
         for (int v : {0, 1, 2}) s.mutable_boundary()->add_pins()->set_vertex(v);
         s.mutable_boundary()->add_pins()->set_vertex(900);
       },
       "boundary.pins[3].vertex: 900 out of range (25 vertices)"},
      {"pin negative", [](v1::Scene& s) { s.mutable_boundary()->add_pins()->set_vertex(-1); },
       "boundary.pins[0].vertex: -1 out of range (25 vertices)"},
      {"pin twice",
       [](v1::Scene& s) {
         s.mutable_boundary()->add_pins()->set_vertex(4);
         s.mutable_boundary()->add_pins()->set_vertex(4);
       },
       "boundary.pins[1].vertex: 4 is already pinned by boundary.pins[0]"},
      {"pin axis letter",
       [](v1::Scene& s) {
         v1::VertexPin* pin = s.mutable_boundary()->add_pins();
         pin->set_vertex(2);
         pin->add_axes(std::string("x"));
         pin->add_axes(std::string("w"));
       },
       "boundary.pins[0].axes[1]: must be \"x\", \"y\" or \"z\", got \"w\""},
      {"pin axis twice",
       [](v1::Scene& s) {
         v1::VertexPin* pin = s.mutable_boundary()->add_pins();
         pin->set_vertex(2);
         pin->add_axes(std::string("z"));
         pin->add_axes(std::string("z"));
       },
       "boundary.pins[0].axes[1]: \"z\" listed twice"},
      {"clamped edge shape",
       [](v1::Scene& s) {
         s.mutable_boundary()->add_clamped_edge_from(0);
         s.mutable_boundary()->add_clamped_edge_from(0);
         for (double v : {1., 0., 0.}) s.mutable_boundary()->add_clamped_edge_to(v);
       },
       "boundary.clamped_edge_from: must have 3 numbers, got 2"},
      {"clamped edge degenerate",
       [](v1::Scene& s) {
         for (double v : {0.1, 0., 0.}) s.mutable_boundary()->add_clamped_edge_from(v);
         for (double v : {0.1, 0., 0.}) s.mutable_boundary()->add_clamped_edge_to(v);
       },
       "boundary.clamped_edge_to: must differ from clamped_edge_from"},
      {"clamped edge misses the mesh",
       [](v1::Scene& s) {
         for (double v : {0., 0., 1.}) s.mutable_boundary()->add_clamped_edge_from(v);
         for (double v : {1., 0., 1.}) s.mutable_boundary()->add_clamped_edge_to(v);
       },
       "boundary.clamped_edge_from: no vertex lies within", true},
      {"clamp tolerance alone",
       [](v1::Scene& s) { s.mutable_boundary()->set_clamp_tolerance(0.1); },
       "boundary.clamp_tolerance: set without clamped_edge_from/to or hinged_edge_from/to, got "
       "0.1"},
      {"hinged edge degenerate",
       [](v1::Scene& s) {
         for (double v : {0.1, 0., 0.}) s.mutable_boundary()->add_hinged_edge_from(v);
         for (double v : {0.1, 0., 0.}) s.mutable_boundary()->add_hinged_edge_to(v);
       },
       "boundary.hinged_edge_to: must differ from hinged_edge_from"},
      {"hinged edge misses the mesh",
       [](v1::Scene& s) {
         for (double v : {0., 0., 1.}) s.mutable_boundary()->add_hinged_edge_from(v);
         for (double v : {1., 0., 1.}) s.mutable_boundary()->add_hinged_edge_to(v);
       },
       "boundary.hinged_edge_from: no vertex lies within", true},

      {"periodic without lattice", [](v1::Scene& s) { s.mutable_boundary()->mutable_periodic(); },
       "boundary.periodic.lattice_vector_0: must have 3 numbers, got 0"},
      {"mirror without point", [](v1::Scene& s) { s.mutable_boundary()->add_mirror_planes(); },
       "boundary.mirror_planes[0].point: must have 3 numbers, got 0"},
      {"free lattice with a mirror plane",
       [](v1::Scene& s) {
         v1::PeriodicBoundary* periodic = s.mutable_boundary()->mutable_periodic();
         for (double v : {0.2, 0., 0.}) periodic->add_lattice_vector_0(v);
         for (double v : {0., 0.2, 0.}) periodic->add_lattice_vector_1(v);
         periodic->set_free_lattice(true);
         v1::MirrorPlane* plane = s.mutable_boundary()->add_mirror_planes();
         for (double v : {0., 0., 0.}) plane->add_point(v);
         for (double v : {1., 0., 0.}) plane->add_normal(v);
       },
       "boundary.periodic.free_lattice: cannot be combined with mirror_planes (a mirror plane "
       "holds the lattice)"},
      // ---- contact ----
      {"contact unknown",
       [](v1::Scene& s) { s.mutable_contact()->set_mode(static_cast<v1::ContactMode>(8)); },
       "contact.mode: unknown value 8"},
      {"contact distance", [](v1::Scene& s) { s.mutable_contact()->set_activation_distance(-1); },
       "contact.activation_distance: must be >= 0 [m] (0 = derived), got -1"},
      // ---- solver ----
      {"solver tolerance", [](v1::Scene& s) { s.mutable_solver()->set_newton_tolerance(-1e-3); },
       "solver.newton_tolerance: must be in [0, 1) (0 = preset), got -0.001"},
      {"solver threads", [](v1::Scene& s) { s.mutable_solver()->set_threads(-2); },
       "solver.threads: must be in [0, 1024] (0 = preset), got -2"},
      // ---- run plan ----
      {"run mode count", [](v1::Scene& s) { s.mutable_run()->set_mode_count(-1); },
       "run.mode_count: must be in [0, 75] (0 = 20), got -1"},
      {"run fold mode", [](v1::Scene& s) { s.mutable_run()->add_fold_modes(30); },
       "run.fold_modes[0]: 30 out of range (mode_count 20)"},
      {"run fold angle", [](v1::Scene& s) { s.mutable_run()->set_max_fold_angle_deg(180); },
       "run.max_fold_angle_deg: must be in [0, 180) (0 = 90; a measured fold angle), got 180"},
      {"run linearised fold angle",
       [](v1::Scene& s) { s.mutable_run()->set_max_linearised_fold_angle_deg(400); },
       "run.max_linearised_fold_angle_deg: must be in [0, 360) (0 = unset), got 400"},
      {"run both fold angles",
       [](v1::Scene& s) {
         s.mutable_run()->set_max_fold_angle_deg(60);
         s.mutable_run()->set_max_linearised_fold_angle_deg(60);
       },
       "run.max_linearised_fold_angle_deg: set only one of it and run.max_fold_angle_deg"},
      {"run fold angle tolerance",
       [](v1::Scene& s) { s.mutable_run()->set_fold_angle_tolerance_deg(-1); },
       "run.fold_angle_tolerance_deg: must be finite and >= 0 (0 = 0.5), got -1"},
      {"run steps", [](v1::Scene& s) { s.mutable_run()->set_steps(-1); },
       "run.steps: must be in [0, 10000] (0 = 10), got -1"},
  };
}

TEST(SceneValidation, EveryRuleNamesFieldAndValue) {
  for (const Rule& rule : rules()) {
    v1::Scene scene = testing::small_scene();
    rule.mutate(scene);
    auto converted = to_sheet_spec(scene, "");
    ASSERT_FALSE(converted.ok()) << rule.name;
    EXPECT_EQ(converted.status().code(), rule.code)
        << rule.name << ": " << converted.status().message();
    if (rule.substring) {
      EXPECT_EQ(converted.status().message().rfind(rule.message, 0), 0u)
          << rule.name << ": " << converted.status().message();
    } else {
      EXPECT_EQ(converted.status().message(), rule.message) << rule.name;
    }
  }
}

TEST(SceneValidation, VertexLimit) {
  ConvertOptions options;
  options.max_vertices = 10;
  auto rectangle = to_sheet_spec(testing::small_scene(), "", options);
  EXPECT_EQ(rectangle.status().message(), "mesh.rectangle: 25 vertices exceed the limit of 10");

  v1::Scene disk;
  disk.mutable_mesh()->mutable_disk()->set_radius(0.1);
  disk.mutable_mesh()->mutable_disk()->set_resolution(2);
  auto limited = to_sheet_spec(disk, "", options);
  EXPECT_EQ(limited.status().message(), "mesh.disk: 19 vertices exceed the limit of 10");

  v1::Scene in_line;
  inline_square(in_line);
  options.max_vertices = 3;
  EXPECT_EQ(to_sheet_spec(in_line, "", options).status().message(),
            "mesh.inline_mesh: 4 vertices exceed the limit of 3");
}

TEST(SceneValidation, EveryContactModeIsAccepted) {
  for (auto mode : {v1::CONTACT_MODE_UNSPECIFIED, v1::CONTACT_MODE_OFF, v1::CONTACT_MODE_AUTO,
                    v1::CONTACT_MODE_ON}) {
    v1::Scene scene = testing::small_scene();
    scene.mutable_contact()->set_mode(mode);
    EXPECT_TRUE(to_sheet_spec(scene, "").ok()) << v1::ContactMode_Name(mode);
  }
}

}  // namespace
}  // namespace modalfold::scene
