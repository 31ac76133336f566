#include "server/durable_file.h"

#include <gtest/gtest.h>

#include "test_support.h"

namespace modalfold::server {
namespace {

TEST(DurableFile, WriteReplaceReadRemove) {
  testing::TempDir dir;
  const auto file = dir.path() / "a.pb";
  ASSERT_TRUE(write_file_atomically(file, "first").ok());
  ASSERT_TRUE(write_file_atomically(file, std::string("sec\0nd", 6)).ok());
  auto read = read_whole_file(file);
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(*read, std::string("sec\0nd", 6));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1);  // no temp file left behind
  ASSERT_TRUE(remove_file_durably(file).ok());
  EXPECT_FALSE(std::filesystem::exists(file));
  EXPECT_TRUE(remove_file_durably(file).ok());  // already gone is fine
  EXPECT_EQ(read_whole_file(file).status().code(), StatusCode::kNotFound);
}

TEST(DurableFile, MissingDirectoryIsAnError) {
  testing::TempDir dir;
  EXPECT_FALSE(write_file_atomically(dir.path() / "no" / "x.pb", "x").ok());
}

TEST(DurableFile, RecognisesTempFiles) {
  EXPECT_TRUE(is_temp_file("/d/abc.pb.tmp-0123abcd0123abcd"));
  EXPECT_FALSE(is_temp_file("/d/abc.pb"));
}

}  // namespace
}  // namespace modalfold::server
