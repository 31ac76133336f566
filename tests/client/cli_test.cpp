// The `modalfold` binary end to end, on a small scene written into each test's temp folder:
// the output contracts (modes --json keys, extrapolate --json fields, --out files), exit codes
// and the one-line error policy, remote vs embedded numbers, and every file `run` promises.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "client/export/gltf_export.h"
#include "client/export/png_io.h"
#include "client/export/report_html.h"
#include "client_test_support.h"
#include "core/mesh/mesh_io.h"

namespace modalfold {
namespace {

using client_test::Daemon;
using client_test::lines_of;
using client_test::ProcessResult;
using client_test::read_file;
using client_test::TempDir;
using nlohmann::json;

const std::vector<std::string> kStepFields = {"step",
                                              "coefficient",
                                              "max_fold_angle_deg",
                                              "aimed_fold_angle_deg",
                                              "energy",
                                              "max_in_plane_strain",
                                              "displacement_norm",
                                              "newton_iterations",
                                              "residual",
                                              "converged",
                                              "stable"};
/// The CSV's columns: the step fields with the energy split into its parts.
std::vector<std::string> csv_columns() {
  std::vector<std::string> columns;
  for (const std::string& field : kStepFields) {
    if (field != "energy") {
      columns.push_back(field);
      continue;
    }
    for (const char* part : {"energy_membrane", "energy_bending", "energy_contact", "energy_total"})
      columns.push_back(part);
  }
  return columns;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = (dir_ / "small.json").string();
    client_test::write_file(scene_, client_test::kSmallSceneJson);
  }
  ProcessResult modalfold(const std::vector<std::string>& args) {
    return client_test::run_program(MODALFOLD_CLI_PATH, args, dir_.path());
  }
  /// Asserts the error policy: the exit code and exactly one stderr line "modalfold: ...",
  /// which names `what` (the field or flag at fault, and what is wrong with it) when given.
  void expect_error(const ProcessResult& result, int exit_code, const std::string& what = {}) {
    EXPECT_EQ(result.exit_code, exit_code) << result.err;
    const std::vector<std::string> lines = lines_of(result.err);
    ASSERT_EQ(lines.size(), 1u) << result.err;
    EXPECT_EQ(lines[0].rfind("modalfold: ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(what), std::string::npos)
        << "expected '" << what << "' in: " << lines[0];
  }

  TempDir dir_;
  std::string scene_;
};

/// Polls until `path` exists; false after `timeout` (scaled: support/time_scale.h).
bool appears(const std::filesystem::path& path, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + modalfold::testing::scaled(timeout);
  while (!std::filesystem::exists(path)) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

std::size_t count_step_meshes(const std::filesystem::path& dir) {
  std::size_t count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("step_", 0) == 0 && entry.path().extension() == ".obj") ++count;
  }
  return count;
}

/// Sends SIGINT once `first_steps_written` exists, and checks the documented outcome: exit
/// 130 by itself (not killed by the signal), one stderr line, no hang.
ProcessResult interrupt_when_written(const client_test::Spawned& child,
                                     const std::filesystem::path& first_steps_written) {
  EXPECT_GT(child.pid, 0);
  const bool started = appears(first_steps_written, std::chrono::seconds(120));
  EXPECT_TRUE(started) << read_file(child.err);
  if (started) kill(child.pid, SIGINT);
  const ProcessResult result = client_test::wait_program(child, std::chrono::seconds(60));
  EXPECT_EQ(result.term_signal, 0) << "the process died of a signal";
  EXPECT_EQ(result.exit_code, 130) << result.err;
  const std::vector<std::string> lines = lines_of(result.err);
  EXPECT_EQ(lines, std::vector<std::string>{"modalfold: interrupted"}) << result.err;
  return result;
}

TEST_F(Cli, ModesJsonIsOneObjectWithTheContractKeys) {
  ProcessResult result = modalfold({"modes", scene_, "--count", "10", "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::vector<std::string> lines = lines_of(result.out);
  ASSERT_EQ(lines.size(), 1u) << result.out;
  const json modes = json::parse(lines[0]);
  for (const char* key : {"eigenvalues", "rigid_mode_count", "residuals", "seconds"}) {
    EXPECT_TRUE(modes.contains(key)) << key;
  }
  EXPECT_EQ(modes["eigenvalues"].size(), 10u);
  EXPECT_EQ(modes["residuals"].size(), 10u);
  EXPECT_EQ(modes["rigid_mode_count"].get<int>(), 6);
}

TEST_F(Cli, ModesTableWithoutJson) {
  ProcessResult result = modalfold({"modes", scene_, "--count", "8", "--mass", "none", "--quiet"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("rigid"), std::string::npos);
  EXPECT_NE(result.out.find("flexible"), std::string::npos);
  EXPECT_TRUE(result.err.empty()) << "--quiet: " << result.err;
}

TEST_F(Cli, ExtrapolateJsonLinesHaveEveryContractField) {
  ProcessResult result = modalfold({"extrapolate", scene_, "--mode", "6", "--max-linearised-angle",
                                    "30", "--steps", "3", "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::vector<std::string> lines = lines_of(result.out);
  ASSERT_EQ(lines.size(), 3u) << result.out;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const json step = json::parse(lines[k]);
    for (const std::string& field : kStepFields) EXPECT_TRUE(step.contains(field)) << field;
    for (const char* part : {"membrane", "bending", "contact", "total"}) {
      EXPECT_TRUE(step["energy"].contains(part)) << part;
    }
    EXPECT_EQ(step["step"].get<int>(), static_cast<int>(k) + 1);
    EXPECT_TRUE(step["converged"].get<bool>());
    // Contact is auto by default: the step spent some of its time in the contact term, from
    // the core through the wire to this line.
    EXPECT_GT(step["contact_seconds"].get<double>(), 0.0);
    EXPECT_LT(step["contact_seconds"].get<double>(), step["seconds"].get<double>());
  }
}

TEST_F(Cli, ExtrapolateBlendsModesWithWeights) {
  ProcessResult result = modalfold({"extrapolate", scene_, "--mode", "6", "--mode", "7:0.5",
                                    "--max-coefficient", "0.5", "--steps", "2", "--json", "-q"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  ASSERT_EQ(lines_of(result.out).size(), 2u);
  EXPECT_NEAR(json::parse(lines_of(result.out)[1])["coefficient"].get<double>(), 0.5, 1e-12);
}

TEST_F(Cli, MeshFormatPlyWritesBinaryPlyStepsThatLoadBack) {
  const std::string out = (dir_ / "ply").string();
  ProcessResult result =
      modalfold({"extrapolate", scene_, "--mode", "7", "--max-linearised-angle", "20", "--steps",
                 "2", "--out", out, "--mesh-format", "ply", "-q"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  for (const char* name : {"step_001.ply", "step_002.ply"}) {
    StatusOr<TriangleMesh> mesh = read_mesh((dir_ / "ply" / name).string());
    ASSERT_TRUE(mesh.ok()) << mesh.status().to_string();
    EXPECT_EQ(mesh->vertex_count(), client_test::kSmallVertexCount) << name;
    EXPECT_NE(read_file(dir_ / "ply" / name).find("binary_little_endian"), std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "ply" / "step_001.obj"));
  expect_error(modalfold({"extrapolate", scene_, "--mode", "7", "--max-linearised-angle", "20",
                          "--mesh-format", "stl"}),
               2);
}

TEST_F(Cli, ExtrapolateOutWritesStepMeshesAndCsv) {
  const std::string out = (dir_ / "fold").string();
  ProcessResult result = modalfold({"extrapolate", scene_, "--mode", "7", "--max-linearised-angle",
                                    "20", "--steps", "3", "--out", out, "--method", "linear"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  for (const char* name : {"step_001.obj", "step_002.obj", "step_003.obj"}) {
    int vertices = 0;
    for (const std::string& line : lines_of(read_file(dir_ / "fold" / name))) {
      vertices += line.rfind("v ", 0) == 0;
    }
    EXPECT_EQ(vertices, client_test::kSmallVertexCount) << name;
  }
  const std::vector<std::string> csv = lines_of(read_file(dir_ / "fold" / "steps.csv"));
  ASSERT_EQ(csv.size(), 4u);
  std::set<std::string> header;
  std::stringstream columns(csv[0]);
  for (std::string column; std::getline(columns, column, ',');) header.insert(column);
  for (const std::string& column : csv_columns()) EXPECT_TRUE(header.count(column)) << column;
}

TEST_F(Cli, MeshFileBecomesADefaultScene) {
  ProcessResult result =
      modalfold({"modes", std::string(MODALFOLD_EXAMPLES_DIR) + "/meshes/square20x20.obj",
                 "--count", "8", "--json", "--quality", "draft"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(json::parse(result.out)["rigid_mode_count"].get<int>(), 6);
}

TEST_F(Cli, BadInputIsExitTwoWithOneLine) {
  expect_error(modalfold({"modes", (dir_ / "missing.json").string()}), 2,
               "missing.json': no such file");
  expect_error(modalfold({"modes", scene_, "--mass", "heavy"}), 2,
               "--mass: heavy not in {lumped,none}");
  expect_error(modalfold({"modes", scene_, "--count", "-3"}), 2, "--count: must be > 0, got -3");
  expect_error(modalfold({"modes", scene_, "--thickness", "-0.001"}), 2,
               "material.isotropic.thickness: must be > 0 [m], got -0.001");
  // A modulus the eigen solver cannot square (it used to end in "eigen decomposition failed").
  expect_error(modalfold({"modes", scene_, "--youngs", "1e300"}), 2,
               "material: the membrane stiffness");
  expect_error(modalfold({"modes", scene_, "--no-such-flag"}), 2, "not expected: --no-such-flag");
  expect_error(modalfold({"extrapolate", scene_, "--mode", "9999", "--max-linearised-angle", "30"}),
               2, "--mode 9999: out of range");
  expect_error(modalfold({"extrapolate", scene_, "--mode", "6"}), 2,  // no schedule end
               "[--max-fold-angle,--max-linearised-angle,--max-coefficient] is required");
  expect_error(modalfold({"extrapolate", scene_, "--mode", "6", "--max-linearised-angle", "30",
                          "--max-coefficient", "1"}),
               2, "is required and 2 were given");
  expect_error(modalfold({"extrapolate", scene_, "--mode", "six", "--max-linearised-angle", "30"}),
               2, "--mode 'six': expected K or K:weight");
  // A coefficient far past a full turn of fold (it used to hang in the hinge energy).
  expect_error(
      modalfold({"extrapolate", scene_, "--mode", "6", "--max-coefficient", "1e300", "--quiet"}), 2,
      "schedule.max_coefficient: 1e+300 is a linearised fold angle");
  expect_error(modalfold({"design", scene_, "--modes", "6", "--sphere", "0,0,0"}), 2,
               "--sphere: expected 4 comma-separated numbers, got 3");
  expect_error(modalfold({"design", scene_, "--modes", "6"}), 2,  // no target at all
               "give a target: --sphere, --box or --target");
  // A start past a full turn of fold: found inside the job, once the modes exist, and still
  // bad input (it used to end as a numerical failure, exit 1).
  expect_error(modalfold({"design", scene_, "--modes", "6,7", "--sphere", "0,0,0,0.05", "--initial",
                          "1e300,0", "--quiet"}),
               2, "initial_coefficients: a linearised fold angle");
  expect_error(modalfold({"sessions", "show", "no-such-session"}), 2,
               "session_id: no session \"no-such-session\"");
  client_test::write_file(dir_ / "broken.json", "{\"mesh\": {\"rectangle\": {\"nx\": 0}}}");
  expect_error(modalfold({"modes", (dir_ / "broken.json").string()}), 2,
               "mesh.rectangle.width: must be > 0 [m], got 0");
  expect_error(modalfold({"bogus-command"}), 2, "A subcommand is required");
  // Nine million vertices, 18 million faces: refused by the (embedded) server's limit before
  // anything is built (the CLI used to build the sheet locally first, for minutes and
  // gigabytes).
  client_test::write_file(
      dir_ / "huge.json",
      "{\"mesh\": {\"rectangle\": {\"width\": 0.1, \"height\": 0.1, \"nx\": 3000, \"ny\": 3000}}}");
  const ProcessResult huge = modalfold({"modes", (dir_ / "huge.json").string(), "--quiet"});
  expect_error(huge, 2);
  EXPECT_NE(huge.err.find("faces exceed the limit of 8000000 (--max-faces)"), std::string::npos)
      << huge.err;
  const ProcessResult limited = modalfold({"modes", scene_, "--max-vertices", "10", "--quiet"});
  expect_error(limited, 2);
  EXPECT_NE(limited.err.find("exceed the limit of 10"), std::string::npos) << limited.err;
}

TEST_F(Cli, SmallAndStrayVertexMeshesWork) {
  // One triangle: all 8 modes that can be asked for (it used to fail: too small for Lanczos),
  // and a clear refusal to fold a sheet without hinges (it used to crash).
  client_test::write_file(dir_ / "triangle.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n");
  const ProcessResult modes =
      modalfold({"modes", (dir_ / "triangle.obj").string(), "--json", "--quiet"});
  ASSERT_EQ(modes.exit_code, 0) << modes.err;
  EXPECT_EQ(json::parse(modes.out)["eigenvalues"].size(), 8u);
  const ProcessResult fold = modalfold({"extrapolate", (dir_ / "triangle.obj").string(), "--mode",
                                        "6", "--max-linearised-angle", "30", "--quiet"});
  expect_error(fold, 2);
  EXPECT_NE(fold.err.find("no hinge"), std::string::npos) << fold.err;
  const ProcessResult fit = modalfold({"design", (dir_ / "triangle.obj").string(), "--modes", "6",
                                       "--sphere", "0,0,0,1", "--quiet"});
  expect_error(fit, 2);  // it used to "succeed" at the flat sheet
  EXPECT_NE(fit.err.find("no hinge"), std::string::npos) << fit.err;
  // A vertex no face uses (as exporters leave them): held in place, the modes unchanged.
  client_test::write_file(
      dir_ / "stray.obj",
      "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nv 0.05 0.05 0.01\nf 1 2 3\nf 2 4 3\n");
  const ProcessResult stray =
      modalfold({"extrapolate", (dir_ / "stray.obj").string(), "--mode", "6",
                 "--max-linearised-angle", "30", "--steps", "2", "--json", "--quiet"});
  ASSERT_EQ(stray.exit_code, 0) << stray.err;
  EXPECT_TRUE(json::parse(stray.out.substr(0, stray.out.find('\n')))["converged"].get<bool>());
}

TEST_F(Cli, RigidModeIsRejectedAsBadInput) {
  ProcessResult result =
      modalfold({"extrapolate", scene_, "--mode", "2", "--max-linearised-angle", "30", "--quiet"});
  expect_error(result, 2);
  EXPECT_NE(result.err.find("rigid"), std::string::npos);
  // run's fold modes: the message names where the rigid mode was given.
  std::string with_rigid_fold = client_test::kSmallSceneJson;
  with_rigid_fold.insert(with_rigid_fold.rfind('}'), R"(, "run": {"foldModes": [6, 1]})");
  client_test::write_file((dir_ / "rigid_fold.json").string(), with_rigid_fold);
  const std::string out = (dir_ / "out").string();
  const ProcessResult from_scene =
      modalfold({"run", (dir_ / "rigid_fold.json").string(), "--out", out, "--quiet"});
  expect_error(from_scene, 2);
  EXPECT_NE(from_scene.err.find("run.fold_modes 1: a rigid-body mode"), std::string::npos)
      << from_scene.err;
  const ProcessResult from_flag =
      modalfold({"run", scene_, "--out", out, "--modes", "7,3", "--quiet"});
  expect_error(from_flag, 2);
  EXPECT_NE(from_flag.err.find("--modes 3: a rigid-body mode"), std::string::npos) << from_flag.err;
}

TEST_F(Cli, DeadServerIsExitThreeWithOneLine) {
  expect_error(modalfold({"modes", scene_, "--server", "127.0.0.1:1"}), 3);
  expect_error(modalfold({"health", "--server", "127.0.0.1:1"}), 3);
  expect_error(modalfold({"sessions", "list", "--server", "127.0.0.1:1"}), 3);
}

TEST_F(Cli, RefusedTokenIsExitTwoWithOneLine) {
  client_test::write_file(dir_ / "token", "right-token\n");
  client_test::write_file(dir_ / "wrong", "wrong-token\n");
  Daemon daemon(MODALFOLDD_PATH, dir_.path(), {"--auth-token-file", (dir_ / "token").string()});
  ASSERT_TRUE(daemon.running()) << daemon.log();
  const ProcessResult none = modalfold({"sessions", "list", "--server", daemon.address()});
  expect_error(none, 2);
  EXPECT_NE(none.err.find("not authenticated"), std::string::npos) << none.err;
  expect_error(modalfold({"sessions", "list", "--server", daemon.address(), "--token-file",
                          (dir_ / "wrong").string()}),
               2, "invalid bearer token");
  const ProcessResult right = modalfold({"sessions", "list", "--server", daemon.address(),
                                         "--token-file", (dir_ / "token").string()});
  EXPECT_EQ(right.exit_code, 0) << right.err;
}

TEST_F(Cli, CtrlCDuringExtrapolateKeepsTheStepsSoFar) {
  const std::filesystem::path out = dir_ / "steps";
  const client_test::Spawned child = client_test::spawn_program(
      MODALFOLD_CLI_PATH,
      {"extrapolate", scene_, "--mode", "6", "--max-linearised-angle", "90", "--steps", "5000",
       "--out", out.string(), "--json", "--quiet"},
      dir_.path());
  const ProcessResult result = interrupt_when_written(child, out / "step_002.obj");
  // Every step reported before the interrupt is on stdout, in steps.csv and as a mesh.
  const std::size_t meshes = count_step_meshes(out);
  EXPECT_GE(meshes, 2u);
  EXPECT_LT(meshes, 5000u);
  const std::vector<std::string> rows = lines_of(read_file(out / "steps.csv"));
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.size() - 1, meshes);  // after the header
  const std::vector<std::string> printed = lines_of(result.out);
  EXPECT_EQ(printed.size(), meshes);
  for (std::size_t i = 0; i < printed.size(); ++i) {
    EXPECT_EQ(json::parse(printed[i])["step"], static_cast<int>(i) + 1) << printed[i];
  }
}

TEST_F(Cli, CtrlCDuringRunKeepsWhatWasWritten) {
  const std::filesystem::path out = dir_ / "run";
  const client_test::Spawned child =
      client_test::spawn_program(MODALFOLD_CLI_PATH,
                                 {"run", scene_, "--out", out.string(), "--modes", "6", "--steps",
                                  "5000", "--max-linearised-angle", "90", "--quiet"},
                                 dir_.path());
  interrupt_when_written(child, out / "mode_6" / "step_002.obj");
  EXPECT_TRUE(json::parse(read_file(out / "modes.json")).contains("eigenvalues"));
  const std::size_t meshes = count_step_meshes(out / "mode_6");
  EXPECT_GE(meshes, 2u);
  EXPECT_EQ(lines_of(read_file(out / "mode_6" / "steps.csv")).size() - 1, meshes);
  EXPECT_FALSE(std::filesystem::exists(out / "report.html"));  // the run did not pretend to end
}

TEST_F(Cli, AdminCommandsWorkOnTheEmbeddedServer) {
  ProcessResult health = modalfold({"health"});
  EXPECT_EQ(health.exit_code, 0) << health.err;
  EXPECT_EQ(lines_of(health.out), std::vector<std::string>{"SERVING"});
  ProcessResult sessions = modalfold({"sessions", "list"});
  EXPECT_EQ(sessions.exit_code, 0) << sessions.err;
  ProcessResult jobs = modalfold({"jobs", "list"});
  EXPECT_EQ(jobs.exit_code, 0) << jobs.err;
  expect_error(modalfold({"jobs", "watch", "no-such-job"}), 2, "job_id: no job \"no-such-job\"");
}

TEST_F(Cli, JobsDeleteRemovesTheRecord) {
  const std::string data = (dir_ / "data").string();
  // The job's outcome does not matter here (a numerical failure is exit 1), only its record.
  const ProcessResult design =
      modalfold({"design", scene_, "--modes", "6", "--sphere", "0,0,0,0.09", "--max-iterations",
                 "1", "--json", "--data-dir", data, "-q"});
  ASSERT_NE(design.exit_code, 2) << design.err;
  const std::vector<std::string> jobs =
      lines_of(modalfold({"jobs", "list", "--data-dir", data}).out);
  ASSERT_EQ(jobs.size(), 1u);
  const std::string id = jobs[0].substr(0, jobs[0].find('\t'));
  ProcessResult deleted = modalfold({"jobs", "delete", id, "--data-dir", data});
  EXPECT_EQ(deleted.exit_code, 0) << deleted.err;
  EXPECT_EQ(lines_of(deleted.out), std::vector<std::string>{"deleted " + id});
  EXPECT_TRUE(lines_of(modalfold({"jobs", "list", "--data-dir", data}).out).empty());
  expect_error(modalfold({"jobs", "delete", id, "--data-dir", data}), 2,  // NOT_FOUND
               "job_id: no job");
}

TEST_F(Cli, SessionsPersistInADataDir) {
  const std::string data = (dir_ / "data").string();
  ASSERT_EQ(modalfold({"modes", scene_, "--count", "8", "--data-dir", data, "-q"}).exit_code, 0);
  ProcessResult list = modalfold({"sessions", "list", "--data-dir", data});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  const std::vector<std::string> lines = lines_of(list.out);
  ASSERT_EQ(lines.size(), 1u) << list.out;
  const std::string id = lines[0].substr(0, lines[0].find('\t'));
  ProcessResult show = modalfold({"sessions", "show", id, "--data-dir", data});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_EQ(json::parse(show.out)["scene"]["name"].get<std::string>(), "small");
  EXPECT_EQ(modalfold({"sessions", "delete", id, "--data-dir", data}).exit_code, 0);
  EXPECT_TRUE(lines_of(modalfold({"sessions", "list", "--data-dir", data}).out).empty());
}

TEST_F(Cli, RemoteAndEmbeddedModesJsonAgree) {
  Daemon daemon(MODALFOLDD_PATH, dir_.path());
  ASSERT_TRUE(daemon.running()) << daemon.log();
  ProcessResult remote =
      modalfold({"modes", scene_, "--count", "12", "--json", "--server", daemon.address()});
  ProcessResult embedded = modalfold({"modes", scene_, "--count", "12", "--json"});
  ASSERT_EQ(remote.exit_code, 0) << remote.err;
  ASSERT_EQ(embedded.exit_code, 0) << embedded.err;
  json a = json::parse(remote.out);
  json b = json::parse(embedded.out);
  for (const char* key :
       {"eigenvalues", "rigid_mode_count", "residuals", "degenerate_groups", "shift"}) {
    EXPECT_EQ(a[key], b[key]) << key;
  }
  ProcessResult health = modalfold({"health", "--server", daemon.address()});
  EXPECT_EQ(health.exit_code, 0) << health.err;
  // Nothing is left behind on the server by a one-shot command.
  ProcessResult sessions = modalfold({"sessions", "list", "--server", daemon.address()});
  EXPECT_EQ(sessions.exit_code, 0);
  EXPECT_TRUE(lines_of(sessions.out).empty()) << sessions.out;
}

TEST_F(Cli, RunWritesEveryPromisedFile) {
  const std::filesystem::path out = dir_ / "run";
  ProcessResult result = modalfold({"run", scene_, "--out", out.string(), "--modes", "6,7",
                                    "--steps", "3", "--max-linearised-angle", "40"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("converged"), std::string::npos) << result.out;  // the summary table

  const json modes = json::parse(read_file(out / "modes.json"));
  EXPECT_TRUE(modes.contains("eigenvalues"));
  for (int mode : {6, 7}) {
    const std::filesystem::path dir = out / ("mode_" + std::to_string(mode));
    for (const char* name :
         {"step_001.obj", "step_002.obj", "step_003.obj", "steps.csv", "filmstrip.png", "plot.png",
          "sequence.glb", "sequence.fold", "pattern.svg"}) {
      EXPECT_TRUE(std::filesystem::is_regular_file(dir / name)) << dir / name;
    }
    for (const char* png : {"filmstrip.png", "plot.png"}) {
      StatusOr<Image> image = read_png((dir / png).string());
      ASSERT_TRUE(image.ok()) << image.status().to_string();
      EXPECT_GT(image->width, 0);
      EXPECT_GT(image->height, 0);
    }
    StatusOr<GlbSummary> glb = inspect_glb((dir / "sequence.glb").string());
    ASSERT_TRUE(glb.ok()) << glb.status().to_string();
    EXPECT_EQ(glb->morph_target_count, 3);
    EXPECT_EQ(glb->vertex_count, client_test::kSmallVertexCount);
    const json fold = json::parse(read_file(dir / "sequence.fold"));
    for (const char* key : {"file_spec", "file_creator", "vertices_coords", "faces_vertices",
                            "edges_vertices", "edges_assignment", "file_frames"}) {
      EXPECT_TRUE(fold.contains(key)) << key;
    }
    EXPECT_EQ(fold["file_frames"].size(), 3u);
    EXPECT_NE(read_file(dir / "pattern.svg").find("<svg"), std::string::npos);
    EXPECT_EQ(lines_of(read_file(dir / "steps.csv")).size(), 4u);
  }
  const std::string report = read_file(out / "report.html");
  ASSERT_FALSE(report.empty());
  const std::vector<std::string> referenced = referenced_files(report);
  EXPECT_FALSE(referenced.empty());
  for (const std::string& file : referenced) {
    EXPECT_TRUE(std::filesystem::is_regular_file(out / file)) << file;
  }
}

TEST_F(Cli, DesignPrintsIterationsAndAFinalLine) {
  ProcessResult result =
      modalfold({"design", scene_, "--modes", "6,7", "--sphere", "0,0,0,0.09", "--max-iterations",
                 "3", "--json", "--out", (dir_ / "design").string()});
  const std::vector<std::string> lines = lines_of(result.out);
  ASSERT_FALSE(lines.empty()) << result.err;
  const json last = json::parse(lines.back());
  ASSERT_TRUE(last.value("final", false)) << lines.back();
  for (const char* key : {"coefficients", "objective", "stop_reason"})
    EXPECT_TRUE(last.contains(key)) << key;
  if (result.exit_code == 0) {
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
      const json iteration = json::parse(lines[i]);
      for (const char* key :
           {"iteration", "objective", "gradient_norm", "inside_fraction", "coefficients"}) {
        EXPECT_TRUE(iteration.contains(key)) << key;
      }
    }
    EXPECT_TRUE(std::filesystem::is_regular_file(dir_ / "design" / "design.json"));
  } else {
    EXPECT_EQ(result.exit_code, 1) << result.err;  // a failed job: numerical, not bad input
  }
}

/// Objectives of the first iteration line and of the final line of a `design --json` run
/// (NaN where the output has not that shape, which fails any comparison).
std::pair<double, double> first_and_final_objective(const ProcessResult& result) {
  const double missing = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::string> lines = lines_of(result.out);
  EXPECT_GE(lines.size(), 2u) << result.out;
  if (lines.size() < 2) return {missing, missing};
  const json first = json::parse(lines.front());
  const json last = json::parse(lines.back());
  EXPECT_TRUE(last.value("final", false)) << lines.back();
  return {first.value("objective", missing), last.value("objective", missing)};
}

TEST_F(Cli, DesignWithOnlyABoxTargetLowersTheObjective) {
  ProcessResult result =
      modalfold({"design", scene_, "--modes", "6,7", "--box=-0.085,-0.085,-0.06,0.085,0.085,0.06",
                 "--max-iterations", "5", "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto [first, last] = first_and_final_objective(result);
  EXPECT_LT(last, first);
}

TEST_F(Cli, DesignTowardAFoldOfTheSameSheetFindsItsMode) {
  // The target is a fold of this very sheet, written by extrapolate: --target must accept a
  // mesh with the sheet's vertices (it was once compared against the mode count instead).
  const std::filesystem::path folded = dir_ / "folded";
  const ProcessResult fold =
      modalfold({"extrapolate", scene_, "--mode", "6", "--max-linearised-angle", "20", "--steps",
                 "2", "--out", folded.string(), "--quiet"});
  ASSERT_EQ(fold.exit_code, 0) << fold.err;
  ProcessResult result =
      modalfold({"design", scene_, "--modes", "6", "--target", (folded / "step_002.obj").string(),
                 "--max-iterations", "20", "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto [first, last] = first_and_final_objective(result);
  EXPECT_LT(last, 1e-2 * first);
}

TEST_F(Cli, MaxFoldAngleIsTheMeasuredAngleReached) {
  const std::filesystem::path out = dir_ / "measured";
  const ProcessResult result =
      modalfold({"extrapolate", scene_, "--mode", "6", "--max-fold-angle", "30", "--steps", "3",
                 "--json", "--out", out.string(), "--quiet"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::vector<std::string> lines = lines_of(result.out);
  ASSERT_EQ(lines.size(), 3u) << result.out;
  const json last = json::parse(lines.back());
  EXPECT_NEAR(last["max_fold_angle_deg"].get<double>(), 30.0, 0.5);
  EXPECT_EQ(last["aimed_fold_angle_deg"].get<double>(), 30.0);
  const std::vector<std::string> csv = lines_of(read_file(out / "steps.csv"));
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_NE(csv[0].find("aimed_fold_angle_deg"), std::string::npos) << csv[0];

  // The linearised schedule: the same coefficient per step as before issue #25, no aim.
  const ProcessResult linearised =
      modalfold({"extrapolate", scene_, "--mode", "6", "--max-linearised-angle", "30", "--steps",
                 "3", "--json", "--quiet"});
  ASSERT_EQ(linearised.exit_code, 0) << linearised.err;
  const json linear_last = json::parse(lines_of(linearised.out).back());
  EXPECT_EQ(linear_last["aimed_fold_angle_deg"].get<double>(), 0.0);
  EXPECT_GT(std::abs(linear_last["max_fold_angle_deg"].get<double>() - 30.0), 0.5)
      << "the linearised angle is not the angle reached";
}

TEST_F(Cli, FoldAnglesOutOfRangeExitTwoNamingTheFlag) {
  for (const char* value : {"180", "200", "0", "-5"}) {
    for (const char* command : {"extrapolate", "run"}) {
      std::vector<std::string> args = {command, scene_,  "--max-fold-angle",
                                       value,   "--out", (dir_ / "bad").string()};
      if (std::string(command) == "extrapolate") args.insert(args.end(), {"--mode", "6"});
      const ProcessResult result = modalfold(args);
      expect_error(result, 2);
      EXPECT_NE(result.err.find("--max-fold-angle"), std::string::npos)
          << command << " " << value << ": " << result.err;
    }
  }
  const ProcessResult linearised =
      modalfold({"extrapolate", scene_, "--mode", "6", "--max-linearised-angle", "360"});
  expect_error(linearised, 2);
  EXPECT_NE(linearised.err.find("--max-linearised-angle"), std::string::npos) << linearised.err;
  expect_error(modalfold({"extrapolate", scene_, "--mode", "6", "--max-fold-angle", "30",
                          "--max-linearised-angle", "30"}),
               2, "is required and 2 were given");
}

TEST_F(Cli, RunStatesTheAngleAskedAndReached) {
  const std::filesystem::path out = dir_ / "run_measured";
  const ProcessResult result = modalfold({"run", scene_, "--out", out.string(), "--modes", "6",
                                          "--steps", "3", "--max-fold-angle", "30", "--quiet"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("asked[deg]"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("reached[deg]"), std::string::npos) << result.out;
  const std::string report = read_file(out / "report.html");
  EXPECT_NE(report.find("a measured fold angle of 30.0 degrees"), std::string::npos);
  const std::string section = "fold angle asked 30.0 degrees (measured), reached ";
  const std::size_t at = report.find(section);
  ASSERT_NE(at, std::string::npos);
  EXPECT_NEAR(std::stod(report.substr(at + section.size(), 5)), 30.0, 0.55)
      << "tolerance 0.5, printed to 0.1";

  const ProcessResult linearised =
      modalfold({"run", scene_, "--out", (dir_ / "run_linearised").string(), "--modes", "6",
                 "--steps", "3", "--max-linearised-angle", "30", "--quiet"});
  ASSERT_EQ(linearised.exit_code, 0) << linearised.err;
  EXPECT_NE(linearised.out.find("30.0L"), std::string::npos) << linearised.out;
  EXPECT_NE(read_file(dir_ / "run_linearised" / "report.html")
                .find("a linearised fold angle of 30.0 degrees"),
            std::string::npos);
}

}  // namespace
}  // namespace modalfold
