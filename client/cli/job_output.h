#pragma once
/// Inverse-design jobs on the terminal: one line per iteration (JSON with --json, else a
/// table row), a final summary, and following a job to its end through WatchJob.

#include <nlohmann/json.hpp>
#include <string>

#include "client/cli/progress.h"
#include "client/client.h"

namespace modalfold::cli {

/// {"iteration", "objective", "gradient_norm", "inside_fraction", "coefficients",
/// "elapsed_seconds", "equilibrium_solves"} (+ "rigid_parameters" with --rigid).
nlohmann::ordered_json iteration_json(const v1::DesignIteration& iteration);
/// {"final": true, "job", "state", "coefficients", "rigid_parameters", "objective",
/// "initial_objective", "inside_fraction", "stable", "iterations", "equilibrium_solves",
/// "stop_reason"} (+ "error").
nlohmann::ordered_json final_json(const v1::Job& job);

/// "SUCCEEDED", ... (the enum name without JOB_STATE_).
std::string job_state_name(v1::JobState state);

struct FollowOptions {
  bool json = false;
  /// On Ctrl-C: cancel the job too (the command started it), else only stop watching.
  bool cancel_on_interrupt = false;
};

/// Watches the job until it is done, printing every iteration once (reconnects replay the
/// history; lines are not repeated) and then the final line. Returns the done job, or the
/// error that ended watching (kCancelled on Ctrl-C).
StatusOr<v1::Job> follow_job(Client& client, const std::string& job_id,
                             const FollowOptions& options, Progress& progress);

/// Exit code and error line for a done job: 0 when it succeeded, else prints why (1).
int report_job_outcome(const v1::Job& job);

}  // namespace modalfold::cli
