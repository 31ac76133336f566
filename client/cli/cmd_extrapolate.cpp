// modalfold extrapolate SCENE --mode K[:weight] [--mode ...] (--max-fold-angle DEG |
//   --max-linearised-angle DEG | --max-coefficient C) [--fold-angle-tolerance DEG] [--steps N]
//   [--method strain-space|linear|compliant] [--out DIR] [--json]
//   [--tile MxN]
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "client/cli/commands.h"
#include "client/cli/extrapolation_run.h"
#include "client/cli/step_display.h"
#include "client/cli/step_output.h"
#include "scene/run_defaults.h"

namespace modalfold::cli {
namespace {

struct ExtrapolateFlags {
  SceneFlags scene;
  ConnectionFlags connection;
  std::vector<std::string> modes;
  std::optional<double> max_fold_angle;
  std::optional<double> max_linearised_angle;
  std::optional<double> max_coefficient;
  double fold_angle_tolerance = 0.0;
  int steps = 0;
  bool fixed_steps = false;
  std::string method = "strain-space";
  std::string mass = "lumped";
  std::string out;
  std::string tile;
  std::string mesh_format = "obj";
  bool json = false;
};

/// The request the flags describe (session id aside); a bad --mode is refused.
StatusOr<v1::ExtrapolateRequest> extrapolate_request(const ExtrapolateFlags& flags) {
  v1::ExtrapolateRequest request;
  for (const std::string& text : flags.modes) {
    StatusOr<v1::ModeWeight> mode = parse_mode_weight(text, "--mode");
    if (!mode.ok()) return mode.status();
    *request.add_modes() = *mode;
  }
  request.set_method(parse_method(flags.method));
  request.set_mass(parse_mass(flags.mass));
  v1::Schedule& schedule = *request.mutable_schedule();
  if (flags.max_fold_angle) schedule.set_max_fold_angle_deg(*flags.max_fold_angle);
  if (flags.max_linearised_angle)
    schedule.set_max_linearised_fold_angle_deg(*flags.max_linearised_angle);
  if (flags.max_coefficient) schedule.set_max_coefficient(*flags.max_coefficient);
  schedule.set_fold_angle_tolerance_deg(flags.fold_angle_tolerance);
  schedule.set_steps(flags.steps);
  schedule.set_fixed_steps(flags.fixed_steps);
  request.set_positions_every(flags.out.empty() ? 0 : 1);
  request.set_every_position(!flags.out.empty());  // each step's mesh is written
  request.set_positions_precision(v1::PRECISION_DOUBLE);
  return request;
}

/// The --out folder's steps.csv, created with the folder; none without --out.
StatusOr<std::optional<StepsCsvWriter>> open_steps_csv(const std::string& out) {
  if (out.empty()) return std::optional<StepsCsvWriter>();
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error) return invalid_argument(fmt::format("--out '{}': {}", out, error.message()));
  StatusOr<StepsCsvWriter> writer =
      StepsCsvWriter::create((std::filesystem::path(out) / "steps.csv").string());
  if (!writer.ok()) return writer.status();
  return std::optional<StepsCsvWriter>(std::move(*writer));
}

int run_extrapolate(const ExtrapolateFlags& flags) {
  StatusOr<v1::ExtrapolateRequest> built = extrapolate_request(flags);
  if (!built.ok()) return fail(built.status());
  v1::ExtrapolateRequest& request = *built;

  auto opened = SceneSession::open(flags.scene, flags.connection);
  if (!opened.ok()) return fail(opened.status());
  SceneSession& session = **opened;
  request.set_session_id(session.id());
  StatusOr<StepDisplay> display = StepDisplay::create(session.sheet(), flags.tile);
  if (!display.ok()) return fail(display.status());

  // Range checks before any work, so a typo costs nothing.
  const int mode_count = session.sheet().mode_count();
  int highest = 0;
  for (const v1::ModeWeight& mode : request.modes()) {
    const Status range =
        check_mode_index(mode.mode(), "--mode", mode_count, /*rigid_mode_count=*/0);
    if (!range.ok()) return fail(range);
    highest = std::max(highest, mode.mode());
  }

  const std::filesystem::path out_dir(flags.out);
  StatusOr<std::optional<StepsCsvWriter>> opened_csv = open_steps_csv(flags.out);
  if (!opened_csv.ok()) return fail(opened_csv.status());
  std::optional<StepsCsvWriter>& csv = *opened_csv;

  Progress progress(Progress::detect(flags.connection.quiet));
  const int count = modes_to_fold(mode_count, highest, session.scene().run().mode_count());
  StatusOr<ModesResult> modes = compute_modes(session, count, request.mass(), progress);
  if (!modes.ok()) return fail(modes.status());
  for (const v1::ModeWeight& mode : request.modes()) {
    const Status rigid =
        check_mode_index(mode.mode(), "--mode", mode_count, modes->rigid_mode_count);
    if (!rigid.ok()) return fail(rigid);
  }

  if (!flags.json) std::cout << step_table_header() << std::endl;
  const auto on_step = [&](const StepRecord& step) -> Status {
    progress.hide();
    if (flags.json) {
      std::cout << step_json(step).dump() << std::endl;
    } else {
      std::cout << step_table_row(step) << std::endl;
    }
    if (csv) {
      MODALFOLD_RETURN_IF_ERROR(csv->append(step));
      MODALFOLD_RETURN_IF_ERROR(display->write_step_mesh(
          step, (out_dir / step_mesh_name(step.step, flags.mesh_format)).string()));
    }
    return Status::ok_status();
  };
  std::string task = "extrapolate";
  for (const v1::ModeWeight& mode : request.modes()) task += " " + std::to_string(mode.mode());
  task += std::string(" ") + method_name(request.method());
  StatusOr<ExtrapolationSummary> summary = run_extrapolation(
      session, request, task, expected_steps(session.scene(), flags.steps), progress, on_step);
  if (!summary.ok()) return fail(summary.status());
  if (!summary->completed) {
    return fail(numerical_failure(
        fmt::format("extrapolation stopped after {} steps: {}", summary->steps, summary->failure)));
  }
  return kExitOk;
}

}  // namespace

