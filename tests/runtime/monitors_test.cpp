// The following-error and oscillation monitors on synthetic signals: each
// trips on what it is for, within the time its header states, and never on
// sensor noise, smooth motion, a step to the force limit or a transient.
#include "stewart/runtime/monitors.hpp"

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace stewart::runtime {
namespace {

constexpr double kRate = 1000.0;
constexpr std::int64_t kPeriodNs = 1'000'000;
constexpr double kForceLimit = 16964.0;  // the reference platform's actuator

WatchdogConfig defaults(double rate_hz = kRate, int delay = 1) {
  WatchdogConfig w;
  const WatchdogDefaults d = watchdog_defaults(rate_hz, delay);
  w.following_error = d.following_error;
  w.following_time = d.following_time;
  w.oscillation_force = d.oscillation_force;
  w.oscillation_min_hz = d.oscillation_min_hz;
  w.oscillation_time = d.oscillation_time;
  return w;
}

struct Outcome {
  bool tripped = false;
  double at = -1.0;  // [s] loop time of the trip
  MonitorTrip trip;
};

// Feeds `force(t, leg)` to an oscillation monitor for `seconds`, stops at the first trip.
Outcome oscillate(const WatchdogConfig& w, double seconds, const std::function<double(double, int)>& force,
              double rate_hz = kRate) {
  OscillationMonitor m(w.oscillation_force, w.oscillation_min_hz, w.oscillation_time);
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
  const auto n = static_cast<std::int64_t>(seconds * rate_hz);
  Outcome r;
  for (std::int64_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    LegVec f;
    for (int i = 0; i < kLegs; ++i) f[i] = force(t, i);
    if (const MonitorTrip trip = m.update(f, k * period_ns)) {
      r.tripped = true;
      r.at = t;
      r.trip = trip;
      return r;
    }
  }
  return r;
}

double clamp_limit(double f) { return std::clamp(f, -kForceLimit, kForceLimit); }

TEST(OscillationMonitor, TripsOnALimitCycleOfAFewKilonewtonsWithinTheStatedTime) {
  const WatchdogConfig w = defaults();
  for (const double hz : {50.0, 75.0, 100.0, 111.0, 150.0}) {
    for (const double amplitude : {3000.0, 5000.0}) {
      SCOPED_TRACE(std::to_string(hz) + " Hz, " + std::to_string(amplitude) + " N");
      // Legs 1, 3, 5 against 2, 4, 6, on a holding force of 4 kN, from t = 1 s on.
      const Outcome r = oscillate(w, 3.0, [&](double t, int leg) {
        const double s = t < 1.0 ? 0.0 : amplitude * std::sin(2 * std::numbers::pi * hz * (t - 1.0));
        return 4000.0 + (leg % 2 == 0 ? s : -s);
      });
      ASSERT_TRUE(r.tripped);
      EXPECT_EQ(r.trip.fault, Fault::kOscillation);
      // oscillation_time after the first reversal (at most half a period
      // after the onset) or 4 periods, whichever is longer.
      const double first = 0.5 / hz;
      const double expect = std::max(w.oscillation_time, 3.5 / hz);
      EXPECT_GE(r.at - 1.0, expect) << "tripped too early";
      EXPECT_LE(r.at - 1.0, first + expect + 1.0 / hz + 0.002);
      // The code: the swings' mean amplitude and their frequency.
      EXPECT_NEAR(static_cast<double>(r.trip.code & 0xFFFFu), amplitude, 0.1 * amplitude);
      EXPECT_NEAR(static_cast<double>(r.trip.code >> 16), hz, 0.1 * hz);
    }
  }
}

TEST(OscillationMonitor, TripsOnABangBangCycleAtTheForceLimit) {
  // The CAN backend's park-descent limit cycle: ~111 Hz, flat at the limit.
  const Outcome r = oscillate(defaults(), 2.0, [](double t, int leg) {
    const double s = clamp_limit(40000.0 * std::sin(2 * std::numbers::pi * 111.0 * t));
    return leg % 2 == 0 ? s : -s;
  });
  ASSERT_TRUE(r.tripped);
  EXPECT_LE(r.at, 0.2 + 0.02);
  EXPECT_GT(r.trip.code & 0xFFFFu, 15000u);
}

TEST(OscillationMonitor, NeverOnWhiteNoiseSteps) {
  // Force steps of 500 N RMS per cycle (white force noise of 354 N, what 2 µm
  // of position noise costs the law with velocity from positions), and of
  // twice that, for 100 s, on a holding force and on a smooth trajectory.
  std::mt19937_64 rng(7);
  for (const double step_rms : {500.0, 1000.0}) {
    std::normal_distribution<double> noise(0.0, step_rms / std::numbers::sqrt2);
    const Outcome r = oscillate(defaults(), 100.0, [&](double t, int leg) {
      return 4000.0 + 6000.0 * std::sin(2 * std::numbers::pi * 0.5 * t + leg) + noise(rng);
    });
    EXPECT_FALSE(r.tripped) << step_rms << " N RMS steps tripped at t = " << r.at;
  }
}

TEST(OscillationMonitor, NeverOnSmoothMotionRampsOrASingleStep) {
  const WatchdogConfig w = defaults();
  // A large smooth ramp from one force limit to the other in 0.1 s and back, again and again.
  EXPECT_FALSE(oscillate(w, 10.0, [](double t, int) {
                 const double phase = std::fmod(t, 0.2) / 0.1;  // 0..2
                 return kForceLimit * (phase < 1.0 ? 2 * phase - 1 : 3 - 2 * phase);
               }).tripped);
  // A single step to the force limit (and one from one limit to the other), held.
  EXPECT_FALSE(oscillate(w, 2.0, [](double t, int) { return t < 1.0 ? 0.0 : kForceLimit; }).tripped);
  EXPECT_FALSE(oscillate(w, 2.0, [](double t, int) { return t < 1.0 ? -kForceLimit : kForceLimit; }).tripped);
  // A force briefly at its limit, again every 50 ms (a corner, a safe stop's onset).
  EXPECT_FALSE(oscillate(w, 2.0, [](double t, int) { return std::fmod(t, 0.05) < 0.01 ? kForceLimit : 4000.0; }).tripped);
  // A step that rings: 8 kN at 50 Hz dying out with 20 ms, every 0.3 s.
  EXPECT_FALSE(oscillate(w, 5.0, [](double t, int) {
                 const double s = std::fmod(t, 0.3);
                 return 4000.0 + 8000.0 * std::exp(-s / 0.02) * std::cos(2 * std::numbers::pi * 50.0 * s);
               }).tripped);
}

TEST(OscillationMonitor, NotBelowItsAmplitudeNorItsFrequency) {
  const WatchdogConfig w = defaults();
  // 1.8 kN at 111 Hz: swings of 3.6 kN, below 2 x 2 kN.
  EXPECT_FALSE(oscillate(w, 5.0, [](double t, int) { return 1800.0 * std::sin(2 * std::numbers::pi * 111.0 * t); }).tripped);
  // 5 kN at 8 Hz: reversals 62 ms apart, more than 1 / (2 x 20 Hz).
  EXPECT_FALSE(oscillate(w, 5.0, [](double t, int) { return 5000.0 * std::sin(2 * std::numbers::pi * 8.0 * t); }).tripped);
  // Bursts of 6 reversals of a 100 Hz cycle, 0.1 s apart: never 8 in a row.
  EXPECT_FALSE(oscillate(w, 5.0, [](double t, int) {
                 return std::fmod(t, 0.1) < 0.03 ? 5000.0 * std::sin(2 * std::numbers::pi * 100.0 * t) : 0.0;
               }).tripped);
}

TEST(OscillationMonitor, ASlowOscillationTakesFourPeriods) {
  // At 250 Hz with three cycles of delay the slowest counted is 6.25 Hz; a
  // 10 Hz cycle trips after 8 reversals (0.34 s), not after 0.2 s.
  const WatchdogConfig w = defaults(250.0, 3);
  ASSERT_DOUBLE_EQ(w.oscillation_min_hz, 6.25);
  const Outcome r = oscillate(
      w, 3.0, [](double t, int) { return 6000.0 * std::sin(2 * std::numbers::pi * 10.0 * t); }, 250.0);
  ASSERT_TRUE(r.tripped);
  EXPECT_GE(r.at, 0.3);
  EXPECT_LE(r.at, 0.45);
}

TEST(OscillationMonitor, ResetStartsOver) {
  const WatchdogConfig w = defaults();
  OscillationMonitor m(w.oscillation_force, w.oscillation_min_hz, w.oscillation_time);
  const auto at = [](std::int64_t k) {
    LegVec f = LegVec::Constant(5000.0 * std::sin(2 * std::numbers::pi * 100.0 * static_cast<double>(k) * 1e-3));
    return f;
  };
  std::int64_t k = 0;
  for (; k < 150; ++k) ASSERT_FALSE(m.update(at(k), k * kPeriodNs));  // 0.15 s: not yet
  m.reset();
  for (; k < 300; ++k) ASSERT_FALSE(m.update(at(k), k * kPeriodNs)) << k;  // 0.15 s after the reset: not yet
  bool tripped = false;
  for (; k < 450 && !tripped; ++k) tripped = static_cast<bool>(m.update(at(k), k * kPeriodNs));
  EXPECT_TRUE(tripped);
}

TEST(FollowingErrorMonitor, TripsAfterTheFollowingTimeAndNotBefore) {
  const WatchdogConfig w = defaults();  // 20 mm, 0.1 s
  FollowingErrorMonitor m(w.following_error, w.following_time);
  LegVec dq = LegVec::Constant(0.0005);
  dq[2] = -0.021;  // leg 3 behind by 21 mm from k = 0 on
  std::int64_t k = 0;
  for (; k <= 100; ++k) ASSERT_FALSE(m.update(dq, k * kPeriodNs)) << k;  // exactly 0.1 s: not longer yet
  const MonitorTrip trip = m.update(dq, k * kPeriodNs);
  ASSERT_TRUE(trip);
  EXPECT_EQ(trip.fault, Fault::kFollowingError);
  EXPECT_EQ(trip.leg, 2);
  EXPECT_EQ(trip.code, 21000u);  // µm
}

TEST(FollowingErrorMonitor, ADipBelowTheThresholdOrAResetStartsTheTimeAgain) {
  const WatchdogConfig w = defaults();
  FollowingErrorMonitor m(w.following_error, w.following_time);
  LegVec big = LegVec::Zero();
  big[5] = 0.03;
  std::int64_t k = 0;
  for (; k < 90; ++k) ASSERT_FALSE(m.update(big, k * kPeriodNs));
  ASSERT_FALSE(m.update(LegVec::Constant(0.019), k++ * kPeriodNs));  // 19 mm: within 20 mm
  for (int j = 0; j < 90; ++j, ++k) ASSERT_FALSE(m.update(big, k * kPeriodNs));
  m.reset();
  for (int j = 0; j <= 100; ++j, ++k) ASSERT_FALSE(m.update(big, k * kPeriodNs));
  const MonitorTrip trip = m.update(big, k * kPeriodNs);
  ASSERT_TRUE(trip);
  EXPECT_EQ(trip.leg, 5);
}

TEST(FollowingErrorMonitor, TheWorstLegIsNamedWhenSeveralTripTogether) {
  FollowingErrorMonitor m(0.01, 0.05);
  LegVec dq = LegVec::Zero();
  dq[0] = 0.02;
  dq[3] = -0.03;
  MonitorTrip trip;
  for (std::int64_t k = 0; k < 100 && !trip; ++k) trip = m.update(dq, k * kPeriodNs);
  ASSERT_TRUE(trip);
  EXPECT_EQ(trip.leg, 3);
  EXPECT_EQ(trip.code, 30000u);
}

TEST(Monitors, OnlyWhileDrivingAndEitherFault) {
  const WatchdogConfig w = defaults();
  Monitors m(w);
  LegVec dq = LegVec::Zero();
  dq[1] = 0.05;
  const LegVec f = LegVec::Constant(4000.0);
  std::int64_t k = 0;
  // Not driving (parked, holding, waiting for the drives): nothing counts.
  for (; k < 1000; ++k) ASSERT_FALSE(m.update(false, dq, f, k * kPeriodNs));
  // Driving: the following error trips after following_time.
  MonitorTrip trip;
  const std::int64_t from = k;
  for (; k < 2000 && !trip; ++k) trip = m.update(true, dq, f, k * kPeriodNs);
  ASSERT_TRUE(trip);
  EXPECT_EQ(trip.fault, Fault::kFollowingError);
  EXPECT_EQ(trip.leg, 1);
  EXPECT_NEAR(static_cast<double>(k - from) * 1e-3, w.following_time, 0.0025);
  // A cycle that does not drive resets it.
  ASSERT_FALSE(m.update(false, dq, f, k++ * kPeriodNs));
  ASSERT_FALSE(m.update(true, dq, f, k++ * kPeriodNs));
  // The oscillation on its own.
  Monitors o(w);
  trip = {};
  for (k = 0; k < 1000 && !trip; ++k) {
    const LegVec osc = LegVec::Constant(6000.0 * std::sin(2 * std::numbers::pi * 111.0 * static_cast<double>(k) * 1e-3));
    trip = o.update(true, LegVec::Zero(), osc, k * kPeriodNs);
  }
  ASSERT_TRUE(trip);
  EXPECT_EQ(trip.fault, Fault::kOscillation);
}

}  // namespace
}  // namespace stewart::runtime
