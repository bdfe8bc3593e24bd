// try_push never allocates: this binary replaces the global operator new
// (all forms) and counts calls; after the ring is built, many pushes (with
// the ring full, emptied, and wrapping) must leave the count unchanged.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "stewart/runtime/log_ring.hpp"
#include "stewart/runtime/status_line.hpp"

#include "support/alloc_counter.hpp"

namespace stewart::runtime {
namespace {

TEST(LogRingAlloc, TheCounterSeesAllocations) {
  // Guards the test itself: the replacement is really in use.
  const long before = stewart::test::allocations();
  auto ring = std::make_unique<LogRing>(64);
  EXPECT_GT(stewart::test::allocations(), before);
}

TEST(LogRingAlloc, TryPushAndPublishNeverAllocate) {
  LogRing ring(1024);
  LoopStatus status;
  LogRecord rec;
  LogRecord out;
  StatusSnapshot snap;
  const long before = stewart::test::allocations();
  long accepted = 0;
  for (int i = 0; i < 200000; ++i) {
    rec.t = i * 1e-3;
    accepted += ring.try_push(rec) ? 1 : 0;  // fills, then drops
    if (i % 3000 == 0)
      while (ring.pop(out)) {}
    snap.t = rec.t;
    status.publish(snap);
  }
  EXPECT_EQ(stewart::test::allocations(), before);
  EXPECT_GT(ring.dropped(), 0u);
  EXPECT_GT(accepted, 1024);
}

}  // namespace
}  // namespace stewart::runtime
