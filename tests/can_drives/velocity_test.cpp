// The master's velocity from positions (velocity_pdo = false): each drive's
// TPDO1 positions, stamped with their SYNCs, go through the velocity observer
// (stewart/estimation/velocity_observer.hpp). Checked against known motions
// of a drive: a ramp (no bias), a constant acceleration (the observer's lag),
// a sinusoid (gain and phase of its transfer function, at the default and at
// a configured bandwidth), and lost TPDOs.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <numbers>

#include "rig.hpp"
#include "stewart/estimation/velocity_observer.hpp"

namespace stewart::test {
namespace {

constexpr double kCpm = 13107200.0;  // counts per metre (the rig's default scaling)
constexpr double kT = 1e-3;

drives::MasterOptions options(double bandwidth_hz) {
  drives::MasterOptions o = Rig::default_options();
  o.velocity_bandwidth_hz = bandwidth_hz;
  return o;
}

// Runs `cycles` cycles with leg 1's drive at counts(t) [m from its zero],
// t = the time of the SYNC it answers; calls seen(velocity, t_sample) for
// every reading after the first.
void run(Rig& rig, int cycles, const std::function<double(double)>& metres,
         const std::function<void(double v, double t)>& seen) {
  for (int k = 0; k < cycles; ++k) {
    const double t = static_cast<double>(rig.clock.now) * 1e-9;  // this cycle's SYNC
    rig.set_counts(0, static_cast<std::int32_t>(std::lround(metres(t) * kCpm)));
    rig.cycle();
    if (k > 0) seen(rig.fb.leg[0].velocity, static_cast<double>(rig.fb.leg[0].stamp_ns) * 1e-9);
  }
}

struct Velocity : ::testing::Test {
  explicit Velocity(double bandwidth_hz = 0.0) : rig(1, options(bandwidth_hz)) {
    const hal::Result r = rig.act->boot();
    EXPECT_TRUE(r.ok) << r.message;
  }
  Rig rig;
};

TEST_F(Velocity, RampHasNoBiasAfterSettling) {
  const double v = -0.137;  // [m/s], quantised to the encoder count
  double sum = 0.0, worst = 0.0;
  int n = 0, k = 0;
  run(rig, 1000, [&](double t) { return 0.4 + v * t; },
      [&](double est, double) {
        if (++k < 60) return;
        sum += est - v;
        worst = std::max(worst, std::abs(est - v));
        ++n;
      });
  std::printf("can master: ramp %.3f m/s from positions: bias %.2e m/s, max error %.2e m/s\n", v, sum / n, worst);
  EXPECT_LT(std::abs(sum / n), 1e-6);
  EXPECT_LT(worst, 5e-5);  // the quantisation (7.6e-8 m per count, 1 ms)
}

TEST_F(Velocity, ConstantAccelerationLagsByTheObserversLag) {
  const double a = 4.0;
  const double lag = estimation::acceleration_lag(estimation::design_observer(kT, 0.0));
  double err = 0.0, t0 = 0.0;
  bool first = true;
  run(rig, 300, [&](double t) {
        if (first) t0 = t, first = false;
        return 0.4 + 0.5 * a * (t - t0) * (t - t0);
      },
      [&](double est, double t) { err = est - a * (t - t0); });
  std::printf("can master: constant acceleration %.1f m/s^2: error %.4e m/s, -a * lag %.4e m/s (lag %.3f ms)\n", a, err, -a * lag,
              lag * 1e3);
  EXPECT_NEAR(err, -a * lag, 5e-5);
}

// Gain and phase of the velocity against the true one for 5 mm at f.
std::complex<double> measure(Rig& rig, double f) {
  const double w = 2.0 * std::numbers::pi * f, amp = 0.005;
  double c = 0.0, s = 0.0;
  int n = 0, k = 0;
  const int settle = 200, periods_cycles = static_cast<int>(std::lround(40.0 / f / kT));  // 40 whole periods
  run(rig, settle + periods_cycles + 1, [&](double t) { return 0.4 + amp * std::sin(w * t); },
      [&](double v, double t) {
        if (++k <= settle) return;
        c += v * std::cos(w * t);
        s += v * std::sin(w * t);
        ++n;
      });
  return std::complex<double>(2.0 * c / n, -2.0 * s / n) / (amp * w);
}

TEST_F(Velocity, SinusoidFollowsTheTransferFunction) {
  const double f = 20.0;
  const std::complex<double> m = measure(rig, f);
  const auto g = estimation::design_observer(kT, 0.0);
  const std::complex<double> h = estimation::velocity_response(g, f) / std::complex<double>(0.0, 2.0 * std::numbers::pi * f);
  std::printf("can master: %.0f Hz from positions: gain %.4f phase %.2f deg; observer at its default 250 Hz: %.4f %.2f deg\n", f, std::abs(m),
              std::arg(m) * 180.0 / std::numbers::pi, std::abs(h), std::arg(h) * 180.0 / std::numbers::pi);
  EXPECT_NEAR(std::abs(m - h), 0.0, 2e-3);
}

struct Velocity40Hz : Velocity {
  Velocity40Hz() : Velocity(40.0) {}
};

TEST_F(Velocity40Hz, ConfiguredBandwidthReachesTheObserver) {
  const double f = 20.0;
  const std::complex<double> m = measure(rig, f);
  const auto h = [&](double bw) {
    return estimation::velocity_response(estimation::design_observer(kT, bw), f) /
           std::complex<double>(0.0, 2.0 * std::numbers::pi * f);
  };
  std::printf("can master: %.0f Hz with velocity_bandwidth_hz = 40: gain %.4f phase %.2f deg; observer at 40 Hz: %.4f %.2f deg\n", f,
              std::abs(m), std::arg(m) * 180.0 / std::numbers::pi, std::abs(h(40.0)), std::arg(h(40.0)) * 180.0 / std::numbers::pi);
  EXPECT_NEAR(std::abs(m - h(40.0)), 0.0, 2e-3);
  EXPECT_GT(std::abs(m - h(250.0)), 0.1) << "not the default's";
}

TEST_F(Velocity, LostTpdosDoNotDisturbARamp) {
  const double v = 0.25;
  auto q = [&](double t) { return 0.4 + v * t; };
  run(rig, 100, q, [](double, double) {});
  // Two SYNCs unanswered: the next sample comes 3 T after the last one.
  rig.drive(0).go_silent();
  run(rig, 2, q, [](double, double) {});
  rig.drive(0).go_silent(false);
  double worst = 0.0;
  run(rig, 10, q, [&](double est, double) { worst = std::max(worst, std::abs(est - v)); });
  std::printf("can master: ramp with two lost TPDOs: max error %.2e m/s\n", worst);
  EXPECT_LT(worst, 5e-5);
}

}  // namespace
}  // namespace stewart::test
