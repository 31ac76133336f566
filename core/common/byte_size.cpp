#include "core/common/byte_size.h"

#include <cstdio>

namespace modalfold {

std::string format_bytes(std::int64_t bytes) {
  constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  constexpr int kLastUnit = 4;
  constexpr double kStep = 1024.0;
  if (bytes < static_cast<std::int64_t>(kStep)) return std::to_string(bytes) + " B";
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= kStep && unit < kLastUnit) {
    value /= kStep;
    ++unit;
  }
  char text[32];
  // Three significant digits; 1000-1023 of a unit as a whole number (%.3g writes "1e+03").
  constexpr double kFourDigits = 1000.0;
  if (value >= kFourDigits) {
    std::snprintf(text, sizeof(text), "%.0f %s", value, kUnits[unit]);
  } else {
    std::snprintf(text, sizeof(text), "%.3g %s", value, kUnits[unit]);
  }
  return text;
}

}  // namespace modalfold
