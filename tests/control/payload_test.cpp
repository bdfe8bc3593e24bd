// The payload's online identification on synthetic samples: it finds the
// mass from gravity-like regressors under noise, keeps the configured mass
// until excited, hands the estimate over without a step, ignores samples
// whose reference accelerates, and stays inside its bounds.
#include "stewart/control/payload.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace stewart::control {
namespace {

constexpr double kDt = 1e-3;
constexpr double kNominal = 1200.0;

PayloadEstimatorOptions options() {
  PayloadEstimatorOptions o;
  o.nominal = kNominal;
  o.min = 0.8 * kNominal;
  o.max = 1.6 * kNominal;
  o.forgetting_time = 30.0;
  return o;
}

// The platform column of a platform held against gravity (about g / 6 per
// leg, a little more on legs that lean), and the residual of a plant whose
// platform weighs `mass`, with noise.
struct Samples {
  double mass = kNominal;
  double noise = 0.0;  // [N] per leg
  std::mt19937 rng{11};
  LegVec column = (LegVec() << 1.70, 1.75, 1.68, 1.72, 1.74, 1.69).finished();
  void feed(PayloadEstimator& e, int n, const LegVec& qdd = LegVec::Zero()) {
    std::normal_distribution<double> w(0.0, 1.0);
    for (int k = 0; k < n; ++k) {
      LegVec r = (mass - kNominal) * column;
      for (int i = 0; i < kLegs; ++i) r[i] += noise * w(rng);
      e.update(r, column, qdd, kDt);
      e.advance(kDt);
    }
  }
};

TEST(PayloadEstimator, FindsTheMassFromStaticForcesUnderNoise) {
  PayloadEstimator e(options());
  e.restart(kNominal);
  Samples s;
  s.mass = 1.3 * kNominal;
  s.noise = 200.0;  // 200 N per leg, against 600 kg x 1.7 N/kg of offset
  s.feed(e, 1500);  // 1.5 s, after the 0.5 s the gate waits for
  ASSERT_TRUE(e.excited());
  EXPECT_NEAR(e.estimate(), s.mass, 0.01 * s.mass);
  s.feed(e, 3000);
  EXPECT_NEAR(e.fed_forward(), s.mass, 0.01 * s.mass) << "the handover (0.5 s) has long finished";
}

TEST(PayloadEstimator, KeepsTheConfiguredMassUntilExcitedAndHandsOverWithoutAStep) {
  PayloadEstimator e(options());
  e.restart(kNominal);
  Samples s;
  s.mass = 1.5 * kNominal;
  // The first 0.5 s: the acceleration window's quiet; then until the
  // information reaches `excitation` the estimate is the nominal mass.
  double largest_step = 0.0, prev = e.fed_forward();
  int excited_at = -1;
  for (int k = 0; k < 3000; ++k) {
    s.feed(e, 1);
    if (excited_at < 0 && e.excited()) excited_at = k;
    if (excited_at < 0) {
      EXPECT_EQ(e.estimate(), kNominal) << k;
      EXPECT_EQ(e.fed_forward(), kNominal) << k;
    }
    largest_step = std::max(largest_step, std::abs(e.fed_forward() - prev));
    prev = e.fed_forward();
  }
  ASSERT_GT(excited_at, 500);
  // |y|^2 = 17.8 (N/kg)^2: excitation 8 takes 0.45 s of samples after the gate's 0.5 s.
  EXPECT_LT(excited_at, 1100);
  // 600 kg handed over with a 0.5 s time constant: at most 600 x dt / 0.5 = 1.2 kg per cycle.
  EXPECT_LT(largest_step, 1.3);
  EXPECT_NEAR(e.fed_forward(), s.mass, 0.01 * s.mass);
}

TEST(PayloadEstimator, IgnoresSamplesWhileTheReferenceAccelerates) {
  PayloadEstimator e(options());
  e.restart(kNominal);
  Samples s;
  s.mass = 1.4 * kNominal;
  s.feed(e, 3000, LegVec::Constant(2.0));  // 2 m/s^2: the measured motion's inertia would be in the residual
  EXPECT_EQ(e.information(), 0.0);
  EXPECT_FALSE(e.excited());
  EXPECT_EQ(e.fed_forward(), kNominal);
}

TEST(PayloadEstimator, StaysWithinItsBoundsAndRestartsFromTheMassItFed) {
  PayloadEstimator e(options());
  e.restart(kNominal);
  Samples s;
  s.mass = 3.0 * kNominal;  // beyond payload_max: the gains do not hold there
  s.feed(e, 6000);
  EXPECT_DOUBLE_EQ(e.estimate(), 1.6 * kNominal);
  EXPECT_LE(e.fed_forward(), 1.6 * kNominal);
  const double fed = e.fed_forward();
  e.restart(fed);  // an engage: a fresh identification, from the mass fed last
  EXPECT_FALSE(e.excited());
  EXPECT_EQ(e.estimate(), kNominal);
  EXPECT_EQ(e.fed_forward(), fed);
  s.mass = 0.5 * kNominal;
  s.feed(e, 6000);
  EXPECT_DOUBLE_EQ(e.estimate(), 0.8 * kNominal);
}

TEST(PayloadEstimator, OffMeansTheNominalMass) {
  PayloadEstimatorOptions o = options();
  o.forgetting_time = 0.0;
  PayloadEstimator e(o);
  e.restart(kNominal);
  Samples s;
  s.mass = 1.3 * kNominal;
  s.feed(e, 3000);
  EXPECT_FALSE(e.adapts());
  EXPECT_EQ(e.estimate(), kNominal);
  EXPECT_EQ(e.fed_forward(), kNominal);
}

}  // namespace
}  // namespace stewart::control
