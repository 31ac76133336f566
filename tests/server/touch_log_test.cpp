// The touch log: uses appended at most once per interval, read back after a restart,
// torn lines skipped, rewritten when it grows.

#include "server/touch_log.h"

#include <gtest/gtest.h>

#include <fstream>

#include "server/durable_file.h"
#include "server/ids.h"
#include "test_support.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;

std::size_t line_count(const std::filesystem::path& file) {
  const std::string text = *read_whole_file(file);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(TouchLog, AppendsAtMostOncePerIntervalAndReadsBack) {
  testing::TempDir dir;
  const auto file = dir.path() / "touch.log";
  const std::string a = new_id(), b = new_id();
  {
    auto log = TouchLog::open(file, 100ms);
    ASSERT_TRUE(log.ok()) << log.status().to_string();
    EXPECT_TRUE((*log)->recovered().empty());
    (*log)->record(a, 1000);
    (*log)->record(a, 1050);  // within the interval: not written
    (*log)->record(b, 1060);
    (*log)->record(a, 1100);  // one interval later: written
    EXPECT_EQ(line_count(file), 3u);
  }
  // A torn last line (the process died mid-write) and junk are skipped.
  std::ofstream(file, std::ios::app) << "not-an-id 5\n" << b << " 99x\n" << a.substr(0, 10);
  auto log = TouchLog::open(file, 100ms);
  ASSERT_TRUE(log.ok());
  EXPECT_EQ((*log)->recovered().size(), 2u);
  EXPECT_EQ((*log)->recovered().at(a), 1100);
  EXPECT_EQ((*log)->recovered().at(b), 1060);
}

TEST(TouchLog, RewritesWhenItGrowsKeepingTheNewestStamps) {
  testing::TempDir dir;
  const auto file = dir.path() / "touch.log";
  const std::string live = new_id(), gone = new_id();
  {
    auto log = std::move(TouchLog::open(file, 1ms)).value();
    log->record(gone, 1);
    log->forget(gone);
    for (int i = 1; i <= 3000; ++i) log->record(live, 10 * i);
    // Rewritten at least once: far fewer lines than uses.
    EXPECT_LT(line_count(file), 2000u);
    EXPECT_LT(log->lines(), 2000);
  }
  auto log = std::move(TouchLog::open(file, 1ms)).value();
  EXPECT_EQ(log->recovered().at(live), 30000);
  EXPECT_FALSE(log->recovered().contains(gone));
}

}  // namespace
}  // namespace modalfold::server
