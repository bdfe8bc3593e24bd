// The payload's online identification on the reference platform's statics:
// the residual is what a plant with another platform body needs at rest
// beyond the model (exactly linear in the mass and first moment there), plus
// noise. It finds the mass and the horizontal COM, keeps the COM's height
// the configured one where a level platform cannot see it, keeps the
// configured values until excited, hands over without a step, ignores
// samples whose reference accelerates, and stays inside its bounds.
#include "stewart/control/payload.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "stewart/model/dynamics.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::control {
namespace {

constexpr double kDt = 1e-3;
const PlatformDescription kRef = reference_platform();
const double kNominal = kRef.mass.platform.mass;

PayloadEstimatorOptions options() {
  PayloadEstimatorOptions o;
  o.nominal = kNominal;
  o.min = 0.8 * kNominal;
  o.max = 1.6 * kNominal;
  o.forgetting_time = 30.0;
  return o;
}

// A plant whose platform weighs `mass` with its COM at `com`, at rest at a
// pose; the model has the reference platform's.
struct Samples {
  double mass = kNominal;
  Vec3 com = Vec3::Zero();
  double noise = 0.0;  // [N] per leg
  Pose pose = kRef.neutral;
  Vec3 model_com = Vec3::Zero();  // the configured centre of mass
  std::mt19937 rng{11};
  void feed(PayloadEstimator& e, int n, const LegVec& qdd = LegVec::Zero()) {
    MassProps configured = kRef.mass;
    configured.platform.com = model_com;
    const Dynamics model(kRef.geometry, configured);
    MassProps m = kRef.mass;
    m.platform.mass = mass;
    m.platform.inertia *= mass / kNominal;
    m.platform.com = com;
    const Dynamics plant(kRef.geometry, m);
    LegVec tau_model;
    Mat64 Y;
    model.inverse_dynamics_and_platform_regressor(rigid_state(pose), Vec6::Zero(), tau_model, Y);
    const LegVec exact = plant.static_forces(pose) - tau_model;
    std::normal_distribution<double> w(0.0, 1.0);
    for (int k = 0; k < n; ++k) {
      LegVec r = exact;
      for (int i = 0; i < kLegs; ++i) r[i] += noise * w(rng);
      e.update(r, Y, qdd, kDt);
      e.advance(kDt);
    }
  }
};

TEST(PayloadEstimator, FindsTheMassAndTheHorizontalComFromStaticForcesUnderNoise) {
  PayloadEstimator e(options());
  e.restart();
  Samples s;
  s.mass = 1.3 * kNominal;
  s.com = Vec3(0.3, -0.1, 0.2);
  s.noise = 200.0;  // 200 N per leg
  s.feed(e, 1500);  // 1.5 s, after the 0.5 s the gate waits for
  ASSERT_TRUE(e.excited());
  EXPECT_NEAR(e.estimate(), s.mass, 0.01 * s.mass);
  EXPECT_NEAR(e.com().x(), 0.3, 0.01);
  EXPECT_NEAR(e.com().y(), -0.1, 0.01);
  // At a level pose gravity has no moment about a vertical offset: the
  // height stays the configured one (the prior), not some noise.
  EXPECT_NEAR(e.com().z(), 0.0, 1e-3);
  s.feed(e, 3000);
  EXPECT_NEAR(e.fed_forward(), s.mass, 0.01 * s.mass) << "the handover (0.5 s) has long finished";
  EXPECT_NEAR(e.fed_com().x(), 0.3, 0.01);
}

// The height of the centre of mass is the configured one: tilted samples see
// it only weakly, and a sagging platform's would move it by decimetres. The
// mass and the horizontal COM are still found there (the tilt's moment of
// the height error enters them by at most sin(tilt) x the height).
TEST(PayloadEstimator, TheComsHeightIsTheConfiguredOneEvenWhenTilted) {
  PayloadEstimator e(options());
  e.restart();
  Samples s;
  s.mass = 1.2 * kNominal;
  s.com = Vec3(0.1, 0.05, 0.0);
  s.pose.angles = Vec3(0.15, 0.0, 0.0);
  s.feed(e, 1000);
  s.pose.angles = Vec3(0.0, -0.15, 0.0);
  s.feed(e, 1000);
  ASSERT_TRUE(e.excited());
  EXPECT_NEAR(e.estimate(), s.mass, 0.005 * s.mass);
  EXPECT_LT((e.com() - s.com).cwiseAbs().maxCoeff(), 0.002) << e.com().transpose();
  s.com.z() = 0.25;  // a height the configuration does not know
  s.feed(e, 2000);
  EXPECT_LT(std::abs(e.com().z()), 1e-3) << e.com().transpose();
}

// A configured height stays the height when the mass changes (the first
// moment's vertical part moves with the mass).
TEST(PayloadEstimator, AConfiguredHeightIsKeptWhateverTheMass) {
  PayloadEstimatorOptions o = options();
  o.nominal_com = Vec3(0.0, 0.0, 0.4);
  PayloadEstimator e(o);
  e.restart();
  Samples s;
  s.model_com = o.nominal_com;
  s.mass = 1.3 * kNominal;
  s.com = Vec3(0.2, 0.0, 0.4);
  s.pose.angles = Vec3(0.1, 0.0, 0.0);  // tilted: the height's moment is in the samples
  s.feed(e, 1500);
  ASSERT_TRUE(e.excited());
  EXPECT_NEAR(e.estimate(), s.mass, 0.005 * s.mass);
  EXPECT_NEAR(e.com().z(), 0.4, 1e-3) << e.com().transpose();
  EXPECT_NEAR(e.com().x(), 0.2, 2e-3) << e.com().transpose();
}

TEST(PayloadEstimator, KeepsTheConfiguredValuesUntilExcitedAndHandsOverWithoutAStep) {
  PayloadEstimator e(options());
  e.restart();
  Samples s;
  s.mass = 1.5 * kNominal;
  s.com = Vec3(0.3, 0.0, 0.0);
  double largest_step = 0.0, prev = e.fed_forward();
  int excited_at = -1;
  for (int k = 0; k < 3000; ++k) {
    s.feed(e, 1);
    if (excited_at < 0 && e.excited()) excited_at = k;
    if (excited_at < 0) {
      EXPECT_EQ(e.estimate(), kNominal) << k;
      EXPECT_EQ(e.fed_forward(), kNominal) << k;
      EXPECT_EQ(e.fed_com(), Vec3::Zero()) << k;
    }
    largest_step = std::max(largest_step, std::abs(e.fed_forward() - prev));
    prev = e.fed_forward();
  }
  // The first 0.5 s are the acceleration window's quiet; then |y|^2 of the
  // mass (about 17 (N/kg)^2) takes about half a second to reach 8.
  ASSERT_GT(excited_at, 500);
  EXPECT_LT(excited_at, 1200);
  // 600 kg handed over with a 0.5 s time constant: at most 600 x dt / 0.5 = 1.2 kg per cycle.
  EXPECT_LT(largest_step, 1.3);
  EXPECT_NEAR(e.fed_forward(), s.mass, 0.01 * s.mass);
}

TEST(PayloadEstimator, IgnoresSamplesWhileTheReferenceAccelerates) {
  PayloadEstimator e(options());
  e.restart();
  Samples s;
  s.mass = 1.4 * kNominal;
  s.feed(e, 3000, LegVec::Constant(2.0));  // 2 m/s^2: the measured motion's inertia would be in the residual
  EXPECT_EQ(e.information(), 0.0);
  EXPECT_FALSE(e.excited());
  EXPECT_EQ(e.fed_forward(), kNominal);
}

TEST(PayloadEstimator, StaysWithinItsBoundsAndRestartsFromWhatItFed) {
  PayloadEstimator e(options());
  e.restart();
  Samples s;
  s.mass = 3.0 * kNominal;  // beyond payload_max: the gains do not hold there
  s.com = Vec3(0.9, 0.0, 0.0);
  s.feed(e, 6000);
  EXPECT_DOUBLE_EQ(e.estimate(), 1.6 * kNominal);
  EXPECT_LE(e.com().x(), 0.5 + 1e-12);
  const double fed = e.fed_forward();
  e.restart();  // an engage: a fresh identification, from the values fed last
  EXPECT_FALSE(e.excited());
  EXPECT_EQ(e.estimate(), kNominal);
  EXPECT_EQ(e.fed_forward(), fed);
  s.mass = 0.5 * kNominal;
  s.com = Vec3::Zero();
  s.feed(e, 6000);
  EXPECT_DOUBLE_EQ(e.estimate(), 0.8 * kNominal);
}

TEST(PayloadEstimator, OffMeansTheConfiguredValues) {
  PayloadEstimatorOptions o = options();
  o.forgetting_time = 0.0;
  PayloadEstimator e(o);
  e.restart();
  Samples s;
  s.mass = 1.3 * kNominal;
  s.feed(e, 3000);
  EXPECT_FALSE(e.adapts());
  EXPECT_EQ(e.estimate(), kNominal);
  EXPECT_EQ(e.fed_forward(), kNominal);
}

}  // namespace
}  // namespace stewart::control
