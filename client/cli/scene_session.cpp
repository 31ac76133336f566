#include "client/cli/scene_session.h"

#include <fmt/format.h>

#include "client/mesh_upload.h"

namespace modalfold::cli {

SceneSession::SceneSession(v1::Scene scene, LocalSheet sheet, Client client, v1::Session session,
                           bool keep)
    : scene_(std::move(scene)),
      sheet_(std::move(sheet)),
      client_(std::move(client)),
      session_(std::move(session)),
      keep_(keep) {}

SceneSession::~SceneSession() {
  // A one-shot command leaves nothing behind on a shared server.
  if (!keep_) (void)client_.delete_session(session_.id());
}

StatusOr<std::unique_ptr<SceneSession>> SceneSession::open(const SceneFlags& scene_flags,
                                                           const ConnectionFlags& connection) {
  StatusOr<v1::Scene> scene = load_scene(scene_flags);
  if (!scene.ok()) return scene.status();
  // The server first: it enforces its mesh size limit (--max-vertices) before anything is
  // built, where a local build of a huge generated mesh would run out of memory first.
  StatusOr<Client> client = connect(connection);
  if (!client.ok()) return client.status();
  StatusOr<v1::Scene> sent = client->is_embedded() ? *scene : with_inline_mesh(*scene);
  if (!sent.ok()) return sent.status();
  StatusOr<v1::Session> session = client->create_session(*sent);
  if (!session.ok()) return session.status();
  StatusOr<LocalSheet> sheet = LocalSheet::build(*scene);
  if (!sheet.ok()) {
    (void)client->delete_session(session->id());
    return sheet.status();
  }
  return std::unique_ptr<SceneSession>(new SceneSession(
      std::move(*scene), std::move(*sheet), std::move(*client), std::move(*session),
      connection.keep_session || !connection.data_dir.empty()));
}

v1::MassModel parse_mass(const std::string& name) {
  return name == "none" ? v1::MASS_MODEL_NONE : v1::MASS_MODEL_LUMPED;
}

const char* mass_name(v1::MassModel mass) {
  return mass == v1::MASS_MODEL_NONE ? "none" : "lumped";
}

StatusOr<ModesResult> compute_modes(SceneSession& session, int count, v1::MassModel mass,
                                    Progress& progress) {
  progress.begin("modes", 0);
  std::string phase;
  StatusOr<ModesResult> modes = session.client().compute_modes(
      session.id(), count, mass, {}, [&](const ModesProgress& update) {
        if (update.phase != phase) {
          phase = update.phase;
          progress.note(phase);
        }
        if (update.iterations > 0) {
          progress.live(phase + ", iteration " + std::to_string(update.iterations));
        }
        return !interrupted();
      });
  if (!modes.ok()) {
    progress.end("");
    return modes.status();
  }
  progress.end(fmt::format("{} modes ({} rigid) in {:.2f} s{}", modes->eigenvalues.size(),
                           modes->rigid_mode_count, modes->seconds,
                           modes->cached ? ", cached" : ""));
  return modes;
}

nlohmann::ordered_json modes_json(const ModesResult& modes, const std::string& scene_name) {
  nlohmann::ordered_json json;
  json["scene"] = scene_name;
  json["mass"] = mass_name(modes.mass);
  json["eigenvalues"] = modes.eigenvalues;
  json["rigid_mode_count"] = modes.rigid_mode_count;
  json["residuals"] = modes.residuals;
  json["seconds"] = modes.seconds;
  json["shift"] = modes.shift;
  json["degenerate_groups"] = modes.degenerate_groups;
  json["cached"] = modes.cached;
  return json;
}

Status check_mode_index(int mode, const std::string& flag, int dof_count, int rigid_mode_count) {
  if (mode < 0 || mode >= dof_count) {
    return invalid_argument(flag + " " + std::to_string(mode) + ": out of range (the sheet has " +
                            std::to_string(dof_count) + " modes, 0 to " +
                            std::to_string(dof_count - 1) + ")");
  }
  if (mode < rigid_mode_count) {
    return invalid_argument(flag + " " + std::to_string(mode) + ": a rigid-body mode (modes 0 to " +
                            std::to_string(rigid_mode_count - 1) +
                            " are rigid; the first flexible one is " +
                            std::to_string(rigid_mode_count) + ")");
  }
  return Status::ok_status();
}

}  // namespace modalfold::cli
