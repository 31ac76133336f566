#include "core/solve/huge_page_memory.h"

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace modalfold {
namespace {

/// Every block starts with this header, so that free and realloc know how it was obtained.
struct BlockHeader {
  std::size_t bytes;  ///< the caller's size
  bool mapped;        ///< its own mapping (else from malloc)
};
/// The bytes the header takes: a multiple of malloc's alignment, so the caller's memory keeps
/// it (and a mapping's, page-aligned, starts the caller's memory on a cache line). The header
/// itself needs only its own alignment, which malloc's blocks have: an over-aligned header
/// type would be misaligned in them.
constexpr std::size_t kHeaderBytes = 64;
static_assert(sizeof(BlockHeader) <= kHeaderBytes && kHeaderBytes % alignof(std::max_align_t) == 0);

BlockHeader* header_of(void* block) {
  return reinterpret_cast<BlockHeader*>(static_cast<char*>(block) - kHeaderBytes);
}
/// The caller's memory of the block that starts at `base`.
void* payload_of(void* base) { return static_cast<char*>(base) + kHeaderBytes; }

void* mapped_block(std::size_t bytes) {
  const std::size_t total = bytes + kHeaderBytes;
  void* base = mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (base == MAP_FAILED) return nullptr;
#ifdef MADV_HUGEPAGE
  madvise(base, total, MADV_HUGEPAGE);  // advice only: failure leaves ordinary pages
#endif
  auto* header = static_cast<BlockHeader*>(base);
  header->bytes = bytes;
  header->mapped = true;
  return payload_of(base);
}

void* malloc_block(std::size_t bytes, bool zeroed) {
  void* base = zeroed ? std::calloc(1, bytes + kHeaderBytes) : std::malloc(bytes + kHeaderBytes);
  if (base == nullptr) return nullptr;
  auto* header = static_cast<BlockHeader*>(base);
  header->bytes = bytes;
  header->mapped = false;
  return payload_of(base);
}

void* block_of(std::size_t bytes, bool zeroed) {
  if (bytes > std::numeric_limits<std::size_t>::max() - kHeaderBytes) return nullptr;
  // A fresh anonymous mapping reads as zeros: calloc needs no clearing there.
  return bytes >= kHugePageMinBytes ? mapped_block(bytes) : malloc_block(bytes, zeroed);
}

}  // namespace

void* huge_page_malloc(std::size_t bytes) { return block_of(bytes, false); }

void* huge_page_calloc(std::size_t count, std::size_t size) {
  if (size != 0 && count > std::numeric_limits<std::size_t>::max() / size) return nullptr;
  return block_of(count * size, true);
}

void huge_page_free(void* block) {
  if (block == nullptr) return;
  BlockHeader* header = header_of(block);
  if (header->mapped) {
    munmap(header, header->bytes + kHeaderBytes);
  } else {
    std::free(header);
  }
}

void* huge_page_realloc(void* block, std::size_t bytes) {
  if (block == nullptr) return huge_page_malloc(bytes);
  BlockHeader* header = header_of(block);
  if (!header->mapped && bytes < kHugePageMinBytes) {
    void* base = std::realloc(header, bytes + kHeaderBytes);
    if (base == nullptr) return nullptr;
    static_cast<BlockHeader*>(base)->bytes = bytes;
    return payload_of(base);
  }
  void* grown = huge_page_malloc(bytes);
  if (grown == nullptr) return nullptr;  // the old block stays valid, as realloc's does
  std::memcpy(grown, block, header->bytes < bytes ? header->bytes : bytes);
  huge_page_free(block);
  return grown;
}

}  // namespace modalfold
