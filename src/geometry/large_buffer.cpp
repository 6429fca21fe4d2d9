#include "mogras/geometry/large_buffer.hpp"

#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace mogras::geometry::detail {

namespace {
constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kLargeThreshold = std::size_t(4) << 20;
}  // namespace

void* allocate_large(std::size_t bytes) {
  if (bytes < kLargeThreshold) return ::operator new(bytes);
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  (void)madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves normal pages
#endif
  return p;
}

void deallocate_large(void* p, std::size_t bytes) noexcept {
  if (bytes < kLargeThreshold)
    ::operator delete(p);
  else
    std::free(p);
}

}  // namespace mogras::geometry::detail
