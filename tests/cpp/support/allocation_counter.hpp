// Heap-allocation counter for the "zero allocations per tick" tests.
//
// Replaces malloc/calloc/realloc/memalign/posix_memalign/aligned_alloc (glibc:
// Eigen allocates through malloc, not operator new; an executable's definitions
// interpose over libc's for every shared library, libpinocchio included) and
// the global operator new/delete with counting versions.
//
// Include this header in exactly ONE translation unit of a test executable
// (replacement allocation functions may not be inline). Usage:
//   const long before = poise::test::heapAllocations();
//   ...per-tick calls...
//   BOOST_TEST(poise::test::heapAllocations() == before);
#pragma once

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace poise::test {
inline std::atomic<long> g_heap_allocations{0};
inline thread_local long t_heap_allocations = 0;  // constant-initialised: no allocation of its own
/// Number of heap allocations (malloc family + operator new) so far.
inline long heapAllocations() { return g_heap_allocations.load(std::memory_order_relaxed); }
/// The same, made by the calling thread only (other threads of the process may allocate meanwhile).
inline long threadHeapAllocations() { return t_heap_allocations; }
inline void countAllocation() {
  g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_heap_allocations;
}
}  // namespace poise::test

#if defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void __libc_free(void*);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) noexcept {
  poise::test::countAllocation();
  return __libc_malloc(n);
}
void free(void* p) noexcept { __libc_free(p); }
void* calloc(std::size_t a, std::size_t b) noexcept {
  poise::test::countAllocation();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) noexcept {
  poise::test::countAllocation();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t al, std::size_t n) noexcept {
  poise::test::countAllocation();
  return __libc_memalign(al, n);
}
void* aligned_alloc(std::size_t al, std::size_t n) noexcept {
  poise::test::countAllocation();
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, std::size_t al, std::size_t n) noexcept {
  poise::test::countAllocation();
  void* p = __libc_memalign(al, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"
#endif

// operator new goes through the counted malloc above (glibc) or counts itself.
namespace poise::test::detail {
inline void* countedNew(std::size_t n) {
#if !defined(__GLIBC__)
  countAllocation();
#endif
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
inline void* countedAlignedNew(std::size_t n, std::size_t al) {
#if !defined(__GLIBC__)
  countAllocation();
#endif
  void* p = nullptr;
  if (posix_memalign(&p, al < sizeof(void*) ? sizeof(void*) : al, n ? n : 1) == 0) return p;
  throw std::bad_alloc();
}
}  // namespace poise::test::detail

void* operator new(std::size_t n) { return poise::test::detail::countedNew(n); }
void* operator new[](std::size_t n) { return poise::test::detail::countedNew(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return std::malloc(n ? n : 1); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return std::malloc(n ? n : 1); }
void* operator new(std::size_t n, std::align_val_t a) { return poise::test::detail::countedAlignedNew(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return poise::test::detail::countedAlignedNew(n, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
