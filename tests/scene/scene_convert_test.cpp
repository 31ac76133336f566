// Conversion of each mesh source, material, bending model and boundary condition.

#include "scene/scene_convert.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <numbers>

#include "core/mesh/mesh_io.h"
#include "core/model/sheet.h"
#include "scene/scene_mesh.h"
#include "scene_test_util.h"

namespace modalfold::scene {
namespace {

class TempDir {
 public:
  TempDir()
      : path_(std::filesystem::temp_directory_path() /
              ("modalfold_scene_convert_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

TEST(SceneConvert, RectangleWithScaleAndReport) {
  v1::Scene scene = testing::small_scene();
  scene.mutable_mesh()->set_scale(0.5);
  auto converted = to_sheet_spec(scene, "");
  ASSERT_TRUE(converted.ok()) << converted.status().to_string();
  const TriangleMesh& mesh = converted->spec.mesh;
  EXPECT_EQ(mesh.vertex_count(), 25);
  EXPECT_EQ(mesh.face_count(), 32);
  EXPECT_DOUBLE_EQ(mesh.vertices.col(0).maxCoeff() - mesh.vertices.col(0).minCoeff(), 0.1);
  EXPECT_EQ(converted->report.vertex_count, 25);
  EXPECT_EQ(converted->report.face_count, 32);
  EXPECT_EQ(converted->report.component_count, 1);
  EXPECT_EQ(converted->report.boundary_loop_count, 1);
  EXPECT_EQ(converted->report.reoriented_face_count, 0);
}

TEST(SceneConvert, EveryPattern) {
  for (const char* pattern : {"", "uniform", "alternating", "rotational", "cross"}) {
    v1::Scene scene = testing::small_scene();
    scene.mutable_mesh()->mutable_rectangle()->set_pattern(pattern);
    auto converted = to_sheet_spec(scene, "");
    ASSERT_TRUE(converted.ok()) << pattern << ": " << converted.status().to_string();
    EXPECT_EQ(converted->spec.mesh.face_count(), std::string(pattern) == "cross" ? 64 : 32)
        << pattern;
  }
}

TEST(SceneConvert, Disk) {
  v1::Scene scene;
  scene.mutable_mesh()->mutable_disk()->set_radius(0.1);
  scene.mutable_mesh()->mutable_disk()->set_resolution(3);
  auto converted = to_sheet_spec(scene, "");
  ASSERT_TRUE(converted.ok()) << converted.status().to_string();
  EXPECT_EQ(converted->spec.mesh.vertex_count(), 1 + 3 * 3 * 4);
  EXPECT_EQ(converted->report.boundary_loop_count, 1);
}

TEST(SceneConvert, InlineMeshIsReoriented) {
  v1::Scene scene;
  v1::InlineMesh* m = scene.mutable_mesh()->mutable_inline_mesh();
  for (double v : {0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.}) m->add_vertices(v);
  for (int f : {0, 1, 2, 0, 3, 2}) m->add_faces(f);  // second face clockwise
  auto converted = to_sheet_spec(scene, "");
  ASSERT_TRUE(converted.ok()) << converted.status().to_string();
  EXPECT_EQ(converted->report.reoriented_face_count, 1);
  EXPECT_EQ(converted->spec.mesh.vertices(2, 1), 1.0);
  // Back to arrays, bit for bit.
  const v1::InlineMesh back = to_inline_mesh(converted->spec.mesh);
  EXPECT_EQ(back.vertices_size(), 12);
  EXPECT_EQ(back.faces_size(), 6);
}

TEST(SceneConvert, FileRelativeToBaseDir) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "meshes");
  v1::Scene generated = testing::small_scene();
  auto source = to_sheet_spec(generated, "");
  ASSERT_TRUE(source.ok());
  ASSERT_TRUE(write_obj(source->spec.mesh, (dir.path() / "meshes" / "sheet.obj").string()).ok());

  v1::Scene scene;
  scene.mutable_mesh()->set_path("meshes/sheet.obj");
  scene.mutable_mesh()->set_scale(1000);  // a mesh in metres read as millimetres... inverted
  auto converted = to_sheet_spec(scene, dir.path().string());
  ASSERT_TRUE(converted.ok()) << converted.status().to_string();
  EXPECT_EQ(converted->spec.mesh.vertex_count(), 25);
  EXPECT_DOUBLE_EQ(converted->spec.mesh.vertices.col(0).maxCoeff(), 100.0);

  // Without the base dir the relative path does not resolve.
  auto missing = to_sheet_spec(scene, "");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
}

TEST(SceneConvert, ExampleMeshByAbsolutePath) {
  v1::Scene scene;
  scene.mutable_mesh()->set_path(std::string(MODALFOLD_EXAMPLES_DIR) + "/meshes/square20x20.obj");
  auto converted = to_sheet_spec(scene, "/nonexistent");
  ASSERT_TRUE(converted.ok()) << converted.status().to_string();
  EXPECT_EQ(converted->spec.mesh.vertex_count(), 441);
}

TEST(SceneConvert, DefaultMaterialIsThePapers) {
  auto converted = to_sheet_spec(testing::small_scene(), "");
  ASSERT_TRUE(converted.ok());
  const auto* m = std::get_if<IsotropicMaterial>(&converted->spec.material);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->youngs_modulus, 4e6);
  EXPECT_EQ(m->poisson_ratio, 0.2);
  EXPECT_EQ(m->thickness, 1e-3);
  EXPECT_EQ(m->density, 500.0);
  EXPECT_EQ(converted->spec.bending, BendingModel::kHinge);
}

TEST(SceneConvert, IsotropicAndOrthotropicMaterials) {
  v1::Scene scene = testing::small_scene();
  v1::IsotropicMaterial* iso = scene.mutable_material()->mutable_isotropic();
  iso->set_youngs_modulus(1e9);
  iso->set_poisson_ratio(0.3);
  iso->set_thickness(1e-4);
  iso->set_density(1000);
  auto converted = to_sheet_spec(scene, "");
  ASSERT_TRUE(converted.ok()) << converted.status().to_string();
  EXPECT_EQ(std::get<IsotropicMaterial>(converted->spec.material).thickness, 1e-4);

  testing::orthotropic_material(scene)->set_direction_angle_deg(90);
  converted = to_sheet_spec(scene, "");
  ASSERT_TRUE(converted.ok()) << converted.status().to_string();
  const auto& ortho = std::get<OrthotropicMaterial>(converted->spec.material);
  EXPECT_DOUBLE_EQ(ortho.direction_angle, std::numbers::pi / 2);
  EXPECT_EQ(converted->spec.bending, BendingModel::kShapeOperator);
}

TEST(SceneConvert, PinsAndHingedEdge) {
  v1::Scene scene = testing::small_scene();
  v1::VertexPin* pin = scene.mutable_boundary()->add_pins();
  pin->set_vertex(12);
  pin->add_axes(std::string("z"));
  pin->add_axes(std::string("X"));
  scene.mutable_boundary()->add_pins()->set_vertex(24);
  // The bottom edge y = -0.1 holds vertices 0..4.
  for (double v : {-0.1, -0.1, 0.}) scene.mutable_boundary()->add_hinged_edge_from(v);
  for (double v : {0.1, -0.1, 0.}) scene.mutable_boundary()->add_hinged_edge_to(v);
  auto converted = to_sheet_spec(scene, "");
  ASSERT_TRUE(converted.ok()) << converted.status().to_string();
  const auto& pins = converted->spec.boundary.pins;
  ASSERT_EQ(pins.size(), 7u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(pins[i].vertex, i);
    EXPECT_TRUE(pins[i].axis[0] && pins[i].axis[1] && pins[i].axis[2]);
  }
  EXPECT_EQ(pins[5].vertex, 12);
  EXPECT_TRUE(pins[5].axis[0]);
  EXPECT_FALSE(pins[5].axis[1]);
  EXPECT_TRUE(pins[5].axis[2]);
  EXPECT_EQ(pins[6].vertex, 24);
  EXPECT_TRUE(pins[6].axis[0] && pins[6].axis[1] && pins[6].axis[2]);
  EXPECT_TRUE(converted->spec.boundary.clamped_edges.empty());
}

TEST(SceneConvert, ClampedEdgeIsACoreClampNotPins) {
  v1::Scene scene = testing::small_scene();
  scene.mutable_boundary()->add_pins()->set_vertex(24);
  // The bottom edge y = -0.1 holds vertices 0..4.
  for (double v : {-0.1, -0.1, 0.}) scene.mutable_boundary()->add_clamped_edge_from(v);
  for (double v : {0.1, -0.1, 0.}) scene.mutable_boundary()->add_clamped_edge_to(v);
  auto converted = to_sheet_spec(scene, "");
  ASSERT_TRUE(converted.ok()) << converted.status().to_string();
  ASSERT_EQ(converted->spec.boundary.pins.size(), 1u);
  EXPECT_EQ(converted->spec.boundary.pins[0].vertex, 24);
  ASSERT_EQ(converted->spec.boundary.clamped_edges.size(), 1u);
  EXPECT_EQ(converted->spec.boundary.clamped_edges[0].vertices, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(SceneConvert, FreeLatticeBuildsASheetWithLatticeUnknowns) {
  v1::Scene scene = testing::small_scene();
  v1::PeriodicBoundary* periodic = scene.mutable_boundary()->mutable_periodic();
  for (double v : {0.2, 0., 0.}) periodic->add_lattice_vector_0(v);
  for (double v : {0., 0.2, 0.}) periodic->add_lattice_vector_1(v);
  auto held = to_sheet_spec(scene, "");
  ASSERT_TRUE(held.ok()) << held.status().to_string();
  EXPECT_FALSE(held->spec.boundary.periodic->free_lattice);
  periodic->set_free_lattice(true);
  auto free = to_sheet_spec(scene, "");
  ASSERT_TRUE(free.ok()) << free.status().to_string();
  EXPECT_TRUE(free->spec.boundary.periodic->free_lattice);
  auto held_sheet = Sheet::create(std::move(held->spec));
  auto free_sheet = Sheet::create(std::move(free->spec));
  ASSERT_TRUE(held_sheet.ok() && free_sheet.ok());
  EXPECT_EQ(free_sheet->solver_dofs().free_count(), held_sheet->solver_dofs().free_count() + 3);
}

TEST(SceneConvert, ConvertedSpecBuildsASheet) {
  v1::Scene scene = testing::small_scene();
  scene.mutable_boundary()->add_pins()->set_vertex(0);
  auto converted = to_sheet_spec(scene, "");
  ASSERT_TRUE(converted.ok());
  auto sheet = Sheet::create(std::move(converted->spec));
  ASSERT_TRUE(sheet.ok()) << sheet.status().to_string();
  EXPECT_EQ(sheet->dof_count(), 75);
}

}  // namespace
}  // namespace modalfold::scene

#include "scene/scene_contact.h"

namespace modalfold::scene {
namespace {

TEST(SceneContact, ModesAndDistance) {
  v1::Contact contact;
  EXPECT_EQ(to_contact_options(contact).mode, ContactMode::kAuto);
  contact.set_mode(v1::CONTACT_MODE_OFF);
  EXPECT_EQ(to_contact_options(contact).mode, ContactMode::kOff);
  contact.set_mode(v1::CONTACT_MODE_ON);
  contact.set_activation_distance(1e-3);
  const ContactOptions on = to_contact_options(contact);
  EXPECT_EQ(on.mode, ContactMode::kOn);
  EXPECT_EQ(on.activation_distance, 1e-3);
  contact.set_mode(v1::CONTACT_MODE_AUTO);
  EXPECT_EQ(to_contact_options(contact).mode, ContactMode::kAuto);
}

}  // namespace
}  // namespace modalfold::scene
