#pragma once
/// Timing helper the bench programs share.

#include <time.h>

#include <chrono>
#include <functional>

namespace modalfold::bench {

/// Seconds per call of f, repeating it until at least min_seconds have passed so that timer
/// resolution and one-off stalls average out.
inline double seconds_per_call(const std::function<void()>& f, double min_seconds) {
  int calls = 0;
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0.0;
  do {
    f();
    ++calls;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  } while (elapsed < min_seconds);
  return elapsed / calls;
}

/// CPU time of the whole process (every thread) [s]: on a machine shared with other work it
/// grows far less with the load than wall time does.
inline double process_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

/// Process CPU seconds per call of f, repeating it until at least min_seconds of CPU time
/// have been spent.
inline double cpu_seconds_per_call(const std::function<void()>& f, double min_seconds) {
  int calls = 0;
  const double start = process_cpu_seconds();
  double spent = 0.0;
  do {
    f();
    ++calls;
    spent = process_cpu_seconds() - start;
  } while (spent < min_seconds);
  return spent / calls;
}

}  // namespace modalfold::bench
