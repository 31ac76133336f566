#include "support/time_scale.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "test_support.h"

namespace modalfold::testing {
namespace {

using namespace std::chrono_literals;

TEST(TimeScale, UnsetIsOne) {
  const TimeScale scale = parse_time_scale(nullptr);
  EXPECT_EQ(scale.factor, 1.0);
  EXPECT_TRUE(scale.error.empty());
}

TEST(TimeScale, APositiveNumberIsTheFactor) {
  EXPECT_EQ(parse_time_scale("4").factor, 4.0);
  EXPECT_EQ(parse_time_scale("0.5").factor, 0.5);
  EXPECT_EQ(parse_time_scale("100").factor, kMaxTimeScale);
  EXPECT_TRUE(parse_time_scale("2.5").error.empty());
}

TEST(TimeScale, AnythingElseIsRefusedNamingTheVariableAndTheValue) {
  for (const char* bad : {"", "soon", "4x", " ", "0", "-2", "nan", "inf", "1e300", "101"}) {
    const TimeScale scale = parse_time_scale(bad);
    EXPECT_FALSE(scale.error.empty()) << "'" << bad << "'";
    EXPECT_NE(scale.error.find(std::string("MODALFOLD_TEST_TIME_SCALE='") + bad + "'"),
              std::string::npos)
        << scale.error;
  }
  EXPECT_NE(parse_time_scale("soon").error.find("not a number"), std::string::npos);
  EXPECT_NE(parse_time_scale("0").error.find("(0, 100]"), std::string::npos);
}

/// tests/server/CMakeLists.txt also runs this test with a bad value, and expects the program
/// to end with the parser's message instead.
TEST(TimeScale, BoundsAreStretchedByTheProcessFactor) {
  const double factor = parse_time_scale(std::getenv(kTimeScaleVariable)).factor;
  EXPECT_EQ(time_scale(), factor);
  EXPECT_EQ(scaled(2s).count(), static_cast<std::int64_t>(2000 * factor));
  EXPECT_EQ(scaled_seconds(3.0), 3.0 * factor);
  // eventually() gives up only once the scaled timeout has passed.
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(server::testing::eventually([] { return false; }, 20ms));
  EXPECT_GE(std::chrono::steady_clock::now() - start, scaled(20ms));
}

}  // namespace
}  // namespace modalfold::testing
