// The paper's Section 4 trajectory: values from the formulas of
// paper-notes.md (re-typed here, not taken from the implementation), position
// continuity at the corners, derivatives against finite differences, and what
// corner blending may and may not change.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stewart/model/platform.hpp"
#include "stewart/trajectory/paper.hpp"

namespace st = stewart::trajectory;
using stewart::Vec6;

namespace {

// Eqs. (30)-(34), literally.
Vec6 paper_formula(double t) {
  double X = 0.1;
  if (t > 1 && t <= 2) X = 0.2 * t - 0.1;
  else if (t > 2 && t <= 3) X = 0.3;
  else if (t > 3 && t <= 4) X = -0.2 * t + 0.9;
  double Y = 0.1;
  if (t > 2 && t <= 3) Y = 0.2 * t - 0.3;
  else if (t > 3 && t <= 4) Y = 0.3;
  else if (t > 4 && t <= 5) Y = -0.2 * t + 1.1;
  const double Z = t <= 1 ? 0.5 * t + 2.5 : 3.0;
  double a = 0.0;
  if (t > 1 && t <= 5) a = 0.025 * t - 0.025;
  else if (t > 5) a = 0.1;
  Vec6 x;
  x << X, Y, Z, a, 0.0, 0.0;
  return x;
}

const std::vector<double> kCorners{1.0, 2.0, 3.0, 4.0, 5.0};

bool near_corner(double t, double margin) {
  for (double c : kCorners)
    if (std::abs(t - c) < margin) return true;
  return false;
}

}  // namespace

TEST(PaperTrajectory, KnownValues) {
  const st::PaperTrajectory p;
  EXPECT_NEAR(p.sample(1.5).pose.position.x(), 0.2 * 1.5 - 0.1, 1e-15);
  EXPECT_NEAR(p.sample(0.0).pose.position.z(), 0.5 * 0.0 + 2.5, 1e-15);
  EXPECT_NEAR(p.sample(1.0).pose.position.z(), 0.5 * 1.0 + 2.5, 1e-15);
  EXPECT_NEAR(p.sample(5.0).pose.angles.x(), 0.025 * 5.0 - 0.025, 1e-15);
  EXPECT_NEAR(p.sample(3.5).pose.position.y(), 0.3, 1e-15);
  EXPECT_NEAR(p.sample(4.5).pose.position.y(), -0.2 * 4.5 + 1.1, 1e-15);
  EXPECT_DOUBLE_EQ(p.duration(), 10.0);
}

TEST(PaperTrajectory, MatchesFormulasEverywhere) {
  const st::PaperTrajectory p;
  for (int k = 0; k <= 10000; ++k) {
    const double t = 1e-3 * k;
    const Vec6 got = p.sample(t).pose.as_vec();
    const Vec6 want = paper_formula(t);
    ASSERT_LT((got - want).cwiseAbs().maxCoeff(), 1e-14) << "t = " << t;
  }
}

TEST(PaperTrajectory, PositionContinuousAtCorners) {
  const st::PaperTrajectory p;
  const double eps = 1e-9;
  for (double c : kCorners) {
    const Vec6 l = p.sample(c - eps).pose.as_vec();
    const Vec6 r = p.sample(c + eps).pose.as_vec();
    // Largest slope is 0.5 m/s: a jump would be >> 1 m/s * 2 eps.
    EXPECT_LT((l - r).cwiseAbs().maxCoeff(), 2.0 * eps) << "corner " << c;
  }
}

TEST(PaperTrajectory, StartsWithZVelocityAndHoldsBeforeStart) {
  const st::PaperTrajectory p;
  const auto s0 = p.sample(0.0);
  EXPECT_NEAR(s0.rate[2], 0.5, 1e-15);
  const auto sm = p.sample(-1.0);
  EXPECT_LT((sm.pose.as_vec() - s0.pose.as_vec()).norm(), 1e-15);
  EXPECT_EQ(sm.rate.norm(), 0.0);
  EXPECT_EQ(sm.acc.norm(), 0.0);
}

TEST(PaperTrajectory, ExactModeRatesAreSegmentSlopesAndAccelerationZero) {
  const st::PaperTrajectory p;
  const double h = 1e-6;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k + 0.0005;
    const auto s = p.sample(t);
    EXPECT_EQ(s.acc.norm(), 0.0);
    if (near_corner(t, 2 * h) || t < 2 * h) continue;
    const Vec6 fd = (p.sample(t + h).pose.as_vec() - p.sample(t - h).pose.as_vec()) / (2 * h);
    ASSERT_LT((fd - s.rate).cwiseAbs().maxCoeff(), 1e-8) << "t = " << t;
  }
  // Right-continuous at a corner: the rate of the segment that starts there.
  EXPECT_NEAR(p.sample(1.0).rate[0], 0.2, 1e-15);
  EXPECT_NEAR(p.sample(1.0).rate[2], 0.0, 1e-15);
}

class PaperBlend : public ::testing::TestWithParam<st::CornerBlend> {};

