#include "core/solve/huge_page_memory.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <numeric>

namespace modalfold {
namespace {

constexpr std::size_t kSmall = 1000;
constexpr std::size_t kLarge = kHugePageMinBytes + 12345;

/// Fills `bytes` bytes with a pattern that differs between neighbouring bytes.
void fill(void* block, std::size_t bytes) {
  auto* p = static_cast<unsigned char*>(block);
  for (std::size_t k = 0; k < bytes; ++k) p[k] = static_cast<unsigned char>(k * 7 + 3);
}

bool holds_pattern(const void* block, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(block);
  for (std::size_t k = 0; k < bytes; ++k) {
    if (p[k] != static_cast<unsigned char>(k * 7 + 3)) return false;
  }
  return true;
}

TEST(HugePageMemory, BlocksOfEitherKindAreWritableAndAligned) {
  for (std::size_t bytes : {std::size_t{1}, kSmall, kLarge}) {
    void* block = huge_page_malloc(bytes);
    ASSERT_NE(block, nullptr);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(block) % 16, 0u) << bytes;
    fill(block, bytes);
    EXPECT_TRUE(holds_pattern(block, bytes));
    huge_page_free(block);
  }
  huge_page_free(nullptr);
}

TEST(HugePageMemory, CallocIsZeroedOnBothSidesOfTheThreshold) {
  for (std::size_t count : {kSmall, kLarge / 8}) {
    auto* block = static_cast<double*>(huge_page_calloc(count, sizeof(double)));
    ASSERT_NE(block, nullptr);
    EXPECT_EQ(std::accumulate(block, block + count, 0.0), 0.0) << count;
    huge_page_free(block);
  }
  EXPECT_EQ(huge_page_calloc(static_cast<std::size_t>(-1) / 2, 4), nullptr);
}

TEST(HugePageMemory, ReallocKeepsContentsAcrossTheThreshold) {
  void* block = huge_page_realloc(nullptr, kSmall);
  fill(block, kSmall);
  block = huge_page_realloc(block, kLarge);  // malloc'd -> mapped
  ASSERT_NE(block, nullptr);
  EXPECT_TRUE(holds_pattern(block, kSmall));
  fill(block, kLarge);
  block = huge_page_realloc(block, kLarge * 2);  // mapped -> mapped
  ASSERT_NE(block, nullptr);
  EXPECT_TRUE(holds_pattern(block, kLarge));
  block = huge_page_realloc(block, kSmall);  // mapped -> malloc'd
  ASSERT_NE(block, nullptr);
  EXPECT_TRUE(holds_pattern(block, kSmall));
  huge_page_free(block);
}

TEST(HugePageMemory, VectorOnHugePagesHoldsItsElements) {
  HugePageVector<int> values(kLarge / sizeof(int));
  std::iota(values.begin(), values.end(), 0);
  EXPECT_EQ(values.back(), static_cast<int>(values.size()) - 1);
  values.resize(10);
  values.shrink_to_fit();
  EXPECT_EQ(values[9], 9);
}

}  // namespace
}  // namespace modalfold
