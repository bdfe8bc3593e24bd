// try_push never allocates: this binary replaces the global operator new
// (all forms) and counts calls; after the ring is built, many pushes (with
// the ring full, emptied, and wrapping) must leave the count unchanged.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "stewart/runtime/log_ring.hpp"
#include "stewart/runtime/status_line.hpp"

namespace {
std::atomic<long> g_allocations{0};

void* counted_alloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* counted_alloc_aligned(std::size_t n, std::align_val_t al) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, ((n + a - 1) / a) * a)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t al) { return counted_alloc_aligned(n, al); }
void* operator new[](std::size_t n, std::align_val_t al) { return counted_alloc_aligned(n, al); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace stewart::runtime {
namespace {

TEST(LogRingAlloc, TheCounterSeesAllocations) {
  // Guards the test itself: the replacement is really in use.
  const long before = g_allocations.load();
  auto ring = std::make_unique<LogRing>(64);
  EXPECT_GT(g_allocations.load(), before);
}

TEST(LogRingAlloc, TryPushAndPublishNeverAllocate) {
  LogRing ring(1024);
  LoopStatus status;
  LogRecord rec;
  LogRecord out;
  StatusSnapshot snap;
  const long before = g_allocations.load();
  long accepted = 0;
  for (int i = 0; i < 200000; ++i) {
    rec.t = i * 1e-3;
    accepted += ring.try_push(rec) ? 1 : 0;  // fills, then drops
    if (i % 3000 == 0)
      while (ring.pop(out)) {}
    snap.t = rec.t;
    status.publish(snap);
  }
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_GT(ring.dropped(), 0u);
  EXPECT_GT(accepted, 1024);
}

}  // namespace
}  // namespace stewart::runtime