Command add_extrapolate_command(CLI::App& app) {
  const auto [command, flags] = add_scene_command<ExtrapolateFlags>(
      app, "extrapolate",
      "Fold a sheet along one or more modes (modal folding) and report every step");
  command
      ->add_option("--mode", flags->modes,
                   "Mode index (rigid modes included in the numbering), optionally with a "
                   "blend weight: K or K:weight; repeat to blend")
      ->required()
      ->allow_extra_args(false);  // one value per --mode: `--mode 6 scene.json` keeps the scene
  CLI::Option_group* end = command->add_option_group("schedule", "Where the schedule ends");
  end->add_option(
         "--max-fold-angle", flags->max_fold_angle,
         fmt::format("Measured largest fold angle of the last step [deg], in (0, {}); steps "
                     "spread evenly in measured angle",
                     kMaxMeasuredFoldDeg))
      ->check(kMeasuredFoldAngle);
  end->add_option(
         "--max-linearised-angle", flags->max_linearised_angle,
         fmt::format("Largest linearised fold angle [deg], in (0, {}); steps spread evenly in "
                     "the coefficient",
                     kMaxLinearisedFoldDeg))
      ->check(kLinearisedFoldAngle);
  end->add_option("--max-coefficient", flags->max_coefficient, "Largest modal coefficient to reach")
      ->check(kPositive);
  end->require_option(1);
  command
      ->add_option(
          "--fold-angle-tolerance", flags->fold_angle_tolerance,
          fmt::format("How close the last step must come to --max-fold-angle [deg] (default {})",
                      scene::kDefaultFoldAngleToleranceDeg))
      ->check(kPositive);
  command->add_option("--steps", flags->steps, "Schedule steps (default: the quality preset's)")
      ->check(kPositive);
  command->add_flag("--fixed-steps", flags->fixed_steps,
                    "No adaptive sub-steps: a step whose solve fails ends the run");
  command->add_option("--method", flags->method, "strain-space (default), linear or compliant")
      ->check(CLI::IsMember({"strain-space", "linear", "compliant"}));
  add_mass_flag(*command, flags->mass);
  command->add_option("--out", flags->out, "Write step_001.obj ... and steps.csv into this folder");
  command->add_flag("--json", flags->json, "One JSON object per step and line on stdout");
  add_tile_flag(*command, flags->tile);
  add_mesh_format_flag(*command, flags->mesh_format);
  add_connection_flags(*command, flags->connection, /*scene_command=*/true);
  return {command, [shared_flags = flags] { return run_extrapolate(*shared_flags); }};
}

}  // namespace modalfold::cli
