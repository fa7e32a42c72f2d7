#include "tests/support/alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace firmware::alloc {
namespace {
thread_local bool t_counting = false;
std::atomic<uint64_t> g_count{0};
inline void note() noexcept {
  if (t_counting) g_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

void set_counting(bool on) noexcept { t_counting = on; }
bool counting() noexcept { return t_counting; }
uint64_t count() noexcept { return g_count.load(std::memory_order_relaxed); }
void reset() noexcept { g_count.store(0, std::memory_order_relaxed); }

}  // namespace firmware::alloc

#if defined(ROV_SANITIZED) || defined(__SANITIZE_ADDRESS__) || defined(ROV_NO_MALLOC_HOOK)
#define ROV_COUNT_MALLOC 0
#else
#define ROV_COUNT_MALLOC 1
#endif

#if ROV_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  firmware::alloc::note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  firmware::alloc::note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  firmware::alloc::note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace {
void* counted_new(std::size_t n) {
#if !ROV_COUNT_MALLOC
  firmware::alloc::note();
#endif
  if (n == 0) n = 1;
  void* p = std::malloc(n);  // counted by malloc above
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* counted_new_aligned(std::size_t n, std::size_t al) {
  firmware::alloc::note();
  if (n == 0) n = 1;
  void* p = std::aligned_alloc(al, (n + al - 1) / al * al);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t n, std::align_val_t a) { return counted_new_aligned(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_new_aligned(n, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
