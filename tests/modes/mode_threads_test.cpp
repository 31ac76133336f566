#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <thread>

#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"

namespace modalfold {
namespace {

/// CPU seconds of `who` (RUSAGE_SELF: the process; RUSAGE_THREAD: the calling thread).
double cpu_seconds(int who) {
  rusage usage{};
  getrusage(who, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

/// Many modes of a 40x40 sheet: the Lanczos basis's dense products are a large part of the
/// work (Eigen ran them on OpenMP's whole team, some 15 % of the calling thread's CPU time
/// on a second thread).
constexpr int kThreadsSheetCells = 40;
constexpr int kThreadsModeCount = 200;
/// CPU time other threads may show: the accounting's granularity (one 4 ms scheduler tick)
/// and a per cent of the calling thread's for the idle pools' wake-ups.
constexpr double kAccountingTickSeconds = 0.004;
constexpr double kIdlePoolShare = 0.01;

/// CPU seconds of every thread but the calling one.
double other_threads_seconds() { return cpu_seconds(RUSAGE_SELF) - cpu_seconds(RUSAGE_THREAD); }

/// OpenBLAS starts its worker threads with the process, and each spins for about 2^28 cycles
/// (its THREAD_TIMEOUT, a tenth of a second here) before it sleeps: when the test runs alone,
/// that spin falls into the measured call. So the test waits until the other threads are
/// quiet over a short sleep (within one accounting tick), a bounded number of times.
constexpr auto kQuietWindow = std::chrono::milliseconds(50);
constexpr int kQuietChecks = 40;

bool wait_for_quiet_threads() {
  for (int check = 0; check < kQuietChecks; ++check) {
    const double before = other_threads_seconds();
    std::this_thread::sleep_for(kQuietWindow);
    if (other_threads_seconds() - before < kAccountingTickSeconds) return true;
  }
  return false;
}

TEST(ModeThreads, AtOneThreadTheModesRunOnTheCallingThreadAlone) {
  SheetSpec spec;
  spec.mesh = rectangle_sheet(0.2, 0.2, kThreadsSheetCells, kThreadsSheetCells,
                              TriangulationPattern::kUniform)
                  .value();
  const Sheet sheet = std::move(Sheet::create(spec)).value();
  ModeOptions options;
  options.count = kThreadsModeCount;
  options.threads = 1;
  ASSERT_TRUE(wait_for_quiet_threads());
  const double process_before = cpu_seconds(RUSAGE_SELF);
  const double own_before = cpu_seconds(RUSAGE_THREAD);
  ASSERT_TRUE(compute_linear_modes(sheet, options).ok());
  const double own = cpu_seconds(RUSAGE_THREAD) - own_before;
  const double others = cpu_seconds(RUSAGE_SELF) - process_before - own;
  EXPECT_LE(others, kAccountingTickSeconds + kIdlePoolShare * own)
      << "calling thread " << own << " s";
}

}  // namespace
}  // namespace modalfold
