#pragma once
// Allocator for the large grids (occupancy, distances): blocks of 4 MiB and more are 2 MiB
// aligned and, on Linux, advised to use transparent huge pages (MADV_HUGEPAGE). First-touch
// page faults otherwise dominate building a 24-million-voxel field: on the development VM,
// touching 96 MiB takes about 250 ms with 4 KiB pages and 10-30 ms with huge pages.
// Smaller blocks use operator new. A no-op advice where THP is disabled.
// See docs/architecture.md, "Modules".
#include <cstddef>
#include <new>
#include <vector>

namespace mogras::geometry {

namespace detail {
void* allocate_large(std::size_t bytes);
void deallocate_large(void* p, std::size_t bytes) noexcept;
}  // namespace detail

template <typename T>
struct LargeBufferAllocator {
  using value_type = T;
  LargeBufferAllocator() = default;
  template <typename U>
  LargeBufferAllocator(const LargeBufferAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(detail::allocate_large(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { detail::deallocate_large(p, n * sizeof(T)); }
  template <typename U>
  bool operator==(const LargeBufferAllocator<U>&) const noexcept {
    return true;
  }
};

/// A std::vector whose storage comes from LargeBufferAllocator.
template <typename T>
using LargeVector = std::vector<T, LargeBufferAllocator<T>>;

}  // namespace mogras::geometry
