#pragma once
/// The tests' wall-clock bounds, stretched for a slower build. The sanitizer tree runs the
/// same code several times slower (ASan + UBSan at -O1), so a bound set for the normal build
/// would fail there on time alone, with no bug. MODALFOLD_TEST_TIME_SCALE (a positive number,
/// default 1; deploy/sanitize.sh sets it) multiplies every bound that a slower build may pass
/// without a bug: an `eventually` timeout, an upper bound on elapsed time, a client deadline
/// that bounds a call, a server limit that must leave the work room. Not scaled: a duration
/// that is what a test checks of the code (a lower bound, an interval the code must keep),
/// and pauses that only let something happen.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace modalfold::testing {

inline constexpr const char* kTimeScaleVariable = "MODALFOLD_TEST_TIME_SCALE";
/// Past this a factor is a typo, not a slow build: it would turn a 20 s bound into hours.
inline constexpr double kMaxTimeScale = 100.0;

/// A factor read from MODALFOLD_TEST_TIME_SCALE, or why the text is none.
struct TimeScale {
  double factor = 1.0;
  std::string error;  ///< empty when `factor` holds
};

/// Parses the variable's value; null (unset) is a factor of 1.
inline TimeScale parse_time_scale(const char* text) {
  if (text == nullptr) return {};
  char* end = nullptr;
  const double factor = std::strtod(text, &end);
  const std::string quoted = std::string(kTimeScaleVariable) + "='" + text + "'";
  if (end == text || *end != '\0') return {1.0, quoted + " is not a number"};
  if (!std::isfinite(factor) || factor <= 0.0 || factor > kMaxTimeScale) {
    return {1.0, quoted + " is not a factor in (0, " +
                     std::to_string(static_cast<int>(kMaxTimeScale)) + "]"};
  }
  return {factor, ""};
}

/// The factor of this process. A bad value ends the test program at its first bound, with one
/// line naming the variable: a test never runs with bounds other than those asked for.
inline double time_scale() {
  static const double factor = [] {
    const TimeScale scale = parse_time_scale(std::getenv(kTimeScaleVariable));
    if (!scale.error.empty()) {
      std::fprintf(stderr, "%s\n", scale.error.c_str());
      std::_Exit(2);
    }
    return scale.factor;
  }();
  return factor;
}

/// `bound` stretched by the time scale.
template <class Rep, class Period>
std::chrono::milliseconds scaled(std::chrono::duration<Rep, Period> bound) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::duration<double, std::milli>(bound) * time_scale());
}

/// A bound in seconds, stretched by the time scale.
inline double scaled_seconds(double bound) { return bound * time_scale(); }

}  // namespace modalfold::testing
