#pragma once
/// Timing helpers the bench programs share: wall time (steady_seconds) or the process's CPU
/// time (process_cpu_seconds), of one call, the fastest of several, or per call.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>

namespace modalfold::bench {

/// A clock reading in seconds from some fixed origin.
using Clock = double (*)();

/// Wall time [s] since an arbitrary origin (steady: never adjusted).
inline double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// CPU time of the whole process (every thread) [s]: on a machine shared with other work it
/// grows far less with the load than wall time does.
inline double process_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

/// Seconds of one call of f by `clock`.
inline double seconds_of(const std::function<void()>& f, Clock clock = steady_seconds) {
  const double start = clock();
  f();
  return clock() - start;
}

/// The least of `repetitions` timings of f: the run least disturbed by other load.
inline double fastest_of(const std::function<void()>& f, int repetitions,
                         Clock clock = steady_seconds) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repetitions; ++r) best = std::min(best, seconds_of(f, clock));
  return best;
}

/// Seconds per call of f by `clock`, repeating it until at least min_seconds have passed so
/// that timer resolution and one-off stalls average out.
inline double per_call(const std::function<void()>& f, double min_seconds, Clock clock) {
  int calls = 0;
  const double start = clock();
  double elapsed = 0.0;
  do {
    f();
    ++calls;
    elapsed = clock() - start;
  } while (elapsed < min_seconds);
  return elapsed / calls;
}

/// Wall seconds per call of f (per_call).
inline double seconds_per_call(const std::function<void()>& f, double min_seconds) {
  return per_call(f, min_seconds, steady_seconds);
}

/// Process CPU seconds per call of f (per_call).
inline double cpu_seconds_per_call(const std::function<void()>& f, double min_seconds) {
  return per_call(f, min_seconds, process_cpu_seconds);
}

}  // namespace modalfold::bench
