#pragma once
// An allocator for arrays that start all zero and are mostly never written: the region
// accumulators, whose finest-LoD voxels mostly get no cell. Blocks of 64 KiB and more are fresh
// anonymous mappings, which the kernel hands out zeroed page by page on first touch, so the
// untouched voxels cost neither a page fault nor a memset (clearing every accumulator was a
// fifth of a build's CPU on large regions). Smaller blocks come zeroed from calloc.
// resize() without a value leaves new elements as allocated (zero), see construct().
#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>

namespace cfdtiles::build {

template <class T>
struct ZeroedAllocator {
  static_assert(std::is_trivially_default_constructible_v<T> && std::is_trivially_destructible_v<T>,
                "an all-zero block must be a valid array of T");
  using value_type = T;
  static constexpr size_t kMapped = size_t{64} << 10;
  ZeroedAllocator() = default;
  template <class U>
  ZeroedAllocator(const ZeroedAllocator<U>&) {}
  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kMapped) {
      void* p = std::calloc(n, sizeof(T));
      if (!p) throw std::bad_alloc();
      return static_cast<T*>(p);
    }
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kMapped)
      std::free(p);
    else
      ::munmap(p, bytes);
  }
  // Value-initialisation would write the zeros the block already holds (and touch every page).
  template <class U>
  void construct(U*) noexcept {}
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  bool operator==(const ZeroedAllocator<U>&) const {
    return true;
  }
};

}  // namespace cfdtiles::build
