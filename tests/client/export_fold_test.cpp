#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "client/export/fold_export.h"
#include "export_fixture.h"

namespace modalfold {
namespace {

using export_test::make_folded_sheet;
using export_test::make_test_dir;
using export_test::make_test_sequence;
using Json = nlohmann::json;

Json write_and_parse(const FoldingSequence& sequence, int key_frame) {
  const std::string path = (make_test_dir() / "sheet.fold").string();
  const Status status = write_fold(sequence, path, key_frame);
  EXPECT_TRUE(status.ok()) << status.to_string();
  return Json::parse(export_test::read_text(path));  // throws (fails the test) on invalid JSON
}

long count(const Json& values, const std::string& letter) {
  return std::count(values.begin(), values.end(), Json(letter));
}

TEST(ExportFold, FileHasTheFoldKeysAndConsistentCounts) {
  const FoldingSequence sequence = make_test_sequence();
  const Json fold = write_and_parse(sequence, 3);
  for (const char* key :
       {"file_spec", "file_creator", "file_classes", "frame_classes", "vertices_coords",
        "faces_vertices", "edges_vertices", "edges_assignment", "edges_foldAngle", "file_frames"}) {
    EXPECT_TRUE(fold.contains(key)) << key;
  }
  EXPECT_DOUBLE_EQ(fold["file_spec"].get<double>(), 1.1);
  EXPECT_EQ(fold["file_creator"], "modalfold");
  EXPECT_EQ(fold["file_classes"], Json::array({"singleModel"}));
  EXPECT_EQ(fold["frame_classes"], Json::array({"foldedForm"}));

  const size_t edge_count = sequence.hinge_edges.size() + sequence.boundary_edges.size();
  EXPECT_EQ(fold["edges_vertices"].size(), edge_count);
  EXPECT_EQ(fold["edges_assignment"].size(), edge_count);
  EXPECT_EQ(fold["edges_foldAngle"].size(), edge_count);
  EXPECT_EQ(fold["vertices_coords"].size(), static_cast<size_t>(sequence.rest_positions.rows()));
  EXPECT_EQ(fold["faces_vertices"].size(), static_cast<size_t>(sequence.faces.rows()));
  EXPECT_EQ(count(fold["edges_assignment"], "B"),
            static_cast<long>(sequence.boundary_edges.size()));

  // The key frame's vertices are the folded ones.
  EXPECT_DOUBLE_EQ(fold["vertices_coords"][6][2].get<double>(), sequence.frames[3].positions(6, 2));

  ASSERT_EQ(fold["file_frames"].size(), sequence.frames.size());
  for (const Json& frame : fold["file_frames"]) {
    EXPECT_EQ(frame["frame_inherit"], true);
    EXPECT_EQ(frame["frame_parent"], 0);
    EXPECT_EQ(frame["vertices_coords"].size(), static_cast<size_t>(sequence.rest_positions.rows()));
    EXPECT_EQ(frame["edges_foldAngle"].size(), edge_count);
    EXPECT_EQ(frame["edges_assignment"].size(), edge_count);
  }
  // Frame 0 is flat: no mountain or valley anywhere.
  EXPECT_EQ(count(fold["file_frames"][0]["edges_assignment"], "M"), 0);
  EXPECT_EQ(count(fold["file_frames"][0]["edges_assignment"], "V"), 0);
}

TEST(ExportFold, MountainValleyFlipsWithTheAngleSign) {
  const FoldingSequence sequence = make_folded_sheet({0.6, -0.6});
  const Json mountain = write_and_parse(sequence, 0);
  const Json valley = write_and_parse(sequence, 1);
  // The fold line has one hinge per quad row; all other hinges stay flat.
  const long line_hinges = export_test::kGridQuads;
  EXPECT_EQ(count(mountain["edges_assignment"], "M"), line_hinges);
  EXPECT_EQ(count(mountain["edges_assignment"], "V"), 0);
  EXPECT_EQ(count(valley["edges_assignment"], "V"), line_hinges);
  EXPECT_EQ(count(valley["edges_assignment"], "M"), 0);
  EXPECT_EQ(count(mountain["edges_assignment"], "F"),
            static_cast<long>(sequence.hinge_edges.size()) - line_hinges);

  // FOLD sign: mountain negative, valley positive, in degrees.
  for (size_t e = 0; e < mountain["edges_assignment"].size(); ++e) {
    const std::string m = mountain["edges_assignment"][e];
    const double m_angle = mountain["edges_foldAngle"][e];
    const double v_angle = valley["edges_foldAngle"][e];
    if (m == "M") {
      EXPECT_NEAR(m_angle, -0.6 * 180.0 / std::numbers::pi, 1e-9);
      EXPECT_NEAR(v_angle, +0.6 * 180.0 / std::numbers::pi, 1e-9);
      EXPECT_EQ(valley["edges_assignment"][e], "V");
    } else {
      EXPECT_EQ(m_angle, 0.0);
    }
  }
  // file_frames carry each frame's own assignment.
  EXPECT_EQ(count(mountain["file_frames"][1]["edges_assignment"], "V"), line_hinges);
}

TEST(ExportFold, BadKeyFrameIsInvalidArgument) {
  const FoldingSequence sequence = make_test_sequence();
  const std::string path = (make_test_dir() / "sheet.fold").string();
  EXPECT_EQ(write_fold(sequence, path, 4).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(write_fold(sequence, path, -1).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace modalfold
