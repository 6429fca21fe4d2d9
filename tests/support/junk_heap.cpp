// Linked into a test binary, this replaces the global operator new so every allocation
// starts filled with 0xFF bytes (a NaN for doubles and floats, -1 for integers) instead of
// whatever the heap held. Code that reads memory it never wrote - a container of Eigen
// fixed-size vectors grown without an explicit value, an uninitialised field - then gives
// NaNs or wrong answers that the binary's tests catch, deterministically, where an ordinary
// heap would hand out zeros from fresh pages most of the time.
#include <cstdlib>
#include <cstring>
#include <new>

namespace {
void* junk_alloc(std::size_t n) {
  void* p = std::malloc(n == 0 ? 1 : n);
  if (!p) throw std::bad_alloc();
  std::memset(p, 0xFF, n);
  return p;
}
}  // namespace

void* operator new(std::size_t n) {
  return junk_alloc(n);
}
void* operator new[](std::size_t n) {
  return junk_alloc(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
// The nothrow forms too (std::get_temporary_buffer, behind std::inplace_merge and
// std::stable_sort, allocates with them): else they would come from the default allocator and
// be freed by the replaced delete, which AddressSanitizer reports as a mismatch.
namespace {
void* junk_alloc_nothrow(std::size_t n) noexcept {
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p) std::memset(p, 0xFF, n);
  return p;
}
}  // namespace
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return junk_alloc_nothrow(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return junk_alloc_nothrow(n);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
