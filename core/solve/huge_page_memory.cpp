#include "core/solve/huge_page_memory.h"

#include <sys/mman.h>

#include <cstdlib>
#include <cstring>
#include <limits>

namespace modalfold {
namespace {

/// Every block starts with this header, so that free and realloc know how it was obtained.
/// Its size keeps the caller's memory at malloc's alignment (16 bytes) and more.
struct alignas(64) BlockHeader {
  std::size_t bytes;  ///< the caller's size
  bool mapped;        ///< its own mapping (else from malloc)
};

BlockHeader* header_of(void* block) { return static_cast<BlockHeader*>(block) - 1; }

void* mapped_block(std::size_t bytes) {
  const std::size_t total = bytes + sizeof(BlockHeader);
  void* base = mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (base == MAP_FAILED) return nullptr;
#ifdef MADV_HUGEPAGE
  madvise(base, total, MADV_HUGEPAGE);  // advice only: failure leaves ordinary pages
#endif
  auto* header = static_cast<BlockHeader*>(base);
  header->bytes = bytes;
  header->mapped = true;
  return header + 1;
}

void* malloc_block(std::size_t bytes, bool zeroed) {
  void* base = zeroed ? std::calloc(1, bytes + sizeof(BlockHeader))
                      : std::malloc(bytes + sizeof(BlockHeader));
  if (base == nullptr) return nullptr;
  auto* header = static_cast<BlockHeader*>(base);
  header->bytes = bytes;
  header->mapped = false;
  return header + 1;
}

void* block_of(std::size_t bytes, bool zeroed) {
  if (bytes > std::numeric_limits<std::size_t>::max() - sizeof(BlockHeader)) return nullptr;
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
    munmap(header, header->bytes + sizeof(BlockHeader));
  } else {
    std::free(header);
  }
}

void* huge_page_realloc(void* block, std::size_t bytes) {
  if (block == nullptr) return huge_page_malloc(bytes);
  BlockHeader* header = header_of(block);
  if (!header->mapped && bytes < kHugePageMinBytes) {
    void* base = std::realloc(header, bytes + sizeof(BlockHeader));
    if (base == nullptr) return nullptr;
    auto* moved = static_cast<BlockHeader*>(base);
    moved->bytes = bytes;
    return moved + 1;
  }
  void* grown = huge_page_malloc(bytes);
  if (grown == nullptr) return nullptr;  // the old block stays valid, as realloc's does
  std::memcpy(grown, block, header->bytes < bytes ? header->bytes : bytes);
  huge_page_free(block);
  return grown;
}

}  // namespace modalfold
