// modalfold sessions list|show ID|delete ID,
// modalfold jobs list|watch ID|cancel ID|result ID|delete ID,
// modalfold health.
#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>

#include <iostream>
#include <memory>

#include "client/cli/cli_common.h"
#include "client/cli/commands.h"
#include "client/cli/job_output.h"

namespace modalfold::cli {
namespace {

struct AdminFlags {
  ConnectionFlags connection;
  std::string id;
  bool json = false;
  std::string service;
};

std::string to_json(const google::protobuf::Message& message, bool pretty) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.add_whitespace = pretty;
  std::string text;
  (void)google::protobuf::util::MessageToJsonString(message, &text, options);
  if (!text.empty() && text.back() == '\n') text.pop_back();
  return text;
}

std::string session_line(const v1::Session& session) {
  std::string modes;
  for (const auto& [mass, count] : session.cached_modes()) {
    modes += fmt::format("{}{}={}", modes.empty() ? "" : ",", mass, count);
  }
  return fmt::format("{}\t{}\t{} vertices\t{} faces\tmodes {}", session.id(),
                     session.scene().name().empty() ? "-" : session.scene().name(),
                     session.summary().vertex_count(), session.summary().face_count(),
                     modes.empty() ? "-" : modes);
}

std::string job_line(const v1::Job& job) {
  const int iterations = job.history_size();
  const double objective = iterations > 0 ? job.history(iterations - 1).objective() : 0.0;
  return fmt::format("{}\t{}\t{}\t{} iterations\tobjective {:.6g}", job.id(), job.session_id(),
                     job_state_name(job.state()), iterations, objective);
}

/// A nested action (`sessions list`) that takes the parent's connection flags too.
CLI::App* add_action(CLI::App& parent, const std::string& name, const std::string& help) {
  CLI::App* action = parent.add_subcommand(name, help);
  action->fallthrough();
  return action;
}

/// The end of a delete action: the error, or one line naming what is gone.
int report_deleted(const Status& deleted, const std::string& id) {
  if (!deleted.ok()) return fail(deleted);
  std::cout << "deleted " << id << std::endl;
  return kExitOk;
}

}  // namespace

Command add_sessions_command(CLI::App& app) {
  auto flags = std::make_shared<AdminFlags>();
  CLI::App* command = app.add_subcommand("sessions", "List, show or delete server sessions");
  command->require_subcommand(1);
  add_connection_flags(*command, flags->connection, /*scene_command=*/false);
  CLI::App* list =
      add_action(*command, "list", "One session per line: id, name, sizes, cached modes");
  CLI::App* show = add_action(*command, "show", "A session as JSON");
  show->add_option("id", flags->id, "Session id")->required();
  CLI::App* remove = add_action(*command, "delete", "Delete a session");
  remove->add_option("id", flags->id, "Session id")->required();

  return {command, [flags, list, show, remove]() -> int {
            StatusOr<Client> client = connect(flags->connection);
            if (!client.ok()) return fail(client.status());
            if (list->parsed()) {
              StatusOr<std::vector<v1::Session>> sessions = client->list_sessions();
              if (!sessions.ok()) return fail(sessions.status());
              for (const v1::Session& session : *sessions)
                std::cout << session_line(session) << '\n';
              std::cout.flush();
              return kExitOk;
            }
            if (show->parsed()) {
              StatusOr<v1::Session> session = client->get_session(flags->id);
              if (!session.ok()) return fail(session.status());
              std::cout << to_json(*session, /*pretty=*/true) << std::endl;
              return kExitOk;
            }
            if (remove->parsed())
              return report_deleted(client->delete_session(flags->id), flags->id);
            return fail(invalid_argument("sessions: expected list, show or delete"));
          }};
}

Command add_jobs_command(CLI::App& app) {
  auto flags = std::make_shared<AdminFlags>();
  CLI::App* command =
      app.add_subcommand("jobs", "List, watch, cancel, delete design jobs or get a result");
  command->require_subcommand(1);
  add_connection_flags(*command, flags->connection, /*scene_command=*/false);
  CLI::App* list = add_action(*command, "list", "One job per line: id, session, state, progress");
  CLI::App* watch =
      add_action(*command, "watch", "Follow a job to its end (one line per iteration)");
  watch->add_option("id", flags->id, "Job id")->required();
  watch->add_flag("--json", flags->json, "JSON lines per iteration, then a final summary line");
  CLI::App* cancel = add_action(*command, "cancel", "Cancel a job");
  cancel->add_option("id", flags->id, "Job id")->required();
  CLI::App* result = add_action(*command, "result", "The final summary of a done job as JSON");
  result->add_option("id", flags->id, "Job id")->required();
  CLI::App* remove =
      add_action(*command, "delete", "Delete a job's record (cancelling it if not done)");
  remove->add_option("id", flags->id, "Job id")->required();

  return {
      command, [flags, list, watch, cancel, result, remove]() -> int {
        StatusOr<Client> client = connect(flags->connection);
        if (!client.ok()) return fail(client.status());
        if (list->parsed()) {
          StatusOr<std::vector<v1::Job>> jobs = client->list_jobs();
          if (!jobs.ok()) return fail(jobs.status());
          for (const v1::Job& job : *jobs) std::cout << job_line(job) << '\n';
          std::cout.flush();
          return kExitOk;
        }
        if (watch->parsed()) {
          Progress progress(Progress::detect(flags->connection.quiet));
          StatusOr<v1::Job> job = follow_job(*client, flags->id, {flags->json, false}, progress);
          if (!job.ok()) return fail(job.status());
          return report_job_outcome(*job);
        }
        if (cancel->parsed()) {
          StatusOr<v1::Job> job = client->cancel_job(flags->id);
          if (!job.ok()) return fail(job.status());
          std::cout << job_line(*job) << std::endl;
          return kExitOk;
        }
        if (result->parsed()) {
          StatusOr<v1::Job> job = client->get_job(flags->id);
          if (!job.ok()) return fail(job.status());
          if (!job->done()) {
            return fail(failed_precondition(fmt::format("job {} is {}: no result yet", job->id(),
                                                        job_state_name(job->state()))));
          }
          std::cout << final_json(*job).dump() << std::endl;
          return report_job_outcome(*job);
        }
        if (remove->parsed()) return report_deleted(client->delete_job(flags->id), flags->id);
        return fail(invalid_argument("jobs: expected list, watch, cancel, result or delete"));
      }};
}

Command add_health_command(CLI::App& app) {
  auto flags = std::make_shared<AdminFlags>();
  CLI::App* command =
      app.add_subcommand("health", "Ask the server's health service; exit 0 when SERVING");
  command->add_option("--service", flags->service, "Service name (default: the whole server)");
  add_connection_flags(*command, flags->connection, /*scene_command=*/false);
  return {command, [flags]() -> int {
            StatusOr<Client> client = connect(flags->connection);
            if (!client.ok()) return fail(client.status());
            StatusOr<HealthStatus> health = client->health(flags->service);
            if (!health.ok()) return fail(health.status());
            std::cout << health_status_name(*health) << std::endl;
            if (*health == HealthStatus::kServing) return kExitOk;
            print_error(fmt::format("{} is {}", client->target(), health_status_name(*health)));
            return kExitFailure;
          }};
}

}  // namespace modalfold::cli
