// `--tile MxN` of `extrapolate` and `run` end to end (docs/cli.md): a periodic cell's step
// meshes become the M×N patch, a mirrored part's its symmetric whole, and bad values are
// one-line errors with exit 2.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "client_test_support.h"
#include "core/contact/distance/triangle_intersection.h"
#include "core/mesh/mesh_io.h"

namespace modalfold {
namespace {

using client_test::lines_of;
using client_test::ProcessResult;
using client_test::TempDir;

/// OBJ coordinates are written with %.17g; the copies' transforms and welding add round-off
/// of a few ulps of the 0.1 m coordinates, far below this [m].
constexpr double kSamePoint = 1e-12;
/// examples/scenes/periodic_cell.json: a 0.1 m cell of 10 × 10 quads, lattice 0.1 m along x and y.
constexpr int kCellQuads = 10;
constexpr double kLattice = 0.1;

std::string example_scene(const std::string& name) {
  return std::string(MODALFOLD_EXAMPLES_DIR) + "/scenes/" + name;
}

/// Whether some vertex of `mesh` is within kSamePoint of p.
bool has_vertex(const TriangleMesh& mesh, const Eigen::RowVector3d& p) {
  return ((mesh.vertices.rowwise() - p).rowwise().norm().array() <= kSamePoint).any();
}

/// The values of one column of a CSV file with a header row.
std::vector<std::string> csv_column(const std::filesystem::path& path, const std::string& name) {
  const std::vector<std::string> lines = lines_of(client_test::read_file(path));
  auto fields = [](const std::string& line) {
    std::vector<std::string> out;
    std::stringstream stream(line);
    for (std::string field; std::getline(stream, field, ',');) out.push_back(field);
    return out;
  };
  std::vector<std::string> values;
  if (lines.empty()) return values;
  const std::vector<std::string> header = fields(lines[0]);
  const auto column = std::find(header.begin(), header.end(), name) - header.begin();
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const std::vector<std::string> row = fields(lines[k]);
    values.push_back(column < static_cast<std::ptrdiff_t>(row.size()) ? row[column] : "");
  }
  return values;
}

class CliTile : public ::testing::Test {
 protected:
  ProcessResult modalfold(const std::vector<std::string>& args) {
    return client_test::run_program(MODALFOLD_CLI_PATH, args, dir_.path());
  }
  TriangleMesh read(const std::string& path) {
    auto mesh = read_mesh(path);
    EXPECT_TRUE(mesh.ok()) << path << ": " << mesh.status().to_string();
    return mesh.ok() ? *mesh : TriangleMesh{};
  }
  void expect_tile_error(const std::string& scene_file, const std::string& tile) {
    const ProcessResult result =
        modalfold({"extrapolate", example_scene(scene_file), "--mode", "3",
                   "--max-linearised-angle", "10", "--steps", "1", "--tile", tile, "-q"});
    EXPECT_EQ(result.exit_code, 2) << tile << ": " << result.err;
    const std::vector<std::string> lines = lines_of(result.err);
    ASSERT_EQ(lines.size(), 1u) << tile << ": " << result.err;
    EXPECT_EQ(lines[0].rfind("modalfold: ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find("--tile"), std::string::npos) << lines[0];
  }
  /// Folds mode 3 of `scene_file` to 20° in 2 steps twice, into cell/ and, tiled, into
  /// tiled/; returns the tiled run (the cell run is expected to succeed).
  ProcessResult fold_cell_and_patch(const std::string& scene_file, const std::string& tile,
                                    const std::string& output_flag) {
    const std::vector<std::string> fold = {"extrapolate",
                                           example_scene(scene_file),
                                           "--mode",
                                           "3",
                                           "--max-linearised-angle",
                                           "20",
                                           "--steps",
                                           "2",
                                           output_flag};
    std::vector<std::string> cell_args = fold, tiled_args = fold;
    cell_args.insert(cell_args.end(), {"--out", (dir_ / "cell").string()});
    tiled_args.insert(tiled_args.end(), {"--out", (dir_ / "tiled").string(), "--tile", tile});
    const ProcessResult cell_run = modalfold(cell_args);
    EXPECT_EQ(cell_run.exit_code, 0) << cell_run.err;
    return modalfold(tiled_args);
  }
  TempDir dir_;
};

TEST_F(CliTile, PeriodicStepMeshesAreTheTiledPatchOfTheCell) {
  const ProcessResult tiled_run = fold_cell_and_patch("periodic_cell.json", "3x2", "-q");
  ASSERT_EQ(tiled_run.exit_code, 0) << tiled_run.err;
  // The step figures stay the cell's.
  EXPECT_EQ(csv_column(dir_ / "cell" / "steps.csv", "energy_total"),
            csv_column(dir_ / "tiled" / "steps.csv", "energy_total"));

  const TriangleMesh cell = read((dir_ / "cell" / "step_002.obj").string());
  const TriangleMesh patch = read((dir_ / "tiled" / "step_002.obj").string());
  ASSERT_EQ(cell.vertex_count(), (kCellQuads + 1) * (kCellQuads + 1));
  // Seams welded: (3·10 + 1) × (2·10 + 1) vertices, every face of the 6 copies kept.
  EXPECT_EQ(patch.vertex_count(), (3 * kCellQuads + 1) * (2 * kCellQuads + 1));
  EXPECT_EQ(patch.face_count(), 6 * cell.face_count());
  EXPECT_GT(cell.vertices.col(2).cwiseAbs().maxCoeff(), 1e-3) << "the cell did not fold";
  // Copy (0, 0) is the cell: vertex 0 of both fixes the centring offset between them.
  const Eigen::RowVector3d offset = patch.vertices.row(0) - cell.vertices.row(0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) {
      const Eigen::RowVector3d shift = offset + Eigen::RowVector3d(i * kLattice, j * kLattice, 0.0);
      for (int v = 0; v < cell.vertex_count(); ++v) {
        ASSERT_TRUE(has_vertex(patch, cell.vertices.row(v) + shift))
            << "copy " << i << "," << j << " vertex " << v;
      }
    }
  }
}

TEST_F(CliTile, FoldedCellDoesNotPassThroughItsNeighbours) {
  // Issue #25's fold: contact now includes the cell's images, so the tiled 3 x 3 patch is
  // intersection-free at every step (without images, step 10 had 476 intersecting pairs;
  // tests/contact/periodic_image_contact_test.cpp compares the two).
  constexpr int kSteps = 10;
  const ProcessResult run =
      modalfold({"extrapolate", example_scene("periodic_cell_free_lattice.json"), "--mode", "3",
                 "--max-linearised-angle", "170", "--steps", std::to_string(kSteps), "--contact",
                 "on", "--tile", "3x3", "--out", (dir_ / "tiled").string(), "-q"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (int k = 1; k <= kSteps; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "step_%03d.obj", k);
    const TriangleMesh patch = read((dir_ / "tiled" / name).string());
    ASSERT_EQ(patch.face_count(), 9 * 2 * kCellQuads * kCellQuads) << name;
    EXPECT_FALSE(mesh_self_intersects(patch, flatten(patch.vertices))) << name;
  }
}

TEST_F(CliTile, FreeLatticeStepsReportTheirLatticeAndTheTileFollowsIt) {
  const ProcessResult run = fold_cell_and_patch("periodic_cell_free_lattice.json", "2x2", "--json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::vector<nlohmann::json> steps;
  for (const std::string& line : lines_of(run.out)) steps.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(steps.size(), 2u) << run.out;
  Eigen::RowVector3d a0, a1;
  for (const nlohmann::json& step : steps) {
    ASSERT_TRUE(step.contains("lattice_vector_0") && step.contains("lattice_vector_1"))
        << step.dump();
    ASSERT_EQ(step["lattice_vector_0"].size(), 3u);
    ASSERT_EQ(step["lattice_vector_1"].size(), 3u);
    for (int k = 0; k < 3; ++k) {
      a0[k] = step["lattice_vector_0"][k].get<double>();
      a1[k] = step["lattice_vector_1"][k].get<double>();
    }
  }
  // Folding contracts the free cell: the last step's lattice is off the rest lattice by far
  // more than the position tolerance below, so the check tells the two lattices apart.
  const Eigen::RowVector3d rest0(kLattice, 0.0, 0.0), rest1(0.0, kLattice, 0.0);
  EXPECT_GT(std::max((a0 - rest0).norm(), (a1 - rest1).norm()), 1e6 * kSamePoint);
  const std::vector<std::string> csv_a0x =
      csv_column(dir_ / "tiled" / "steps.csv", "lattice_vector_0_x");
  ASSERT_EQ(csv_a0x.size(), 2u);
  EXPECT_EQ(std::stod(csv_a0x.back()), a0.x());

  const TriangleMesh cell = read((dir_ / "cell" / "step_002.obj").string());
  const TriangleMesh patch = read((dir_ / "tiled" / "step_002.obj").string());
  EXPECT_EQ(patch.vertex_count(), (2 * kCellQuads + 1) * (2 * kCellQuads + 1));
  const Eigen::RowVector3d offset = patch.vertices.row(0) - cell.vertices.row(0);
  int off_rest_lattice = 0;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      for (int v = 0; v < cell.vertex_count(); ++v) {
        const Eigen::RowVector3d p = cell.vertices.row(v) + offset;
        ASSERT_TRUE(has_vertex(patch, p + i * a0 + j * a1))
            << "copy " << i << "," << j << " vertex " << v;
        off_rest_lattice += !has_vertex(patch, p + i * rest0 + j * rest1);
      }
    }
  }
  EXPECT_GT(off_rest_lattice, 0);
}

TEST_F(CliTile, MirroredRunShowsTheSymmetricWhole) {
  const std::string out = (dir_ / "quarter").string();
  const ProcessResult result =
      modalfold({"run", example_scene("quarter_square.json"), "--modes", "1", "--steps", "2",
                 "--max-linearised-angle", "20", "--tile", "1x1", "--out", out, "-q"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const TriangleMesh whole = read(out + "/mode_1/step_002.obj");
  // Two planes: 4 copies of the 11 × 11-vertex part, welded along the planes.
  EXPECT_EQ(whole.vertex_count(), 21 * 21);
  EXPECT_EQ(whole.face_count(), 4 * 200);
  EXPECT_GT(whole.vertices.col(2).cwiseAbs().maxCoeff(), 1e-3) << "the part did not fold";
  // Centred at its centroid, the whole is symmetric about x = 0 and y = 0.
  for (int v = 0; v < whole.vertex_count(); ++v) {
    const Eigen::RowVector3d p = whole.vertices.row(v);
    ASSERT_TRUE(has_vertex(whole, Eigen::RowVector3d(-p.x(), p.y(), p.z()))) << v;
    ASSERT_TRUE(has_vertex(whole, Eigen::RowVector3d(p.x(), -p.y(), p.z()))) << v;
  }
  for (const char* file : {"sequence.glb", "sequence.fold", "pattern.svg", "filmstrip.png"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/mode_1/" + file)) << file;
  }
}

TEST_F(CliTile, BadValuesAndScenesAreOneLineErrors) {
  for (const char* tile : {"3", "0x2", "2x", "x2", "axb", "33x1", "2x2x2", "-1x2"}) {
    expect_tile_error("periodic_cell.json", tile);
  }
  expect_tile_error("quarter_square.json", "2x2");      // a mirrored whole is one copy
  expect_tile_error("orthotropic_square.json", "1x1");  // no periodic or mirror boundary
}

}  // namespace
}  // namespace modalfold