TEST_P(PaperBlend, DerivativesMatchFiniteDifferences) {
  const double w = 0.2;
  const st::PaperTrajectory p({GetParam(), w, 10.0});
  const double h = 1e-5;
  for (int k = 1; k <= 1000; ++k) {
    const double t = 0.00713 * k;
    // Avoid the window edges, where the C1 blend's acceleration steps.
    bool edge = false;
    for (double c : kCorners)
      if (std::abs(std::abs(t - c) - w / 2) < 2 * h) edge = true;
    if (edge) continue;
    const auto s = p.sample(t);
    const Vec6 fd1 = (p.sample(t + h).pose.as_vec() - p.sample(t - h).pose.as_vec()) / (2 * h);
    const Vec6 fd2 = (p.sample(t + h).rate - p.sample(t - h).rate) / (2 * h);
    ASSERT_LT((fd1 - s.rate).cwiseAbs().maxCoeff(), 1e-8) << "t = " << t;
    ASSERT_LT((fd2 - s.acc).cwiseAbs().maxCoeff(), 1e-6) << "t = " << t;
  }
}

TEST_P(PaperBlend, VelocityContinuousAndPositionChangeBounded) {
  const double w = 0.3;
  const st::PaperTrajectory blended({GetParam(), w, 10.0});
  const st::PaperTrajectory exact;
  EXPECT_EQ(blended.blend(), GetParam());
  const double eps = 1e-9;
  // At the corners and at both window edges the rate must not step.
  for (double c : kCorners) {
    for (double t : {c - w / 2, c, c + w / 2}) {
      const Vec6 dl = blended.sample(t - eps).rate;
      const Vec6 dr = blended.sample(t + eps).rate;
      EXPECT_LT((dl - dr).cwiseAbs().maxCoeff(), 1e-6) << "t = " << t;
    }
    // The exact trajectory does step somewhere at each corner (the test can fail).
    EXPECT_GT((exact.sample(c - eps).rate - exact.sample(c + eps).rate).cwiseAbs().maxCoeff(), 0.02);
  }
  // Largest velocity step of any corner: Z at t = 1, from 0.5 to 0 m/s.
  const double dv_max = 0.5;
  // A blended ramp departs from the exact one by at most (area under the
  // velocity difference) dv * w / 8 for a linear velocity ramp; a smoothstep stays below that.
  const double bound = dv_max * w / 8.0;
  double worst = 0.0;
  double worst_acc = 0.0;
  for (int k = 0; k <= 20000; ++k) {
    const double t = 5e-4 * k;
    const auto b = blended.sample(t);
    const double d = (b.pose.as_vec() - exact.sample(t).pose.as_vec()).cwiseAbs().maxCoeff();
    worst = std::max(worst, d);
    worst_acc = std::max(worst_acc, b.acc.cwiseAbs().maxCoeff());
    if (!near_corner(t, w / 2 + 1e-9)) {
      ASSERT_LT(d, 1e-12) << "outside the windows the position must be the paper's, t = " << t;
    }
  }
  EXPECT_LE(worst, bound + 1e-12);
  EXPECT_GT(worst, 0.5 * bound);  // it does smooth
  // Finite acceleration: a velocity step dv spread over w needs at least dv / w.
  EXPECT_GE(worst_acc, dv_max / w * 0.99);
  EXPECT_LE(worst_acc, 1.5 * dv_max / w + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Blends, PaperBlend,
                         ::testing::Values(st::CornerBlend::kC1, st::CornerBlend::kC2),
                         [](const auto& i) { return std::string(st::to_string(i.param)); });

TEST(PaperTrajectory, WindowIsClampedAndZeroMeansExact) {
  EXPECT_DOUBLE_EQ(st::PaperTrajectory({st::CornerBlend::kC2, 5.0, 10.0}).window(), 1.0);
  const st::PaperTrajectory z({st::CornerBlend::kC2, 0.0, 10.0});
  EXPECT_EQ(z.blend(), st::CornerBlend::kNone);
  const st::PaperTrajectory n({st::CornerBlend::kC1, std::nan(""), 10.0});
  EXPECT_EQ(n.blend(), st::CornerBlend::kNone);
}

TEST(PaperTrajectory, ReachOnReferencePlatform) {
  const auto plat = stewart::reference_platform();
  const st::PaperTrajectory p;
  const auto r = st::check_reach(p, plat.geometry, plat.limits, 0.0, 10.0, 1e-3);
  EXPECT_TRUE(r.within_limits);
  // plant-reference.md: leg lengths 3.41 ... 4.11 m.
  EXPECT_NEAR(r.min_length, 3.41, 0.006);
  EXPECT_NEAR(r.max_length, 4.11, 0.006);
  // plant-reference.md: legs at t = 0.
  const stewart::LegVec l0 = stewart::leg_lengths(plat.geometry, p.sample(0.0).pose);
  const double want[6] = {3.4086, 3.4457, 3.4954, 3.4454, 3.5796, 3.5925};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(l0[i], want[i], 6e-5) << "leg " << i + 1;
}

TEST(PaperTrajectory, DesiredLegMotionIsConsistent) {
  const auto plat = stewart::reference_platform();
  const st::PaperTrajectory p({st::CornerBlend::kC2, 0.2, 10.0});
  const double h = 1e-5;
  for (double t : {0.5, 0.95, 1.03, 2.5, 4.97}) {
    const auto m = st::desired_leg_motion(plat.geometry, p.sample(t));
    const auto mp = st::desired_leg_motion(plat.geometry, p.sample(t + h));
    const auto mm = st::desired_leg_motion(plat.geometry, p.sample(t - h));
    EXPECT_LT((m.q - stewart::leg_lengths(plat.geometry, p.sample(t).pose)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(((mp.q - mm.q) / (2 * h) - m.qd).cwiseAbs().maxCoeff(), 1e-7) << "t = " << t;
    EXPECT_LT(((mp.qd - mm.qd) / (2 * h) - m.qdd).cwiseAbs().maxCoeff(), 1e-5) << "t = " << t;
  }
}
