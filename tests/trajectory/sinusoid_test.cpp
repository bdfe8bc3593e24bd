// The MATLAB demo's sinusoid: formula values, derivatives against finite
// differences, the amplitude scale, and its reach on the reference platform.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stewart/model/platform.hpp"
#include "stewart/trajectory/sinusoid.hpp"

namespace st = stewart::trajectory;
using stewart::Vec6;

TEST(DemoSinusoid, MatchesDemoFormulas) {
  const st::DemoSinusoid s;
  for (double t : {0.0, 0.3, 1.7, 4.2, 9.9}) {
    const auto p = s.sample(t);
    EXPECT_NEAR(p.pose.position.x(), 0.5 * std::sin(3 * t), 1e-15);
    EXPECT_NEAR(p.pose.position.y(), 0.25 * std::sin(3 * t + std::numbers::pi / 2), 1e-15);
    EXPECT_NEAR(p.pose.position.z(), 3 + 0.25 * std::sin(3 * t), 1e-15);
    EXPECT_NEAR(p.pose.angles.x(), -0.3 * std::sin(3 * t), 1e-15);
    EXPECT_NEAR(p.pose.angles.y(), 0.3 * std::sin(3 * t), 1e-15);
    EXPECT_NEAR(p.pose.angles.z(), 0.3 * std::sin(3 * t), 1e-15);
  }
}

TEST(DemoSinusoid, DerivativesMatchFiniteDifferences) {
  const st::DemoSinusoid s({0.7, 3.0, 10.0});
  const double h = 1e-5;
  for (int k = 0; k < 200; ++k) {
    const double t = 0.0517 * k;
    const auto p = s.sample(t);
    const Vec6 fd1 = (s.sample(t + h).pose.as_vec() - s.sample(t - h).pose.as_vec()) / (2 * h);
    const Vec6 fd2 = (s.sample(t + h).rate - s.sample(t - h).rate) / (2 * h);
    ASSERT_LT((fd1 - p.rate).cwiseAbs().maxCoeff(), 1e-8) << "t = " << t;
    ASSERT_LT((fd2 - p.acc).cwiseAbs().maxCoeff(), 1e-6) << "t = " << t;
  }
}

TEST(DemoSinusoid, AmplitudeScaleScalesDeviationFromOffset) {
  const st::DemoSinusoid one;
  const st::DemoSinusoid half({0.5, 3.0, 10.0});
  Vec6 offset = Vec6::Zero();
  offset[2] = 3.0;
  for (double t : {0.2, 1.1, 2.9}) {
    const Vec6 d1 = one.sample(t).pose.as_vec() - offset;
    const Vec6 d2 = half.sample(t).pose.as_vec() - offset;
    EXPECT_LT((d2 - 0.5 * d1).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((half.sample(t).acc - 0.5 * one.sample(t).acc).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(DemoSinusoid, FullDemoExceedsSoftLimitScaledDemoFits) {
  const auto plat = stewart::reference_platform();
  const double period = 2 * std::numbers::pi / 3;
  const auto full = st::check_reach(st::DemoSinusoid{}, plat.geometry, plat.limits, 0, period, 1e-4);
  // plant-reference.md: the demo reaches 3.23 ... 4.68 m.
  EXPECT_NEAR(full.min_length, 3.23, 0.006);
  EXPECT_NEAR(full.max_length, 4.68, 0.006);
  EXPECT_FALSE(full.within_limits);
  EXPECT_DOUBLE_EQ(full.violated_limit, plat.limits.soft_max);
  EXPECT_GT(full.violation_length, plat.limits.soft_max);
  EXPECT_GE(full.violation_leg, 1);
  EXPECT_LE(full.violation_leg, 6);

  const auto scaled = st::check_reach(st::DemoSinusoid({0.8, 3.0, 10.0}), plat.geometry,
                                      plat.limits, 0, period, 1e-4);
  EXPECT_TRUE(scaled.within_limits) << "max " << scaled.max_length;
}
