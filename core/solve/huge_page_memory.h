#pragma once
/// Memory for CHOLMOD's arrays (and other large arrays filled once), the large ones on transparent
/// huge pages where the kernel offers them on request (`madvise` mode): a factor of a 100k-vertex
/// sheet is hundreds of MB touched for the first time at its factorization, and on 4 KiB pages its
/// page faults cost more than the factorization's arithmetic (measured at 320x320, 20 modes:
/// process CPU time 10.1 -> 6.6 s with every allocation on huge pages). Where huge pages are not
/// available the request is ignored and the memory is ordinary.

#include <cstddef>
#include <new>
#include <vector>

namespace modalfold {

/// malloc, calloc, realloc and free with that policy: blocks of kHugePageMinBytes or more
/// are their own anonymous mapping, advised for huge pages; smaller ones come from malloc.
/// Each block records its kind, so huge_page_free takes any pointer these returned.
void* huge_page_malloc(std::size_t bytes);
void* huge_page_calloc(std::size_t count, std::size_t size);
void* huge_page_realloc(void* block, std::size_t bytes);
void huge_page_free(void* block);

/// Smallest block given its own huge-page mapping: below a few huge pages (2 MiB each on
/// x86-64) the mapping's rounding would waste more than the faults saved.
inline constexpr std::size_t kHugePageMinBytes = std::size_t{8} << 20;

/// A std::allocator on these functions, for the large one-shot arrays outside CHOLMOD (the
/// assembler's element slots: ~200 MB at 320x320, filled once).
template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  explicit HugePageAllocator(const HugePageAllocator<U>&) {}
  T* allocate(std::size_t count) {
    if (count > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    void* block = huge_page_malloc(count * sizeof(T));
    if (block == nullptr) throw std::bad_alloc();
    return static_cast<T*>(block);
  }
  void deallocate(T* block, std::size_t) { huge_page_free(block); }
  friend bool operator==(const HugePageAllocator&, const HugePageAllocator&) { return true; }
  friend bool operator!=(const HugePageAllocator&, const HugePageAllocator&) { return false; }
};

template <class T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace modalfold
