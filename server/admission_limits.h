#pragma once
/// The server's caps on what one computation may ask for (admission.h applies them).

#include <chrono>

namespace modalfold::server {

/// The server's caps (ServiceOptions holds them; server_options.cpp parses the flags).
struct AdmissionLimits {
  int max_threads_per_job = 0;  ///< 0 = the machine's hardware threads
  int max_modes = 1000;
  int max_steps = 10000;
  int max_newton_iterations = 1000;
  int max_design_iterations = 10000;
  int max_faces = 8'000'000;
  std::chrono::milliseconds max_job_duration{0};  ///< --max-job-seconds; 0 = none
};

}  // namespace modalfold::server
