// modalfold design SCENE --modes K1,K2,... [--sphere CX,CY,CZ,R] [--box
// MINX,MINY,MINZ,MAXX,MAXY,MAXZ]
//   [--target MESH] [--rigid] [--max-iterations N] [--json] [--out DIR]
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "client/cli/commands.h"
#include "client/cli/job_output.h"
#include "client/cli/scene_session.h"
#include "client/core_convert.h"
#include "core/mesh/mesh_io.h"
#include "scene/run_defaults.h"
#include "scene/scene_mesh.h"

namespace modalfold::cli {
namespace {

/// Start of each coefficient without --initial. Not 0: the flat sheet is a stationary point of
/// the sphere and box objectives (core/design/design_job.h), so L-BFGS would stop at once.
/// 0.1 of a unit-norm mode is a fold of a few degrees on the example meshes.
constexpr double kDefaultInitialCoefficient = 0.1;

struct DesignFlags {
  SceneFlags scene;
  ConnectionFlags connection;
  std::string modes;
  std::string sphere;
  std::string box;
  std::string target;
  std::string initial;
  bool rigid = false;
  int max_iterations = 0;
  std::string mass = "lumped";
  bool json = false;
  std::string out;
};

/// Everything from the flags that needs no server: the spec without the target mesh.
StatusOr<v1::DesignSpec> spec_from_flags(const DesignFlags& flags) {
  v1::DesignSpec spec;
  StatusOr<std::vector<int>> modes = parse_int_list(flags.modes, "--modes");
  if (!modes.ok()) return modes.status();
  for (int mode : *modes) spec.add_modes(mode);
  if (flags.initial.empty()) {
    for (std::size_t i = 0; i < modes->size(); ++i)
      spec.add_initial_coefficients(kDefaultInitialCoefficient);
  } else {
    StatusOr<std::vector<double>> initial =
        parse_double_list(flags.initial, "--initial", static_cast<int>(modes->size()));
    if (!initial.ok()) return initial.status();
    for (double c : *initial) spec.add_initial_coefficients(c);
  }
  if (flags.sphere.empty() && flags.box.empty() && flags.target.empty()) {
    return invalid_argument("design: give a target: --sphere, --box or --target (they combine)");
  }
  if (!flags.sphere.empty()) {
    StatusOr<std::vector<double>> sphere = parse_double_list(flags.sphere, "--sphere", 4);
    if (!sphere.ok()) return sphere.status();
    if (!((*sphere)[3] > 0))
      return invalid_argument(fmt::format("--sphere: radius must be > 0, got {}", (*sphere)[3]));
    v1::SphereTarget* target = spec.mutable_objective()->mutable_sphere();
    target->add_center((*sphere)[0]);
    target->add_center((*sphere)[1]);
    target->add_center((*sphere)[2]);
    target->set_radius((*sphere)[3]);
  }
  if (!flags.box.empty()) {
    StatusOr<std::vector<double>> box = parse_double_list(flags.box, "--box", 6);
    if (!box.ok()) return box.status();
    v1::BoxTarget* wire = spec.mutable_objective()->mutable_box();
    for (int i = 0; i < 3; ++i) {
      if (!((*box)[i] < (*box)[i + 3])) {
        return invalid_argument(
            fmt::format("--box: min must be below max on every axis (axis {}: {} >= {})", "xyz"[i],
                        (*box)[i], (*box)[i + 3]));
      }
      wire->add_min((*box)[i]);
    }
    for (int i = 3; i < 6; ++i) wire->add_max((*box)[i]);
  }
  if (!flags.target.empty()) {
    StatusOr<TriangleMesh> mesh = read_mesh(flags.target);
    if (!mesh.ok()) return mesh.status();
    *spec.mutable_objective()->mutable_target_mesh() = scene::to_inline_mesh(*mesh);
  }
  spec.set_rigid_parameters(flags.rigid);
  spec.set_max_iterations(flags.max_iterations);
  spec.set_mass(parse_mass(flags.mass));
  return spec;
}

Status write_outputs(const DesignFlags& flags, const SceneSession& session, const v1::Job& job) {
  namespace fs = std::filesystem;
  const fs::path dir(flags.out);
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) return invalid_argument(fmt::format("--out '{}': {}", flags.out, error.message()));
  nlohmann::ordered_json summary = final_json(job);
  nlohmann::ordered_json history = nlohmann::ordered_json::array();
  for (const v1::DesignIteration& iteration : job.history())
    history.push_back(iteration_json(iteration));
  summary["history"] = std::move(history);
  std::ofstream out(dir / "design.json", std::ios::binary | std::ios::trunc);
  out << summary.dump(2) << '\n';
  if (!out)
    return invalid_argument(fmt::format("'{}': cannot write", (dir / "design.json").string()));
  if (job.result().has_positions() && job.result().positions().total() > 0) {
    StatusOr<Eigen::VectorXd> positions = decode_vector(job.result().positions());
    if (!positions.ok()) return positions.status();
    if (positions->size() != session.sheet().dof_count()) {
      return internal_error("design result positions do not match the sheet");
    }
    MODALFOLD_RETURN_IF_ERROR(
        write_obj(session.sheet().deformed(*positions), (dir / "design.obj").string()));
  }
  return Status::ok_status();
}

int run_design(const DesignFlags& flags) {
  StatusOr<v1::DesignSpec> spec = spec_from_flags(flags);
  if (!spec.ok()) return fail(spec.status());
  auto opened = SceneSession::open(flags.scene, flags.connection);
  if (!opened.ok()) return fail(opened.status());
  SceneSession& session = **opened;

  const int mode_count = session.sheet().mode_count();
  int highest = 0;
  for (int mode : spec->modes()) {
    const Status range = check_mode_index(mode, "--modes", mode_count, 0);
    if (!range.ok()) return fail(range);
    highest = std::max(highest, mode);
  }
  if (spec->objective().has_target_mesh() &&
      spec->objective().target_mesh().vertices_size() != session.sheet().dof_count()) {
    return fail(invalid_argument(fmt::format(
        "--target '{}': {} vertices, the sheet has {}", flags.target,
        spec->objective().target_mesh().vertices_size() / 3, session.sheet().dof_count() / 3)));
  }

  Progress progress(Progress::detect(flags.connection.quiet));
  const int count = modes_to_fold(mode_count, highest, session.scene().run().mode_count());
  StatusOr<ModesResult> modes = compute_modes(session, count, spec->mass(), progress);
  if (!modes.ok()) return fail(modes.status());
  for (int mode : spec->modes()) {
    const Status rigid = check_mode_index(mode, "--modes", mode_count, modes->rigid_mode_count);
    if (!rigid.ok()) return fail(rigid);
  }

  StatusOr<v1::Job> started = session.client().start_design_job(session.id(), *spec);
  if (!started.ok()) return fail(started.status());
  progress.note("job " + started->id() + " started");
  StatusOr<v1::Job> done = follow_job(session.client(), started->id(),
                                      {flags.json, /*cancel_on_interrupt=*/true}, progress);
  if (!done.ok()) return fail(done.status());
  if (!flags.out.empty()) {
    const Status written = write_outputs(flags, session, *done);
    if (!written.ok()) return fail(written);
  }
  return report_job_outcome(*done);
}

}  // namespace

