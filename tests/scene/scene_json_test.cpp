#include "scene/scene_json.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "scene_test_util.h"

namespace modalfold::scene {
namespace {

using google::protobuf::util::MessageDifferencer;

v1::Scene full_scene() {
  v1::Scene scene = testing::small_scene();
  scene.mutable_mesh()->set_scale(0.001);
  scene.mutable_mesh()->mutable_rectangle()->set_pattern("alternating");
  testing::orthotropic_material(scene)->set_direction_angle_deg(30);
  v1::VertexPin* pin = scene.mutable_boundary()->add_pins();
  pin->set_vertex(3);
  pin->add_axes(std::string("x"));
  pin->add_axes(std::string("z"));
  scene.mutable_contact()->set_mode(v1::CONTACT_MODE_OFF);
  scene.mutable_solver()->set_quality(v1::QUALITY_PRECISE);
  scene.mutable_solver()->set_newton_tolerance(1e-9);
  scene.mutable_solver()->set_mass(v1::MASS_MODEL_NONE);
  scene.mutable_run()->set_mode_count(12);
  scene.mutable_run()->add_fold_modes(7);
  scene.mutable_run()->set_max_fold_angle_deg(120.5);
  return scene;
}

TEST(SceneJson, RoundTripsEveryField) {
  const v1::Scene scene = full_scene();
  const std::string json = to_scene_json(scene);
  auto parsed = parse_scene_json(json);
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  EXPECT_TRUE(MessageDifferencer::Equals(scene, *parsed)) << json;
}

TEST(SceneJson, WritesProtoFieldNames) {
  const std::string json = to_scene_json(full_scene());
  EXPECT_NE(json.find("\"youngs_modulus_0\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"BENDING_MODEL_SHAPE_OPERATOR\""), std::string::npos) << json;
}

TEST(SceneJson, AcceptsLowerCamelCaseKeys) {
  auto parsed =
      parse_scene_json(R"({"mesh": {"rectangle": {"nx": 3}}, "run": {"maxFoldAngleDeg": 45}})");
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  EXPECT_EQ(parsed->mesh().rectangle().nx(), 3);
  EXPECT_EQ(parsed->run().max_fold_angle_deg(), 45);
}

TEST(SceneJson, RunPlanTakesTheLinearisedAngleAndTheToleranceByName) {
  auto parsed = parse_scene_json(
      R"({"mesh": {"rectangle": {"nx": 3}}, "run": {"maxLinearisedFoldAngleDeg": 120, "foldAngleToleranceDeg": 0.2}})");
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  EXPECT_EQ(parsed->run().max_linearised_fold_angle_deg(), 120);
  EXPECT_EQ(parsed->run().fold_angle_tolerance_deg(), 0.2);
  EXPECT_EQ(parsed->run().max_fold_angle_deg(), 0)
      << "unset: the linearised angle ends the schedule";
}

TEST(SceneJson, RejectsUnknownFieldNamingIt) {
  auto nested = parse_scene_json(R"({"mesh": {"rectangle": {"nx": 3, "colour": "red"}}})");
  ASSERT_FALSE(nested.ok());
  EXPECT_EQ(nested.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(nested.status().message(), "scene JSON: mesh.rectangle.colour: unknown field");

  auto top = parse_scene_json(R"({"nmae": "typo"})");
  ASSERT_FALSE(top.ok());
  EXPECT_NE(top.status().message().find("nmae: unknown field"), std::string::npos)
      << top.status().message();
}

TEST(SceneJson, RejectsAHugeUnknownFieldWithoutExhaustingTheStack) {
  // The error text echoes the key; turning it into "<path>: unknown field" must not recurse
  // per character (a 1 MiB key overflowed the stack of std::regex's matcher).
  constexpr size_t kKeyBytes = size_t{1} << 20;
  const std::string key(kKeyBytes, 'k');
  auto nested = parse_scene_json(R"({"mesh": {"rectangle": {")" + key + R"(": 1}}})");
  ASSERT_FALSE(nested.ok());
  EXPECT_EQ(nested.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(nested.status().message().find("mesh.rectangle.kkk"), std::string::npos);
  EXPECT_NE(nested.status().message().find(": unknown field"), std::string::npos);
}

TEST(SceneJson, RejectsBadValuesNamingTheField) {
  auto bad_enum = parse_scene_json(R"({"bending": "BENDING_MODEL_ORIGAMI"})");
  ASSERT_FALSE(bad_enum.ok());
  EXPECT_NE(bad_enum.status().message().find("bending"), std::string::npos);

  auto bad_type = parse_scene_json(R"({"mesh": {"rectangle": {"nx": "four"}}})");
  ASSERT_FALSE(bad_type.ok());
  EXPECT_NE(bad_type.status().message().find("mesh.rectangle.nx"), std::string::npos);

  auto syntax = parse_scene_json(R"({"mesh": )");
  ASSERT_FALSE(syntax.ok());
  EXPECT_EQ(syntax.status().code(), StatusCode::kInvalidArgument);
}

TEST(SceneJson, FileRoundTripAndMissingFile) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("modalfold_scene_json_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "scene.json").string();
  ASSERT_TRUE(write_scene_file(path, full_scene()).ok());
  auto read = read_scene_file(path);
  ASSERT_TRUE(read.ok()) << read.status().to_string();
  EXPECT_TRUE(MessageDifferencer::Equals(full_scene(), *read));

  auto missing = read_scene_file((dir / "nope.json").string());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);

  std::ofstream(dir / "bad.json") << R"({"mesh": {"rectangel": {}}})";
  auto bad = read_scene_file((dir / "bad.json").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.json"), std::string::npos);
  EXPECT_NE(bad.status().message().find("mesh.rectangel: unknown field"), std::string::npos)
      << bad.status().message();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace modalfold::scene
