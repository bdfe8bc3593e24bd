// No control step allocates. This binary replaces the global operator
// new/delete (all forms) and, through glibc's __libc_* entry points, malloc,
// calloc and realloc, and counts every allocation; each law runs 100k steps
// after warm-up with varying inputs, and the counts must not move.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "stewart/control/factory.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/model/platform.hpp"

namespace {
std::atomic<long> g_mallocs{0};
}  // namespace

// glibc exports its allocator under these names, so the C allocation
// functions can be wrapped by symbol interposition. Not under AddressSanitizer,
// which owns malloc itself (interposing it crashes ASan at start-up): there
// only operator new is counted.
#if defined(__SANITIZE_ADDRESS__)
#define STEWART_COUNT_MALLOC 0
#else
#define STEWART_COUNT_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}
#endif

#include "support/alloc_counter.hpp"

namespace stewart::control {
namespace {

class NoAlloc : public ::testing::TestWithParam<const char*> {};

TEST_P(NoAlloc, HundredThousandStepsAllocateNothing) {
  const auto pd = stewart::reference_platform();
  const stewart::Dynamics dyn(pd.geometry, pd.mass);
  MakeResult made = make_controller(GetParam(), &dyn);
  ASSERT_TRUE(made) << made.error;
  Controller& ctl = *made.controller;

  LegMeasurement m;
  LegReference ref;
  PlatformContext ctx;
  auto fill = [&](int k) {
    const double t = 1e-3 * k;
    Pose pose;
    pose.position = Vec3(0.1 * std::sin(t), 0.1 * std::cos(t), 3.0);
    ref.q = stewart::leg_lengths(pd.geometry, pose);
    for (int i = 0; i < 6; ++i) {
      ref.qd[i] = 0.05 * std::cos(t + i);
      ref.qdd[i] = -0.05 * std::sin(t + i);
      m.q[i] = ref.q[i] - 1e-3 * std::sin(3 * t + i);
      m.qd[i] = ref.qd[i] - 1e-2 * std::cos(3 * t + i);
    }
    ctx.position = pose.position;
    ctx.twist << 0.1 * std::cos(t), -0.1 * std::sin(t), 0, 0, 0, 0;
    ctx.twist_ref = ctx.twist;
    ctx.twist_dot_ref << -0.1 * std::sin(t), -0.1 * std::cos(t), 0, 0, 0, 0;
  };
  for (int k = 0; k < 1000; ++k) {  // warm-up
    fill(k);
    ctl.step(m, ref, ctx, 1e-3);
  }
  const long before = stewart::test::allocations();
  const long mallocs_before = g_mallocs.load();
  long faults = 0;
  double checksum = 0.0;
  for (int k = 0; k < 100000; ++k) {
    fill(k);
    const ControlOutput out = ctl.step(m, ref, ctx, 1e-3);
    faults += is_fault(out.status) ? 1 : 0;
    checksum += out.force[k % 6];
  }
  // Fault paths too.
  m.q[2] = std::nan("");
  for (int k = 0; k < 1000; ++k) faults -= is_fault(ctl.step(m, ref, ctx, 1e-3).status) ? 1 : 0;
  const long after = stewart::test::allocations();
  const long mallocs_after = g_mallocs.load();
  EXPECT_EQ(after - before, 0) << GetParam();
  EXPECT_EQ(mallocs_after - mallocs_before, 0) << GetParam();
  EXPECT_EQ(faults, -1000);
  EXPECT_TRUE(std::isfinite(checksum));
  // The counter works: a heap allocation is seen.
  auto* probe = new double(1.0);
  EXPECT_EQ(stewart::test::allocations() - after, 1);
  if (STEWART_COUNT_MALLOC) {
    EXPECT_GE(g_mallocs.load() - mallocs_after, 1);
  } else {
    std::printf("malloc not counted under AddressSanitizer (it owns malloc); operator new is\n");
  }
  delete probe;
}

INSTANTIATE_TEST_SUITE_P(Control, NoAlloc, ::testing::Values("proposed", "proposed-paper", "sun", "pid", "as"));

}  // namespace
}  // namespace stewart::control