Command add_design_command(CLI::App& app) {
  const auto [command, flags] = add_scene_command<DesignFlags>(
      app, "design",
      "Inverse design: find modal coefficients whose fold fits a target (a design job)");
  command->add_option("--modes", flags->modes, "Modes to combine, e.g. 6,7,9")->required();
  command->add_option("--sphere", flags->sphere,
                      "Target sphere CX,CY,CZ,R [m] (at least one of --sphere, --box, --target)");
  command->add_option("--box", flags->box, "Target box MINX,MINY,MINZ,MAXX,MAXY,MAXZ [m]");
  command->add_option("--target", flags->target,
                      "Target shape: a mesh file with the sheet's connectivity");
  command->add_option(
      "--initial", flags->initial,
      "Starting coefficients, one per mode (default 0.1 each; 0 is a stationary point)");
  command->add_flag("--rigid", flags->rigid, "Optimise a rigid transform too");
  command
      ->add_option("--max-iterations", flags->max_iterations,
                   fmt::format("L-BFGS iterations (default {})", scene::kDefaultDesignIterations))
      ->check(kPositive);
  add_mass_flag(*command, flags->mass);
  command->add_flag("--json", flags->json, "JSON lines per iteration, then a final summary line");
  command->add_option("--out", flags->out, "Write design.json and the folded design.obj here");
  add_connection_flags(*command, flags->connection, /*scene_command=*/true);
  return {command, [shared_flags = flags] { return run_design(*shared_flags); }};
}

}  // namespace modalfold::cli
