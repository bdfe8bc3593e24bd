// The washout and its envelope scaling run every control cycle: they must
// not allocate. This binary counts every operator new around many steps.
#include <gtest/gtest.h>

#include <cmath>

#include "stewart/cueing/washout.hpp"
#include "stewart/model/platform.hpp"

#include "support/alloc_counter.hpp"

namespace stewart::cueing {
namespace {

TEST(CueingAllocations, StepAndScalingAllocateNothing) {
  const PlatformDescription p = reference_platform();
  Washout w(WashoutConfig{}, 1e-3);
  Envelope e;
  e.neutral = p.neutral;
  e.leg_min = p.limits.soft_min;
  e.leg_max = p.limits.soft_max;
  {
    int* volatile probe = new int(1);  // the counter works
    delete probe;
  }
  ASSERT_GT(stewart::test::allocations(), 0);
  double sink = 0.0;
  const long long before = stewart::test::allocations();
  for (int k = 0; k < 20000; ++k) {
    const double t = 1e-3 * k;
    CueInput in;
    in.specific_force = Vec3(20.0 * std::sin(t), 10.0 * std::cos(2.0 * t), 9.81 + 5.0 * std::sin(3.0 * t));
    in.angular_rate = Vec3(0.5 * std::sin(t), 0.3, -0.4 * std::cos(t));
    CuePose out = w.step(in);
    sink += scale_into_envelope(p.geometry, e, out) + out.offset[0];
  }
  EXPECT_EQ(stewart::test::allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace stewart::cueing
