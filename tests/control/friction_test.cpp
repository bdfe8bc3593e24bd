// The friction's online identification on synthetic residuals: it finds a
// leg's Coulomb friction under a gravity offset and inertia noise, reads a
// pure offset as no friction, keeps the configured value until a leg has
// moved both ways and then moves off it gradually, and stays inside its bounds.
#include "stewart/control/friction.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace stewart::control {
namespace {

constexpr double kDt = 1e-3;
const LegVec kQuasiStatic = LegVec::Zero();  // reference acceleration [m/s^2]

// A leg moving sin-wise at 1 Hz, 10 mm/s peak; its residual is
// offset + friction * sign(v) + inertia error + noise.
struct Leg {
  double offset = 0.0, friction = 0.0, inertia = 0.0, noise = 0.0;
  std::mt19937 rng{7};
  double t = 0.0;
  void step(FrictionEstimator& est) {
    t += kDt;
    const double w = 2.0 * std::numbers::pi;
    const double v = 0.01 * std::cos(w * t), a = -0.01 * w * std::sin(w * t);
    std::normal_distribution<double> n(0.0, 1.0);
    LegVec r, qd;
    for (int i = 0; i < kLegs; ++i) {
      r[i] = offset + friction * (v > 0 ? 1.0 : -1.0) + inertia * a + noise * n(rng);
      qd[i] = v;
    }
    est.update(r, qd, LegVec::Constant(a), kDt);
  }
};

FrictionEstimatorOptions options(double initial = 0.0) {
  FrictionEstimatorOptions o;
  o.initial = initial;
  o.max = 1000.0;
  o.rate = 2.0;
  o.gate_velocity = 0.002;
  o.fraction = 0.9;
  return o;
}

TEST(FrictionEstimator, FindsTheCoulombFrictionUnderAnOffsetAndInertiaNoise) {
  FrictionEstimator est(options());
  Leg leg;
  leg.offset = 4000.0;  // the leg's share of the platform's weight, say, mis-modelled
  leg.friction = 300.0;
  leg.inertia = 200.0;  // [kg] of mass the model does not know
  leg.noise = 150.0;    // [N] rms, acceleration from differenced velocities
  for (int k = 0; k < 10'000; ++k) leg.step(est);
  for (int i = 0; i < kLegs; ++i) EXPECT_NEAR(est.estimate()[i], 0.9 * 300.0, 10.0) << "leg " << i;
}

TEST(FrictionEstimator, ReadsAnOffsetAloneAsNoFriction) {
  FrictionEstimator est(options());
  Leg leg;
  leg.offset = -2500.0;
  leg.inertia = 200.0;
  leg.noise = 200.0;
  for (int k = 0; k < 10'000; ++k) leg.step(est);
  for (int i = 0; i < kLegs; ++i) EXPECT_LT(est.estimate()[i], 10.0) << "leg " << i;
}

TEST(FrictionEstimator, KeepsTheConfiguredValueUntilALegHasMovedBothWays) {
  FrictionEstimator est(options(150.0));
  LegVec r = LegVec::Constant(700.0), up = LegVec::Constant(0.01), slow = LegVec::Constant(0.001);
  for (int k = 0; k < 5000; ++k) est.update(r, up, kQuasiStatic, kDt);    // only up
  for (int k = 0; k < 5000; ++k) est.update(r, slow, kQuasiStatic, kDt);  // below the gate: not used
  for (int i = 0; i < kLegs; ++i) EXPECT_DOUBLE_EQ(est.estimate()[i], 150.0);
  // Then down, with 300 N less: 150 N of friction, identified, 0.9 of it fed
  // forward, reached gradually (no step of the fed-forward force).
  const LegVec down = -up, r_down = LegVec::Constant(400.0);
  double last = est.estimate()[0], largest_step = 0.0;
  for (int k = 0; k < 2000; ++k) {
    est.update(r_down, down, kQuasiStatic, kDt);
    largest_step = std::max(largest_step, std::abs(est.estimate()[0] - last));
    last = est.estimate()[0];
  }
  EXPECT_NEAR(est.estimate()[0], 0.9 * 150.0, 1e-9);
  EXPECT_LT(largest_step, 0.1);  // [N] per cycle
}

TEST(FrictionEstimator, StaysInsideItsBoundsAndIgnoresNonFiniteSamples) {
  FrictionEstimatorOptions o = options();
  o.max = 100.0;
  FrictionEstimator est(o);
  const LegVec up = LegVec::Constant(0.01), down = -up;
  for (int k = 0; k < 3000; ++k) {
    est.update(LegVec::Constant(5000.0), up, kQuasiStatic, kDt);
    est.update(LegVec::Constant(-5000.0), down, kQuasiStatic, kDt);
  }
  for (int i = 0; i < kLegs; ++i) EXPECT_DOUBLE_EQ(est.estimate()[i], 100.0);
  // Moving up with less force than down: negative friction, held at 0.
  FrictionEstimator neg(options());
  for (int k = 0; k < 3000; ++k) {
    neg.update(LegVec::Constant(-300.0), up, kQuasiStatic, kDt);
    neg.update(LegVec::Constant(300.0), down, kQuasiStatic, kDt);
  }
  for (int i = 0; i < kLegs; ++i) EXPECT_DOUBLE_EQ(neg.estimate()[i], 0.0);
  LegVec r = LegVec::Constant(std::nan("")), qd = up;
  qd[1] = std::nan("");
  neg.update(r, qd, kQuasiStatic, kDt);
  for (int i = 0; i < kLegs; ++i) EXPECT_DOUBLE_EQ(neg.estimate()[i], 0.0);
}

// Motion whose reference acceleration went above accel_gate within the last
// accel_window is not used: there the measured acceleration's lag behind
// the force reads as friction.
TEST(FrictionEstimator, UsesOnlyQuasiStaticMotion) {
  FrictionEstimator est(options(50.0));
  const LegVec up = LegVec::Constant(0.01), down = -up, fast = LegVec::Constant(2.0);
  for (int k = 0; k < 3000; ++k) {
    est.update(LegVec::Constant(300.0), up, fast, kDt);
    est.update(LegVec::Constant(-300.0), down, fast, kDt);
  }
  for (int i = 0; i < kLegs; ++i) EXPECT_DOUBLE_EQ(est.estimate()[i], 50.0) << "accelerating: not used";
  // Quasi-static again, both ways, but within accel_window (0.5 s) of the
  // fast part: not yet (used, these 0.1 s each way would move it off 50 N).
  for (int k = 0; k < 100; ++k) {
    est.update(LegVec::Constant(300.0), up, kQuasiStatic, kDt);
    est.update(LegVec::Constant(-300.0), down, kQuasiStatic, kDt);
  }
  for (int i = 0; i < kLegs; ++i) EXPECT_DOUBLE_EQ(est.estimate()[i], 50.0) << "0.1 s after";
  for (int k = 0; k < 3000; ++k) {
    est.update(LegVec::Constant(300.0), up, kQuasiStatic, kDt);
    est.update(LegVec::Constant(-300.0), down, kQuasiStatic, kDt);
  }
  for (int i = 0; i < kLegs; ++i) EXPECT_NEAR(est.estimate()[i], 0.9 * 300.0, 1e-6);
}

TEST(FrictionEstimator, DoesNothingWithoutARate) {
  FrictionEstimatorOptions o = options(42.0);
  o.rate = 0.0;
  FrictionEstimator est(o);
  EXPECT_FALSE(est.adapts());
  for (int k = 0; k < 3000; ++k) {
    est.update(LegVec::Constant(300.0), LegVec::Constant(0.01), kQuasiStatic, kDt);
    est.update(LegVec::Constant(-300.0), LegVec::Constant(-0.01), kQuasiStatic, kDt);
  }
  for (int i = 0; i < kLegs; ++i) EXPECT_DOUBLE_EQ(est.estimate()[i], 42.0);
}

}  // namespace
}  // namespace stewart::control
