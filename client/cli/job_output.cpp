#include "client/cli/job_output.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <iostream>

#include "client/cli/cli_common.h"

namespace modalfold::cli {
namespace {

std::string iteration_row(const v1::DesignIteration& iteration) {
  return fmt::format("{:>5} {:>14.6g} {:>12.4g} {:>8.3f}  [{:.5g}]", iteration.iteration(),
                     iteration.objective(), iteration.gradient_norm(), iteration.inside_fraction(),
                     fmt::join(iteration.coefficients(), ", "));
}

}  // namespace

nlohmann::ordered_json iteration_json(const v1::DesignIteration& iteration) {
  nlohmann::ordered_json json;
  json["iteration"] = iteration.iteration();
  json["objective"] = iteration.objective();
  json["gradient_norm"] = iteration.gradient_norm();
  json["inside_fraction"] = iteration.inside_fraction();
  json["coefficients"] =
      std::vector<double>(iteration.coefficients().begin(), iteration.coefficients().end());
  json["elapsed_seconds"] = iteration.elapsed_seconds();
  json["equilibrium_solves"] = iteration.equilibrium_solves();
  if (iteration.rigid_parameters_size() > 0) {
    json["rigid_parameters"] = std::vector<double>(iteration.rigid_parameters().begin(),
                                                   iteration.rigid_parameters().end());
  }
  return json;
}

std::string job_state_name(v1::JobState state) {
  std::string name = v1::JobState_Name(state);
  const std::string prefix = "JOB_STATE_";
  return name.starts_with(prefix) ? name.substr(prefix.size()) : name;
}

nlohmann::ordered_json final_json(const v1::Job& job) {
  const v1::DesignResult& result = job.result();
  nlohmann::ordered_json json;
  json["final"] = true;
  json["job"] = job.id();
  json["state"] = job_state_name(job.state());
  json["coefficients"] =
      std::vector<double>(result.coefficients().begin(), result.coefficients().end());
  json["rigid_parameters"] =
      std::vector<double>(result.rigid_parameters().begin(), result.rigid_parameters().end());
  json["objective"] = result.objective();
  json["initial_objective"] = result.initial_objective();
  json["inside_fraction"] = result.inside_fraction();
  json["stable"] = result.stable();
  json["iterations"] = result.iterations();
  json["equilibrium_solves"] = result.equilibrium_solves();
  json["stop_reason"] = result.stop_reason();
  if (!job.error().empty()) json["error"] = job.error();
  return json;
}

StatusOr<v1::Job> follow_job(Client& client, const std::string& job_id,
                             const FollowOptions& options, Progress& progress) {
  int printed = 0;
  int max_iterations = 0;
  if (!options.json) {
    std::cout << fmt::format("{:>5} {:>14} {:>12} {:>8}  {}", "iter", "objective", "|gradient|",
                             "inside", "coefficients")
              << std::endl;
  }
  progress.begin("design " + job_id, 0);
  StatusOr<v1::Job> done = client.watch_job(job_id, [&](const v1::Job& job) {
    max_iterations = job.spec().max_iterations();
    for (int i = printed; i < job.history_size(); ++i) {
      const v1::DesignIteration& iteration = job.history(i);
      progress.hide();
      std::cout << (options.json ? iteration_json(iteration).dump() : iteration_row(iteration))
                << std::endl;
      progress.live(fmt::format("iteration {}{}, objective {:.4g}", iteration.iteration(),
                                max_iterations > 0 ? fmt::format("/{}", max_iterations) : "",
                                iteration.objective()));
    }
    printed = std::max(printed, job.history_size());
    return !interrupted();
  });
  if (!done.ok()) {
    progress.end("");
    if (interrupted()) {
      if (options.cancel_on_interrupt) (void)client.cancel_job(job_id);
      return cancelled("interrupted");
    }
    return done.status();
  }
  progress.end(
      fmt::format("{} after {} iterations", job_state_name(done->state()), done->history_size()));
  if (options.json) {
    std::cout << final_json(*done).dump() << std::endl;
  } else {
    const v1::DesignResult& result = done->result();
    std::cout << fmt::format("final: {} objective {:.6g}, inside {:.3f}, coefficients [{:.6g}], {}",
                             job_state_name(done->state()), result.objective(),
                             result.inside_fraction(), fmt::join(result.coefficients(), ", "),
                             result.stop_reason().empty() ? done->error() : result.stop_reason())
              << std::endl;
  }
  return done;
}

int report_job_outcome(const v1::Job& job) {
  switch (job.state()) {
    case v1::JOB_STATE_SUCCEEDED:
      return kExitOk;
    case v1::JOB_STATE_CANCELLED:
      print_error("job " + job.id() + " was cancelled" +
                  (job.error().empty() ? "" : ": " + job.error()));
      return kExitFailure;
    default:
      print_error("job " + job.id() + " " + job_state_name(job.state()) +
                  (job.error().empty() ? "" : ": " + job.error()));
      return job.error_code() == status_code_name(StatusCode::kInvalidArgument) ? kExitBadInput
                                                                                : kExitFailure;
  }
}

}  // namespace modalfold::cli
