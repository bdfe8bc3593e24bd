// Synchronised moves and stops, and the reference limiter.
#include <cmath>

#include <gtest/gtest.h>

#include "stewart/runtime/motion.hpp"

namespace stewart::runtime {
namespace {

TEST(MovePath, ArrivesOnTimeWithinItsLimitsOnOneStraightLine) {
  const Pose a{Vec3(0, 0, 1.8), Vec3::Zero()}, b{Vec3(0.1, -0.05, 2.0), Vec3(0.02, 0.0, -0.1)};
  const MovePath m(a, b, 0.1, 0.5);
  ASSERT_GT(m.duration(), 0.0);
  double vmax = 0.0, amax = 0.0;
  const Vec6 dir = (b.as_vec() - a.as_vec()).normalized();
  for (double t = 0.0; t <= m.duration(); t += 1e-3) {
    const auto s = m.sample(t);
    vmax = std::max(vmax, s.rate.cwiseAbs().maxCoeff());
    amax = std::max(amax, s.acc.cwiseAbs().maxCoeff());
    // On the line from a to b: the offset from a is parallel to b - a.
    const Vec6 off = s.pose.as_vec() - a.as_vec();
    EXPECT_LT((off - off.dot(dir) * dir).norm(), 1e-12);
  }
  EXPECT_LE(vmax, 0.1 + 1e-9);
  EXPECT_LE(amax, 0.5 + 1e-9);
  EXPECT_LT((m.sample(m.duration()).pose.as_vec() - b.as_vec()).norm(), 1e-12);
  EXPECT_EQ(m.sample(m.duration() + 1).rate.norm(), 0.0);
}

TEST(StopPath, EveryAxisComesToRestAtTheSameInstant) {
  PoseSample s;
  s.pose = Pose{Vec3(0.2, 0.1, 3.0), Vec3(0.05, 0, 0)};
  s.rate << 0.2, -0.1, 0.5, 0.025, 0.0, 0.0;
  const StopPath p(s, 5.0);
  EXPECT_NEAR(p.duration(), 0.5 / 5.0, 1e-12);
  for (double t = 0.0; t < p.duration(); t += 1e-3) {
    const auto x = p.sample(t);
    // Rate stays parallel to the initial rate: the platform keeps to one path.
    const double k = x.rate[2] / s.rate[2];
    EXPECT_LT((x.rate - k * s.rate).norm(), 1e-12);
    EXPECT_LE(x.acc.cwiseAbs().maxCoeff(), 5.0 + 1e-9);
  }
  EXPECT_EQ(p.sample(p.duration()).rate.norm(), 0.0);
}

TEST(ReferenceLimiter, FollowsASmoothReferenceInsideTheLimits) {
  const PlatformDescription ref = reference_platform();
  LimitsConfig lim;
  ReferenceLimiter f(ref, lim, 1e-3);
  f.reset(ref.neutral);
  double worst = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * 1e-3;
    PoseSample raw;
    raw.pose = Pose{Vec3(0.05 * std::sin(t), 0, 2.0), Vec3::Zero()};
    raw.rate[0] = 0.05 * std::cos(t);
    raw.acc[0] = -0.05 * std::sin(t);
    const auto out = f.step(raw);
    if (t > 0.5) worst = std::max(worst, std::abs(out.pose.position.x() - raw.pose.position.x()));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(f.events().pose_clamped, 0u);
  EXPECT_EQ(f.events().legs_projected, 0u);
}

TEST(ReferenceLimiter, LimitsVelocityAndClampsThePoseBox) {
  const PlatformDescription ref = reference_platform();
  LimitsConfig lim;
  lim.velocity.setConstant(0.2);
  ReferenceLimiter f(ref, lim, 1e-3);
  f.reset(ref.neutral);
  PoseSample raw;
  raw.pose = Pose{Vec3(5.0, 0.0, 2.0), Vec3::Zero()};  // far outside the box (X <= 0.5)
  double vmax = 0.0;
  for (int k = 0; k < 6000; ++k) vmax = std::max(vmax, std::abs(f.step(raw).rate[0]));
  EXPECT_LE(vmax, 0.2 + 1e-9);
  EXPECT_GT(f.events().pose_clamped, 0u);
  EXPECT_GT(f.events().rate_limited, 0u);
  EXPECT_LE(f.current().pose.position.x(), lim.pose_max[0] + 1e-9);
  EXPECT_TRUE(f.admissible(f.current().pose));
}

TEST(ReferenceLimiter, ProjectsIntoTheSoftLegLimitsAndSaysSo) {
  PlatformDescription ref = reference_platform();
  ref.limits.soft_max = 3.4;  // tight, so that Z = 2.4 (legs ~3.5 m) is out of reach
  LimitsConfig lim;
  ReferenceLimiter f(ref, lim, 1e-3);
  f.reset(ref.neutral);
  PoseSample raw;
  raw.pose = Pose{Vec3(0.0, 0.0, 2.4), Vec3::Zero()};
  for (int k = 0; k < 3000; ++k) f.step(raw);
  EXPECT_GT(f.events().legs_projected, 0u);
  const LegVec l = leg_lengths(ref.geometry, f.current().pose);
  EXPECT_LE(l.maxCoeff(), 3.4 + 1e-9);
  EXPECT_GT(l.maxCoeff(), 3.39);  // it went as far as it could
}

TEST(ReferenceLimiter, NonFiniteInputHoldsTheReference) {
  const PlatformDescription ref = reference_platform();
  ReferenceLimiter f(ref, LimitsConfig{}, 1e-3);
  f.reset(ref.neutral);
  PoseSample raw;
  raw.pose.position = Vec3(std::nan(""), 0, 2.0);
  for (int k = 0; k < 100; ++k) f.step(raw);
  EXPECT_TRUE(f.current().pose.as_vec().allFinite());
  EXPECT_LT((f.current().pose.as_vec() - ref.neutral.as_vec()).norm(), 1e-12);
}

}  // namespace
}  // namespace stewart::runtime
