#pragma once
// An allocator for the big per-range arrays of the centre computation: blocks of 2 MiB and
// more are mmapped and marked MADV_HUGEPAGE, so filling hundreds of MB of records costs a few
// hundred page faults instead of tens of thousands (the faults dominated the profile).
// resize() leaves new elements default-initialised (see construct()).
#include <sys/mman.h>

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>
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
  // resize() default-initialises instead of zeroing: every user fills what it resizes (points
  // read from the file, records read back, range arrays computed), and a memset of tens of MB
  // the kernel has just zeroed is pure cost. assign()/insert() with a value are unaffected.
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};

template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace cfdtiles::foam
