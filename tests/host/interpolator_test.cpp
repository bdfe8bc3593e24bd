// Setpoint interpolation on simulated time (no clock): the fixed delay,
// linear and Hermite segments, jitter immunity, extrapolation then hold,
// the timeout, and a new stream.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "stewart/host/interpolator.hpp"

namespace stewart::host {
namespace {

constexpr std::int64_t kMs = 1'000'000;

Setpoint sp(std::int64_t host_ns, std::int64_t arrival_ns, double x, double v = std::numeric_limits<double>::quiet_NaN()) {
  Setpoint s;
  s.host_time_ns = host_ns;
  s.arrival_ns = arrival_ns;
  s.has_pose = true;
  s.pose = {x, 0, 2.4, 0, 0, 0};
  if (!std::isnan(v)) {
    s.has_velocity = true;
    s.velocity = {v, 0, 0, 0, 0, 0};
  }
  return s;
}

InterpolatorOptions opts() {
  InterpolatorOptions o;
  o.delay_ns = 40 * kMs;
  o.max_extrapolation_ns = 50 * kMs;
  o.timeout_ns = 100 * kMs;
  return o;
}

TEST(Interpolator, NothingBeforeTheFirstSetpoint) {
  Interpolator in(opts());
  trajectory::PoseSample s;
  EXPECT_FALSE(in.sample(0, s));
}

TEST(Interpolator, LinearBetweenSetpointsAFixedDelayBehind) {
  Interpolator in(opts());
  // Host at 50 Hz (20 ms), x = t; arrivals 5 ms after the host time (offset 5 ms + 1 s).
  const std::int64_t base = 1000 * kMs;
  for (int k = 0; k <= 10; ++k) in.push(sp(k * 20 * kMs, base + k * 20 * kMs + 5 * kMs, 0.02 * k));
  trajectory::PoseSample s;
  // Local time base + 5 ms + 40 ms delay + 110 ms -> host time 110 ms -> x = 0.11.
  ASSERT_TRUE(in.sample(base + 5 * kMs + 40 * kMs + 110 * kMs, s));
  EXPECT_NEAR(s.pose.position.x(), 0.11, 1e-12);
  EXPECT_NEAR(s.rate(0), 1.0, 1e-9);
}

TEST(Interpolator, HermiteWithVelocitiesIsExactForACubic) {
  Interpolator in(opts());
  auto x = [](double t) { return t * t * t - t; };
  auto v = [](double t) { return 3 * t * t - 1; };
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.02 * k;
    in.push(sp(k * 20 * kMs, k * 20 * kMs, x(t), v(t)));
  }
  trajectory::PoseSample s;
  const double t = 0.2345;
  ASSERT_TRUE(in.sample(static_cast<std::int64_t>(t * 1e9) + 40 * kMs, s));
  EXPECT_NEAR(s.pose.position.x(), x(t), 1e-9);
  EXPECT_NEAR(s.rate(0), v(t), 1e-6);
  EXPECT_NEAR(s.acc(0), 6 * t, 1e-4);
}

TEST(Interpolator, NetworkJitterDoesNotBecomePoseJitter) {
  Interpolator in(opts());
  // Arrivals jitter by up to 8 ms; host times are regular; x = t.
  const std::int64_t jitter[] = {0, 8, 3, 6, 1, 7, 2, 5, 0, 4};
  trajectory::PoseSample s;
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    in.push(sp(k * 10 * kMs, k * 10 * kMs + jitter[k % 10] * kMs, 0.01 * k));
    if (k < 10) continue;
    const std::int64_t now = k * 10 * kMs + 9 * kMs;
    ASSERT_TRUE(in.sample(now, s));
    // Playback = now - fastest offset (0) - delay.
    worst = std::max(worst, std::abs(s.pose.position.x() - static_cast<double>(now - 40 * kMs) * 1e-9));
  }
  EXPECT_LT(worst, 1e-3);  // the slow rise of the offset estimate only
}

TEST(Interpolator, ExtrapolatesForALimitedTimeThenHoldsThenNothing) {
  Interpolator in(opts());
  for (int k = 0; k <= 5; ++k) in.push(sp(k * 10 * kMs, k * 10 * kMs, 0.01 * k, 1.0));
  trajectory::PoseSample s;
  // Newest at host 50 ms; playback reaches it at local 90 ms.
  ASSERT_TRUE(in.sample(110 * kMs, s));  // 20 ms past the newest: extrapolated, slowing down over 50 ms
  EXPECT_NEAR(s.pose.position.x(), 0.05 + (0.02 - 0.02 * 0.02 / 0.1), 1e-12);
  EXPECT_NEAR(s.rate(0), 1.0 - 0.02 / 0.05, 1e-12);
  EXPECT_NEAR(s.acc(0), -1.0 / 0.05, 1e-9);
  ASSERT_TRUE(in.sample(149 * kMs, s));  // 59 ms past: at rest, half the limit past the newest pose
  EXPECT_NEAR(s.pose.position.x(), 0.05 + 0.025, 1e-12);
  EXPECT_EQ(s.rate(0), 0.0);
  EXPECT_GT(in.held(), 0u);
  EXPECT_FALSE(in.sample(151 * kMs, s));  // newest older than the 100 ms timeout
  EXPECT_FALSE(in.streaming(151 * kMs));
}

TEST(Interpolator, ExtrapolationWithoutVelocityUsesTheLastSlope) {
  Interpolator in(opts());
  for (int k = 0; k <= 5; ++k) in.push(sp(k * 10 * kMs, k * 10 * kMs, 0.02 * k));
  trajectory::PoseSample s;
  ASSERT_TRUE(in.sample(100 * kMs, s));  // host 60 ms, newest 50 ms, slope 2 m/s
  EXPECT_NEAR(s.pose.position.x(), 0.10 + 2.0 * (0.01 - 0.01 * 0.01 / 0.1), 1e-9);
}

