// The one guard before the drives (control/output.hpp): forces within the
// limit pass untouched, larger ones are clamped and flagged, and a
// non-finite force is reported with its leg instead of being replaced.
#include "stewart/control/output.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace stewart::control {
namespace {

TEST(OutputGuard, WithinTheLimitUntouched) {
  LegVec f;
  f << -100.0, 0.0, 1.0, 999.0, -1000.0, 1000.0;
  const LegVec before = f;
  const OutputCheck c = guard_output(f, 1000.0);
  EXPECT_TRUE(c.finite);
  EXPECT_FALSE(c.clamped);
  EXPECT_EQ(f, before);
}

TEST(OutputGuard, BeyondTheLimitClampedBothWays) {
  LegVec f;
  f << 2500.0, -2500.0, 10.0, 0.0, 0.0, 1e300;
  const OutputCheck c = guard_output(f, 1000.0);
  EXPECT_TRUE(c.finite);
  EXPECT_TRUE(c.clamped);
  EXPECT_DOUBLE_EQ(f[0], 1000.0);
  EXPECT_DOUBLE_EQ(f[1], -1000.0);
  EXPECT_DOUBLE_EQ(f[2], 10.0);
  EXPECT_DOUBLE_EQ(f[5], 1000.0);
}

TEST(OutputGuard, NonFiniteNamesTheLegAndIsNotReplaced) {
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    LegVec f = LegVec::Constant(50.0);
    f[3] = bad;
    const OutputCheck c = guard_output(f, 1000.0);
    EXPECT_FALSE(c.finite);
    EXPECT_EQ(c.leg, 3);
    EXPECT_FALSE(std::isfinite(f[3])) << "the caller writes nothing; no number stands in for it";
  }
}

}  // namespace
}  // namespace stewart::control
