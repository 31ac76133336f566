// modalfold run SCENE [--out DIR] [--server ADDR] [--modes K1,K2,..] [--max-fold-angle DEG |
//   --max-linearised-angle DEG] [--fold-angle-tolerance DEG]
//   [--steps N] [--tile MxN]: the main job — modes, strain-space folds with their linear
//   baselines, files.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "client/cli/commands.h"
#include "client/cli/extrapolation_run.h"
#include "client/cli/run_outputs.h"
#include "client/cli/step_display.h"
#include "client/cli/step_output.h"
#include "scene/run_defaults.h"

namespace modalfold::cli {
namespace {

struct RunFlags {
  SceneFlags scene;
  ConnectionFlags connection;
  std::string out;
  std::string modes;
  std::optional<double> max_fold_angle;
  std::optional<double> max_linearised_angle;
  double fold_angle_tolerance = 0.0;
  std::optional<int> steps;
  std::string mass = "lumped";
  std::string tile;
  std::string mesh_format = "obj";
};

/// The scene name as one folder name (no separators, not empty, not "." or "..").
std::string folder_name(std::string name) {
  for (char& c : name) {
    if (c == '/' || c == '\\' || c == '\0') c = '_';
  }
  if (name.empty() || name == "." || name == "..") name = "scene";
  return name;
}

/// The scene's run plan with the flags on top (fold modes may still be empty: the first
/// flexible ones, known once the modes are computed).
struct Plan {
  int mode_count = scene::kDefaultModeCount;
  std::vector<int> fold_modes;
  /// Where fold_modes came from, for error messages: the flag or the scene's field.
  std::string fold_modes_origin = "run.fold_modes";
  /// The fold angle asked: measured (the last step's largest fold angle), or linearised.
  double max_fold_angle_deg = scene::kDefaultMaxFoldAngleDeg;
  bool linearised = false;
  double fold_angle_tolerance_deg = 0.0;  ///< 0 = the server's default
  int steps = scene::kDefaultRunSteps;
  std::string mesh_format = "obj";  ///< of the per-step meshes
};

StatusOr<Plan> make_plan(const RunFlags& flags, const v1::RunPlan& run) {
  Plan plan;
  if (run.mode_count() > 0) plan.mode_count = run.mode_count();
  plan.fold_modes.assign(run.fold_modes().begin(), run.fold_modes().end());
  if (!flags.modes.empty()) {
    StatusOr<std::vector<int>> modes = parse_int_list(flags.modes, "--modes");
    if (!modes.ok()) return modes.status();
    plan.fold_modes = *modes;
    plan.fold_modes_origin = "--modes";
  }
  // A flag overrides the scene; the measured flag wins over the linearised one (CLI11 keeps
  // them exclusive anyway).
  if (run.max_fold_angle_deg() > 0) plan.max_fold_angle_deg = run.max_fold_angle_deg();
  if (run.max_linearised_fold_angle_deg() > 0) {
    plan.max_fold_angle_deg = run.max_linearised_fold_angle_deg();
    plan.linearised = true;
  }
  if (flags.max_linearised_angle) {
    plan.max_fold_angle_deg = *flags.max_linearised_angle;
    plan.linearised = true;
  }
  if (flags.max_fold_angle) {
    plan.max_fold_angle_deg = *flags.max_fold_angle;
    plan.linearised = false;
  }
  plan.fold_angle_tolerance_deg =
      flags.fold_angle_tolerance > 0 ? flags.fold_angle_tolerance : run.fold_angle_tolerance_deg();
  if (run.steps() > 0) plan.steps = run.steps();
  if (flags.steps) plan.steps = *flags.steps;
  plan.mesh_format = flags.mesh_format;
  return plan;
}

std::string angle_asked(const Plan& plan) {
  return plan.linearised
             ? fmt::format("a linearised fold angle of {:.1f} degrees", plan.max_fold_angle_deg)
             : fmt::format("a measured fold angle of {:.1f} degrees", plan.max_fold_angle_deg);
}

v1::ExtrapolateRequest fold_request(const SceneSession& session, const Plan& plan, int mode,
                                    v1::ExtrapolationMethod method, v1::MassModel mass,
                                    bool positions) {
  v1::ExtrapolateRequest request;
  request.set_session_id(session.id());
  v1::ModeWeight* weight = request.add_modes();
  weight->set_mode(mode);
  weight->set_weight(1.0);
  request.set_method(method);
  if (plan.linearised) {
    request.mutable_schedule()->set_max_linearised_fold_angle_deg(plan.max_fold_angle_deg);
  } else {
    request.mutable_schedule()->set_max_fold_angle_deg(plan.max_fold_angle_deg);
  }
  request.mutable_schedule()->set_fold_angle_tolerance_deg(plan.fold_angle_tolerance_deg);
  request.mutable_schedule()->set_steps(plan.steps);
  request.set_mass(mass);
  request.set_positions_every(positions ? 1 : 0);
  request.set_every_position(positions);  // each step's mesh is written
  request.set_positions_precision(v1::PRECISION_DOUBLE);
  return request;
}

/// Strain-space fold (with files as the steps arrive) and linear baseline of one mode.
/// A numerical failure part-way is recorded in the ModeRun, not returned.
StatusOr<ModeRun> run_mode(SceneSession& session, const StepDisplay& display, const Plan& plan,
                           int mode, double eigenvalue, v1::MassModel mass,
                           const std::filesystem::path& out_dir, Progress& progress) {
  ModeRun run;
  run.fold_angle_asked_deg = plan.max_fold_angle_deg;
  run.linearised = plan.linearised;
  run.mode = mode;
  run.eigenvalue = eigenvalue;
  run.sequence = display.sequence(fmt::format("{} mode {}", session.scene().name(), mode));
  const std::filesystem::path mode_dir = out_dir / run.folder();
  std::error_code error;
  std::filesystem::create_directories(mode_dir, error);
  if (error) return invalid_argument(fmt::format("'{}': {}", mode_dir.string(), error.message()));
  StatusOr<StepsCsvWriter> csv = StepsCsvWriter::create((mode_dir / "steps.csv").string());
  if (!csv.ok()) return csv.status();

  StatusOr<ExtrapolationSummary> strain = run_extrapolation(
      session, fold_request(session, plan, mode, v1::EXTRAPOLATION_METHOD_STRAIN_SPACE, mass, true),
      fmt::format("mode {} strain-space", mode), plan.steps, progress,
      [&](const StepRecord& step) -> Status {
        MODALFOLD_RETURN_IF_ERROR(csv->append(step));
        MODALFOLD_RETURN_IF_ERROR(display.write_step_mesh(
            step, (mode_dir / step_mesh_name(step.step, plan.mesh_format)).string()));
        run.sequence.frames.push_back(display.frame(step));
        StepRecord kept = step;
        kept.positions.resize(0);  // the frame holds them
        run.strain_steps.push_back(std::move(kept));
        return Status::ok_status();
      });
  if (!strain.ok()) return strain.status();
  run.strain_summary = *strain;
  if (!strain->completed) run.failure = "strain-space: " + strain->failure;

  // Under a measured angle the baseline runs to the fold's last coefficient in even steps
  // (X + c u has its own angle; the comparison is at equal c, as on a linearised schedule).
  v1::ExtrapolateRequest linear_request =
      fold_request(session, plan, mode, v1::EXTRAPOLATION_METHOD_LINEAR, mass, false);
  if (!plan.linearised && !run.strain_steps.empty()) {
    linear_request.mutable_schedule()->set_max_coefficient(run.strain_steps.back().coefficient);
  }
  StatusOr<ExtrapolationSummary> linear =
      run_extrapolation(session, linear_request, fmt::format("mode {} linear", mode), plan.steps,
                        progress, [&](const StepRecord& step) -> Status {
                          run.linear_steps.push_back(step);
                          return Status::ok_status();
                        });
  if (!linear.ok()) return linear.status();
  run.linear_summary = *linear;
  if (!linear->completed && run.failure.empty()) run.failure = "linear: " + linear->failure;

  MODALFOLD_RETURN_IF_ERROR(write_mode_files(mode_dir, run));
  return run;
}

std::string report_summary(const SceneSession& session, const ModesResult& modes,
                           const Plan& plan) {
  const v1::SessionSummary& summary = session.session().summary();
  return fmt::format(
      "Scene {}: {} vertices, {} faces, {} hinges. {} linear modes ({} mass), {} rigid. "
      "Each mode asked to fold to {} in {} steps by strain-space extrapolation, "
      "against the linear baseline X + c u {}; each section says the angle reached.",
      session.scene().name(), summary.vertex_count(), summary.face_count(), summary.hinge_count(),
      modes.eigenvalues.size(), mass_name(modes.mass), modes.rigid_mode_count, angle_asked(plan),
      plan.steps,
      plan.linearised ? "on the same schedule" : "in even steps up to the fold's last coefficient");
}

int run_run(const RunFlags& flags) {
  auto opened = SceneSession::open(flags.scene, flags.connection);
  if (!opened.ok()) return fail(opened.status());
  SceneSession& session = **opened;
  StatusOr<Plan> planned = make_plan(flags, session.scene().run());
  if (!planned.ok()) return fail(planned.status());
  Plan plan = *planned;
  StatusOr<StepDisplay> display = StepDisplay::create(session.sheet(), flags.tile);
  if (!display.ok()) return fail(display.status());
  const int mode_count = session.sheet().mode_count();
  int highest = 0;
  for (int mode : plan.fold_modes) {
    const Status range = check_mode_index(mode, plan.fold_modes_origin, mode_count, 0);
    if (!range.ok()) return fail(range);
    highest = std::max(highest, mode);
  }
  const std::filesystem::path out_dir =
      flags.out.empty() ? std::filesystem::path("out") / folder_name(session.scene().name())
                        : std::filesystem::path(flags.out);
  std::error_code error;
  std::filesystem::create_directories(out_dir, error);
  if (error)
    return fail(invalid_argument(fmt::format("--out '{}': {}", out_dir.string(), error.message())));

  Progress progress(Progress::detect(flags.connection.quiet));
  const v1::MassModel mass = parse_mass(flags.mass);
  const int count = std::min(mode_count, std::max(plan.mode_count, highest + 1));
  StatusOr<ModesResult> modes = compute_modes(session, count, mass, progress);
  if (!modes.ok()) return fail(modes.status());
  const int rigid = modes->rigid_mode_count;
  if (plan.fold_modes.empty()) {
    const int available = static_cast<int>(modes->eigenvalues.size()) - rigid;
    for (int k = 0; k < std::min(scene::kDefaultFoldModes, available); ++k)
      plan.fold_modes.push_back(rigid + k);
    if (plan.fold_modes.empty()) {
      return fail(invalid_argument(fmt::format(
          "the scene has no flexible mode among the {} computed", modes->eigenvalues.size())));
    }
  }
  for (int mode : plan.fold_modes) {
    const Status check = check_mode_index(mode, plan.fold_modes_origin, mode_count, rigid);
    if (!check.ok()) return fail(check);
  }

  nlohmann::ordered_json modes_file = modes_json(*modes, session.scene().name());
  modes_file["fold_modes"] = plan.fold_modes;
  modes_file[plan.linearised ? "max_linearised_fold_angle_deg" : "max_fold_angle_deg"] =
      plan.max_fold_angle_deg;
  modes_file["steps"] = plan.steps;
  if (Status written = write_json_file(out_dir / "modes.json", modes_file); !written.ok()) {
    return fail(written);
  }

  std::vector<ModeRun> runs;
  for (int mode : plan.fold_modes) {
    const double eigenvalue =
        mode < static_cast<int>(modes->eigenvalues.size()) ? modes->eigenvalues[mode] : 0.0;
    StatusOr<ModeRun> run =
        run_mode(session, *display, plan, mode, eigenvalue, mass, out_dir, progress);
    if (!run.ok()) return fail(run.status());
    runs.push_back(std::move(*run));
  }
  const Status report = write_run_report(out_dir, "modalfold run: " + session.scene().name(),
                                         report_summary(session, *modes, plan), runs);
  if (!report.ok()) return fail(report);

  std::cout << run_summary_table(runs) << "wrote " << (out_dir / "report.html").string()
            << std::endl;
  std::string failures;
  for (const ModeRun& run : runs) {
    if (!run.failure.empty())
      failures += fmt::format("{}mode {}: {}", failures.empty() ? "" : "; ", run.mode, run.failure);
  }
  if (!failures.empty()) return fail(numerical_failure("stopped early: " + failures));
  return kExitOk;
}

}  // namespace

Command add_run_command(CLI::App& app) {
  const auto [command, flags] = add_scene_command<RunFlags>(
      app, "run",
      "The main job: modes, strain-space folds and linear baselines, pictures and a report");
  command->add_option("--out", flags->out, "Output folder (default out/<scene name>)");
  command->add_option(
      "--modes", flags->modes,
      "Modes to fold, e.g. 6,7,9 (default: the scene's run plan, or the first 4 flexible)");
  CLI::Option* measured =
      command
          ->add_option(
              "--max-fold-angle", flags->max_fold_angle,
              fmt::format("Measured largest fold angle of each fold's last step [deg], in (0, {}) "
                          "(default: the scene's run plan, or {})",
                          kMaxMeasuredFoldDeg, scene::kDefaultMaxFoldAngleDeg))
          ->check(kMeasuredFoldAngle);
  command
      ->add_option(
          "--max-linearised-angle", flags->max_linearised_angle,
          fmt::format("Instead: the largest linearised fold angle [deg], in (0, {}); steps "
                      "evenly spread in the coefficient",
                      kMaxLinearisedFoldDeg))
      ->check(kLinearisedFoldAngle)
      ->excludes(measured);
  command
      ->add_option(
          "--fold-angle-tolerance", flags->fold_angle_tolerance,
          fmt::format("How close each fold's last step must come to --max-fold-angle [deg] "
                      "(default: the scene's, or {})",
                      scene::kDefaultFoldAngleToleranceDeg))
      ->check(kPositive);
  command
      ->add_option("--steps", flags->steps,
                   fmt::format("Steps per fold (default {})", scene::kDefaultRunSteps))
      ->check(kPositive);
  add_mass_flag(*command, flags->mass);
  add_tile_flag(*command, flags->tile);
  add_mesh_format_flag(*command, flags->mesh_format);
  add_connection_flags(*command, flags->connection, /*scene_command=*/true);
  return {command, [shared_flags = flags] { return run_run(*shared_flags); }};
}

}  // namespace modalfold::cli
