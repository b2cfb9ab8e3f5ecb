#pragma once
// An allocator for the big per-range arrays of the centre computation: blocks of 2 MiB and
// more are mmapped and marked MADV_HUGEPAGE, so filling hundreds of MB of records costs a few
// hundred page faults instead of tens of thousands (the faults dominated the profile).
#include <sys/mman.h>

#include <cstddef>
#include <new>
#include <vector>

namespace cfdtiles::foam {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr size_t kHuge = size_t{2} << 20;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}
  T* allocate(size_t n) {
    size_t bytes = n * sizeof(T);
    if (bytes < kHuge) return static_cast<T*>(::operator new(bytes));
    size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
    void* p = ::mmap(nullptr, rounded, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    ::madvise(p, rounded, MADV_HUGEPAGE);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    size_t bytes = n * sizeof(T);
    if (bytes < kHuge) {
      ::operator delete(p);
      return;
    }
    ::munmap(p, (bytes + kHuge - 1) / kHuge * kHuge);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};

template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace cfdtiles::foam
