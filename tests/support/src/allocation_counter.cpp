// Replaces the global operator new and, because Eigen allocates with malloc directly, interposes
// glibc's malloc family too; both count into one counter.
#include "ffmpc_test/allocation_counter.hpp"

#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);
}

namespace {
std::atomic<std::size_t> g_allocations{0};
std::atomic<std::size_t> g_live_bytes{0};
void count() {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
// p: the block just allocated (may be null).
void* held(void* p) {
  if (p != nullptr) g_live_bytes.fetch_add(malloc_usable_size(p), std::memory_order_relaxed);
  return p;
}
void release(void* p) {
  if (p != nullptr) g_live_bytes.fetch_sub(malloc_usable_size(p), std::memory_order_relaxed);
  __libc_free(p);
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  count();
  return held(__libc_malloc(size));
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return held(__libc_calloc(n, size));
}
void* realloc(void* p, std::size_t size) {
  count();
  const std::size_t before = p != nullptr ? malloc_usable_size(p) : 0;
  void* out = __libc_realloc(p, size);
  // A failed realloc keeps p; a successful one frees it (size 0 included).
  if (out != nullptr || size == 0) g_live_bytes.fetch_sub(before, std::memory_order_relaxed);
  return held(out);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return held(__libc_memalign(alignment, size));
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  *out = held(__libc_memalign(alignment, size));
  return *out == nullptr ? ENOMEM : 0;
}
void free(void* p) {
  release(p);
}
}

namespace {
void* counted_new(std::size_t size, std::size_t alignment) {
  count();
  if (size == 0) size = 1;
  void* p = alignment > alignof(std::max_align_t) ? __libc_memalign(alignment, size)
                                                  : __libc_malloc(size);
  if (p == nullptr) throw std::bad_alloc();
  return held(p);
}
}  // namespace

void* operator new(std::size_t size) {
  return counted_new(size, 0);
}
void* operator new[](std::size_t size) {
  return counted_new(size, 0);
}
void* operator new(std::size_t size, std::align_val_t al) {
  return counted_new(size, static_cast<std::size_t>(al));
}
void* operator new[](std::size_t size, std::align_val_t al) {
  return counted_new(size, static_cast<std::size_t>(al));
}
void operator delete(void* p) noexcept {
  release(p);
}
void operator delete[](void* p) noexcept {
  release(p);
}
void operator delete(void* p, std::size_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  release(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  release(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  release(p);
}

namespace ffmpc::test {

void reset_allocation_count() {
  g_allocations.store(0);
}
std::size_t allocation_count() {
  return g_allocations.load();
}
std::size_t live_bytes() {
  return g_live_bytes.load();
}

}  // namespace ffmpc::test