TEST(Interpolator, StartOfAStreamHoldsTheFirstSetpoint) {
  Interpolator in(opts());
  in.push(sp(0, 0, 0.3));
  trajectory::PoseSample s;
  ASSERT_TRUE(in.sample(10 * kMs, s));
  EXPECT_EQ(s.pose.position.x(), 0.3);
  EXPECT_EQ(s.rate(0), 0.0);
}

TEST(Interpolator, NewStreamStartsAfresh) {
  Interpolator in(opts());
  for (int k = 0; k <= 5; ++k) in.push(sp(k * 10 * kMs, k * 10 * kMs, 0.0));
  Setpoint s2 = sp(5 * kMs, 10'000 * kMs, 0.2);  // another host clock
  s2.new_stream = true;
  in.push(s2);
  EXPECT_EQ(in.size(), 1u);
  trajectory::PoseSample s;
  ASSERT_TRUE(in.sample(10'050 * kMs, s));
  EXPECT_EQ(s.pose.position.x(), 0.2);
}

TEST(Interpolator, ManySetpointsInsideTheDelayAreKept) {
  Interpolator in(opts());
  // 1 kHz host: 40 ms of delay is 40 setpoints, all needed.
  for (int k = 0; k <= 1000; ++k) in.push(sp(k * kMs, k * kMs, 0.001 * k));
  trajectory::PoseSample s;
  ASSERT_TRUE(in.sample(1000 * kMs + 500'000, s));
  EXPECT_NEAR(s.pose.position.x(), 0.9605, 1e-9);
  EXPECT_LE(in.size(), 42u);
}

}  // namespace
}  // namespace stewart::host

namespace stewart::host {
namespace {

// [host] latency = "low": no delay; between setpoints the newest is
// extrapolated with its velocity at full speed (exact on a ramp) for 1.5
// host periods, and only then decays to rest as in the default mode.
TEST(Interpolator, LowLatencyPlaysTheNewestExtrapolatedAtFullVelocityForOneAndAHalfPeriods) {
  InterpolatorOptions o = opts();
  o.low_latency = true;
  o.delay_ns = 0;
  Interpolator in(o);
  const std::int64_t period = 16'666'667;  // 60 Hz
  const double v = 0.05;                   // [m/s] a ramp
  trajectory::PoseSample s;
  for (int k = 0; k < 10; ++k) {
    const std::int64_t t = k * period;
    in.push(sp(t, t + 2 * kMs, v * static_cast<double>(t) * 1e-9, v));  // 2 ms in transit
    if (k == 0) continue;  // one setpoint: no period known yet (the default decay)
    for (const std::int64_t after : {std::int64_t{0}, 5 * kMs, 14 * kMs}) {
      ASSERT_TRUE(in.sample(t + 2 * kMs + after, s));
      EXPECT_NEAR(s.pose.position.x(), v * static_cast<double>(t + after) * 1e-9, 1e-12) << k << " +" << after / kMs << " ms";
      EXPECT_NEAR(s.rate(0), v, 1e-12);
    }
  }
  // The host stops: full speed up to 1.5 periods past the newest, then the decay.
  const std::int64_t newest = 9 * period, arrival = newest + 2 * kMs;
  ASSERT_TRUE(in.sample(arrival + 24 * kMs, s));
  EXPECT_NEAR(s.rate(0), v, 1e-12) << "within 1.5 periods (25 ms)";
  ASSERT_TRUE(in.sample(arrival + 50 * kMs, s));
  EXPECT_GT(s.rate(0), 0.0);
  EXPECT_LT(s.rate(0), v) << "decaying";
  ASSERT_TRUE(in.sample(arrival + 90 * kMs, s));
  EXPECT_EQ(s.rate(0), 0.0) << "at rest, held";
}

// [host] latency = "auto": a stream whose first setpoint carries a velocity
// is played at the newest (as "low"); one of poses only interpolation_delay
// behind (as "smooth"); decided again at a new stream.
TEST(Interpolator, AutoLatencyPlaysAStreamWithVelocitiesAtTheNewestAndOneOfPosesBehind) {
  InterpolatorOptions o = opts();
  o.auto_latency = true;
  Interpolator in(o);
  const std::int64_t period = 16'666'667;  // 60 Hz
  const double v = 0.05;                   // [m/s] a ramp
  trajectory::PoseSample s;
  const auto stream = [&](bool velocity, std::int64_t t0) {
    for (int k = 0; k < 10; ++k) {
      const std::int64_t t = t0 + k * period;
      Setpoint p = sp(t, t + 2 * kMs, v * static_cast<double>(k * period) * 1e-9, velocity ? v : std::nan(""));
      p.new_stream = k == 0;
      in.push(p);
    }
    const std::int64_t newest = t0 + 9 * period;
    EXPECT_TRUE(in.sample(newest + 2 * kMs, s));
    return s.pose.position.x();
  };
  const double newest_x = v * static_cast<double>(9 * period) * 1e-9;
  EXPECT_NEAR(stream(true, 0), newest_x, 1e-12) << "velocities: at the newest";
  EXPECT_TRUE(in.low_latency());
  EXPECT_NEAR(stream(false, 1'000'000'000), newest_x - v * 0.040, 1e-9) << "poses only: 40 ms behind";
  EXPECT_FALSE(in.low_latency());
  EXPECT_NEAR(stream(true, 2'000'000'000), newest_x, 1e-12) << "a new stream with velocities again";
}

}  // namespace
}  // namespace stewart::host
