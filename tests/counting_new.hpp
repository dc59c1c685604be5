#pragma once
// A counting replacement of the global allocation functions, the oracle of the
// "no heap allocation" tests. Include it in exactly one translation unit of a
// test executable. Every form that the program (or libstdc++) may call is
// replaced, nothrow and array forms included, so memory from one form is
// never released through another (AddressSanitizer checks that).
#include <atomic>
#include <cstdlib>
#include <new>

// GCC 12 flags free() in the replaced operator delete as mismatched with the
// replaced operator new once both are inlined into one caller; they match here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace sca_test {
inline std::atomic<long> g_allocations{0};
inline std::atomic<bool> g_counting{true};
inline void* countedMalloc(std::size_t size) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
}  // namespace sca_test

void* operator new(std::size_t size) {
  if (void* p = sca_test::countedMalloc(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (void* p = sca_test::countedMalloc(size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return sca_test::countedMalloc(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return sca_test::countedMalloc(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
