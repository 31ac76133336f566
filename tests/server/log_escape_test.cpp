// Wire text in log lines: one line, printable ASCII, bounded.

#include "core/common/log_escape.h"

#include <gtest/gtest.h>

namespace modalfold {
namespace {

TEST(LogEscape, PlainIdsAreUnchanged) {
  const std::string id = "0123456789abcdef0123456789abcdef-fedcba9876543210fedcba9876543210";
  EXPECT_EQ(escape_for_log(id), id);
  EXPECT_EQ(escape_for_log(""), "");
}

TEST(LogEscape, LineBreaksAndTerminalEscapesCannotForgeLines) {
  // A forged second log line, an ANSI "clear screen", a C1 CSI and a quote.
  const std::string hostile = "abc\nrpc GetJob id=x -> OK\r\t\x1b[2J\xc2\x9b\"\\\x7f";
  const std::string shown = escape_for_log(hostile);
  EXPECT_EQ(shown, "abc\\nrpc GetJob id=x -> OK\\r\\t\\x1b[2J\\xc2\\x9b\\\"\\\\\\x7f");
  for (const char c : shown) {
    EXPECT_TRUE(c >= 0x20 && c < 0x7f)
        << "byte " << static_cast<int>(static_cast<unsigned char>(c));
  }
  EXPECT_EQ(escape_for_log(std::string("a\0b", 3)), "a\\x00b");
}

TEST(LogEscape, LongTextIsCutAndCounted) {
  const std::string huge(1 << 20, 'x');
  const std::string shown = escape_for_log(huge);
  EXPECT_EQ(shown, std::string(kLoggedTextBytes, 'x') + "...(+" +
                       std::to_string(huge.size() - kLoggedTextBytes) + " bytes)");
  EXPECT_EQ(escape_for_log("abcdef", 3), "abc...(+3 bytes)");
  // The bound is on input bytes: escapes at most quadruple them.
  EXPECT_LE(escape_for_log(std::string(5000, '\x1b')).size(), 4 * kLoggedTextBytes + 20);
}

}  // namespace
}  // namespace modalfold
