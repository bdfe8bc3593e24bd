// The velocity observer (stewart/estimation/velocity_observer.hpp) against
// the true velocity of known motions: bias on a quantised ramp, the lag under
// constant acceleration, gain and phase of sinusoids against its transfer
// function, white-noise RMS against the formula and against the slope of the
// parabola through three samples (what the CAN master used before), and the
// edges: a time-stamp gap, h <= 0, non-finite samples. Each test prints the
// figures it asserts ("observer: ..." lines).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "stewart/estimation/velocity_observer.hpp"

namespace stewart::estimation {
namespace {

constexpr double kT = 1e-3;                      // 1 kHz
constexpr std::int64_t kTns = 1'000'000;
// The figures below are for 125 Hz (an eighth of the rate; the default is a quarter).
constexpr double kBw = 125.0;
constexpr double kQuantum = 1.0 / 13107200.0;    // the reference platform's encoder step [m]
constexpr double kPi = std::numbers::pi;

double quantise(double q) { return std::round(q / kQuantum) * kQuantum; }

// The old estimate (drivers/drives before the observer): the slope at the
// newest sample of the parabola through the last three.
struct Parabola {
  double q1 = 0, q2 = 0;  // previous, the one before
  std::int64_t t1 = 0, t2 = 0;
  int n = 0;
  double update(double q, std::int64_t t) {
    double v = 0.0;
    if (n >= 1) {
      const double h1 = static_cast<double>(t - t1) * 1e-9;
      const double d1 = (q - q1) / h1;
      v = d1;
      if (n >= 2) {
        const double h2 = static_cast<double>(t1 - t2) * 1e-9;
        const double d2 = (q1 - q2) / h2;
        v = d1 + (d1 - d2) * h1 / (h1 + h2);
      }
    }
    q2 = q1;
    t2 = t1;
    q1 = q;
    t1 = t;
    ++n;
    return v;
  }
};

TEST(ObserverDesign, DefaultIsAQuarterOfTheRateAndADoublePole) {
  const ObserverGains g = design_observer(kT, 0.0);
  EXPECT_DOUBLE_EQ(g.bandwidth_hz, 250.0);
  EXPECT_DOUBLE_EQ(default_bandwidth_hz(2e-3), 125.0);
  EXPECT_NEAR(g.r, std::exp(-2.0 * kPi * 0.25), 1e-15);
  EXPECT_NEAR(g.alpha, 1.0 - g.r * g.r, 1e-15);
  EXPECT_NEAR(g.beta, (1.0 - g.r) * (1.0 - g.r), 1e-15);
  // The characteristic polynomial z^2 - (2 - alpha - beta) z + (1 - alpha) is (z - r)^2.
  EXPECT_NEAR(2.0 - g.alpha - g.beta, 2.0 * g.r, 1e-15);
  EXPECT_NEAR(1.0 - g.alpha, g.r * g.r, 1e-15);
  EXPECT_DOUBLE_EQ(design_observer(kT, 40.0).bandwidth_hz, 40.0);
  // Nonsense in, a defined filter out.
  EXPECT_DOUBLE_EQ(design_observer(-1.0, std::numeric_limits<double>::quiet_NaN()).bandwidth_hz, 250.0);
}

TEST(ObserverDesign, WhiteNoiseGainFormulaIsTheSumOfTheSquaredImpulseResponse) {
  // The impulse response of the recurrence itself (h = T), squared and summed:
  // an independent check of sqrt(2 beta^2 / (alpha (4 - 2 alpha - beta))).
  for (const double f : {10.0, 50.0, 125.0, 250.0, 400.0}) {
    VelocityObserver obs(kT, f);
    obs.reset(0.0, 0);
    double sum = 0.0;
    for (int k = 1; k < 20000; ++k) {
      const double v = obs.update(k == 1 ? 1.0 : 0.0, k * kTns) * kT;
      sum += v * v;
    }
    const double formula = white_noise_gain(obs.gains());
    std::printf("observer: f_o %.0f Hz: alpha %.6f beta %.6f, noise gain sigma_v T/sigma formula %.6f, impulse response %.6f\n", f,
                obs.gains().alpha, obs.gains().beta, formula, std::sqrt(sum));
    EXPECT_NEAR(std::sqrt(sum), formula, 1e-9 * formula) << f;
  }
  EXPECT_NEAR(white_noise_gain(design_observer(kT, kBw)), 0.32305, 1e-5);
}

TEST(VelocityObserver, QuantisedRampHasNoBiasAfterSettling) {
  // 0.1234 m/s from 3.2 m, quantised to the encoder step.
  const double v = 0.1234;
  VelocityObserver obs(kT, kBw);
  double sum = 0.0, max_err = 0.0, sum2 = 0.0;
  int n = 0;
  const int settle = 50;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * kT;
    const double est = obs.update(quantise(3.2 + v * t), k * kTns);
    if (k < settle) continue;
    const double err = est - v;
    sum += err;
    sum2 += err * err;
    max_err = std::max(max_err, std::abs(err));
    ++n;
  }
  const double bias = sum / n, rms = std::sqrt(sum2 / n);
  // Quantisation as white noise of quantum/sqrt(12) would give this RMS.
  const double white = white_noise_gain(obs.gains()) * kQuantum / std::sqrt(12.0) / kT;
  std::printf("observer: quantised ramp 0.1234 m/s: bias %.3e m/s, RMS %.3e m/s (white-quantisation estimate %.3e), max %.3e m/s\n",
              bias, rms, white, max_err);
  EXPECT_LT(std::abs(bias), 1e-7);  // 1e-6 of the velocity
  EXPECT_LT(rms, 2.0 * white);
  EXPECT_LT(max_err, 5e-5);  // < 0.7 encoder steps per cycle
}

TEST(VelocityObserver, ConstantAccelerationLagsByTheAnalyticValue) {
  const double a = 2.5;  // [m/s^2]
  for (const double f : {0.0, 50.0, 250.0}) {
    VelocityObserver obs(kT, f);
    Parabola par;
    double err = 0.0, par_err = 0.0;
    for (int k = 0; k < 400; ++k) {
      const double t = k * kT;
      const double q = 3.0 + 0.5 * a * t * t;
      err = obs.update(q, k * kTns) - a * t;
      par_err = par.update(q, k * kTns) - a * t;
    }
    const double lag = acceleration_lag(obs.gains());
    std::printf("observer: f_o %.0f Hz: constant acceleration %.1f m/s^2: error %.6e m/s, analytic -a T (alpha/beta - 1/2) = %.6e "
                "(lag %.4f ms); parabola %.1e\n",
                obs.gains().bandwidth_hz, a, err, -a * lag, lag * 1e3, par_err);
    EXPECT_NEAR(err, -a * lag, 1e-9);
    EXPECT_NEAR(par_err, 0.0, 1e-9) << "the parabola is exact for a parabola";
  }
  // At 125 Hz: (1 + 3r) / (2 (1 - r)) periods.
  const ObserverGains g = design_observer(kT, 125.0);
  EXPECT_NEAR(acceleration_lag(g) / kT, (1.0 + 3.0 * g.r) / (2.0 * (1.0 - g.r)), 1e-12);
  EXPECT_NEAR(acceleration_lag(g), 2.176e-3, 1e-6);
}

// Gain and phase of v^ against the true velocity A w cos(w t), from a least-
// squares fit over whole periods after settling.
std::complex<double> measured_response(VelocityObserver& obs, double f, double amp, bool quantised) {
  const double w = 2.0 * kPi * f;
  const int settle = 500, n = 40000;  // 40 s: a whole number of periods for every f used
  double c = 0.0, s = 0.0;
  for (int k = 0; k < settle + n; ++k) {
    const double t = k * kT;
    double q = 3.0 + amp * std::sin(w * t);
    if (quantised) q = quantise(q);
    const double v = obs.update(q, k * kTns);
    if (k < settle) continue;
    c += v * std::cos(w * t);
    s += v * std::sin(w * t);
  }
  // v = A w (G cos(w t + phi)) = A w Re(G e^{j phi} e^{j w t}).
  const std::complex<double> fit(2.0 * c / n, -2.0 * s / n);
  return fit / (amp * w);
}

TEST(VelocityObserver, SinusoidsFollowTheTransferFunction) {
  const ObserverGains g = design_observer(kT, kBw);
  for (const double f : {5.0, 25.0, 50.0, 100.0, 111.0, 125.0, 200.0, 250.0}) {
    VelocityObserver obs(g);
    const std::complex<double> m = measured_response(obs, f, 1e-3, false);
    VelocityObserver obs_q(g);
    const std::complex<double> mq = measured_response(obs_q, f, 1e-3, true);
    const std::complex<double> h = velocity_response(g, f) / std::complex<double>(0.0, 2.0 * kPi * f);
    const double deg = 180.0 / kPi;
    std::printf("observer: %5.0f Hz: gain %.5f phase %7.2f deg (quantised: %.5f %7.2f); transfer function %.5f %7.2f deg\n", f,
                std::abs(m), std::arg(m) * deg, std::abs(mq), std::arg(mq) * deg, std::abs(h), std::arg(h) * deg);
    EXPECT_NEAR(std::abs(m - h), 0.0, 1e-6) << f;
    EXPECT_NEAR(std::abs(mq - h), 0.0, 2e-3) << f << " (1 mm amplitude, 1/13107200 m steps)";
  }
  // What that means at the frequencies that matter here.
  const auto h111 = velocity_response(g, 111.0) / std::complex<double>(0.0, 2.0 * kPi * 111.0);
  EXPECT_NEAR(std::abs(h111), 0.570, 0.001);
  EXPECT_NEAR(std::arg(h111) * 180.0 / kPi, -68.45, 0.05);
  const auto h10 = velocity_response(g, 10.0) / std::complex<double>(0.0, 2.0 * kPi * 10.0);
  EXPECT_NEAR(std::abs(h10), 1.0, 0.01);
}

TEST(VelocityObserver, WhiteNoiseRmsMatchesTheFormulaAndBeatsTheParabola) {
  const double sigma = 2e-6;  // [m] per sample
  const ObserverGains g = design_observer(kT, kBw);
  VelocityObserver obs(g);
  Parabola par;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double v = 0.05;
  double s_obs = 0.0, s_par = 0.0, b_obs = 0.0;
  int n = 0;
  for (int k = 0; k < 200000; ++k) {
    const double t = k * kT;
    const double q = quantise(3.0 + v * t + sigma * n01(rng));
    const double eo = obs.update(q, k * kTns) - v;
    const double ep = par.update(q, k * kTns) - v;
    if (k < 100) continue;
    s_obs += eo * eo;
    s_par += ep * ep;
    b_obs += eo;
    ++n;
  }
  const double rms_obs = std::sqrt(s_obs / n), rms_par = std::sqrt(s_par / n);
  const double formula = white_noise_gain(g) * sigma / kT;
  const double formula_par = std::sqrt(26.0) / 2.0 * sigma / kT;  // (3 q_k - 4 q_k-1 + q_k-2) / 2T
  std::printf("observer: white noise 2 um: RMS %.4e m/s (formula %.4e, ratio %.4f), bias %.2e m/s; parabola RMS %.4e (formula "
              "%.4e); parabola / observer = %.2f\n",
              rms_obs, formula, rms_obs / formula, b_obs / n, rms_par, formula_par, rms_par / rms_obs);
  EXPECT_NEAR(rms_obs / formula, 1.0, 0.02);
  EXPECT_NEAR(rms_par / formula_par, 1.0, 0.02);
  EXPECT_LT(std::abs(b_obs / n), 1e-5);
  EXPECT_GT(rms_par / rms_obs, 7.5) << "7.89 by the formulas";
}

TEST(VelocityObserver, ShortGapGoesThroughTheRecurrenceLongGapRestarts) {
  const double v = 0.2;
  VelocityObserver obs(kT, kBw);
  std::int64_t t = 0;
  for (int k = 0; k < 100; ++k, t += kTns) obs.update(3.0 + v * static_cast<double>(t) * 1e-9, t);
  ASSERT_NEAR(obs.velocity(), v, 1e-12);
  // Three samples lost (h = 4 T): the prediction over h is exact on a ramp.
  t += 3 * kTns;
  obs.update(3.0 + v * static_cast<double>(t) * 1e-9, t);
  EXPECT_NEAR(obs.velocity(), v, 1e-12);
  EXPECT_EQ(obs.restarts(), 0u);
  // On an accelerating leg the gap costs a bounded transient, then the lag again.
  VelocityObserver acc(kT, kBw);
  const double a = 3.0;
  auto q_of = [&](std::int64_t ts) { const double s = static_cast<double>(ts) * 1e-9; return 3.0 + 0.5 * a * s * s; };
  t = 0;
  for (int k = 0; k < 100; ++k, t += kTns) acc.update(q_of(t), t);
  t += 3 * kTns;
  const double err = acc.update(q_of(t), t) - a * static_cast<double>(t) * 1e-9;
  const double lag_err = -a * acceleration_lag(acc.gains());
  // Analytic: in the steady state before the gap q - q^ = a T^2 (1 - alpha) / beta
  // and v - v^ = a * lag; the innovation after h is their sum over h plus a h^2 / 2,
  // and the true velocity moved on by a h.
  const ObserverGains& ga = acc.gains();
  const double h = 4.0 * kT;
  const double dq = a * kT * kT * (1.0 - ga.alpha) / ga.beta, dv = -lag_err;
  const double expect = -dv + ga.beta / h * (dq + dv * h + 0.5 * a * h * h) - a * h;
  std::printf("observer: a gap of 4 T at %.1f m/s^2: error %.4e m/s after it (analytic %.4e; steady %.4e)\n", a, err, expect,
              lag_err);
  EXPECT_NEAR(err, expect, 1e-9);
  EXPECT_LT(std::abs(err), 2.5 * std::abs(lag_err));
  for (int k = 0; k < 50; ++k) {
    t += kTns;
    acc.update(q_of(t), t);
  }
  EXPECT_NEAR(acc.velocity() - a * static_cast<double>(t) * 1e-9, lag_err, 1e-9);

  // A 1 s gap (a frozen sensor) in which the leg moved 5 mm: restart at the
  // mean velocity over the gap, position at the sample.
  std::int64_t t_obs = obs.stamp_ns() + 1'000'000'000;
  const double q_after = obs.position() + 0.005;
  obs.update(q_after, t_obs);
  EXPECT_EQ(obs.restarts(), 1u);
  EXPECT_DOUBLE_EQ(obs.position(), q_after);
  EXPECT_NEAR(obs.velocity(), 0.005, 1e-9) << "(q - q_previous) / h over the 1 s";
  // It tracks at once from there.
  for (int k = 0; k < 60; ++k) {
    t_obs += kTns;
    obs.update(q_after, t_obs);
  }
  EXPECT_NEAR(obs.velocity(), 0.0, 1e-12);
  EXPECT_EQ(obs.restarts(), 1u);
  // Just over the limit (4 T + 1 ns) restarts, at exactly 4 T it does not (above).
  obs.update(q_after, t_obs + 4 * kTns + 1);
  EXPECT_EQ(obs.restarts(), 2u);
}

TEST(VelocityObserver, SameOrEarlierStampAndNonFiniteSamplesChangeNothing) {
  VelocityObserver obs(kT, kBw);
  for (int k = 0; k < 20; ++k) obs.update(3.0 + 0.01 * k * kT, k * kTns);
  const double v = obs.velocity(), q = obs.position();
  const std::int64_t last = 19 * kTns;
  EXPECT_EQ(obs.update(3.5, last), v) << "h = 0: the same sample again";
  EXPECT_EQ(obs.update(3.5, last - kTns), v) << "h < 0";
  EXPECT_EQ(obs.update(std::numeric_limits<double>::quiet_NaN(), last + kTns), v);
  EXPECT_EQ(obs.update(std::numeric_limits<double>::infinity(), last + kTns), v);
  EXPECT_EQ(obs.position(), q);
  EXPECT_EQ(obs.stamp_ns(), last);
  EXPECT_EQ(obs.restarts(), 0u);
}

TEST(VelocityObserver, FirstSampleAndReset) {
  VelocityObserver obs(kT, kBw);
  EXPECT_FALSE(obs.started());
  EXPECT_EQ(obs.velocity(), 0.0);
  EXPECT_EQ(obs.update(3.1, 5 * kTns), 0.0);
  EXPECT_TRUE(obs.started());
  EXPECT_EQ(obs.position(), 3.1);
  obs.update(3.1001, 6 * kTns);
  EXPECT_NEAR(obs.velocity(), obs.gains().beta * 0.1, 1e-9) << "first step: v = beta / h * e";
  obs.reset();
  EXPECT_FALSE(obs.started());
  EXPECT_EQ(obs.update(2.0, 100 * kTns), 0.0);
  // A given initial velocity: a ramp at that velocity is tracked from the first sample.
  obs.reset(2.0, 0, 0.3);
  for (int k = 1; k < 5; ++k) EXPECT_NEAR(obs.update(2.0 + 0.3 * k * kT, k * kTns), 0.3, 1e-12);
}

TEST(VelocityObserver, JitteredStampsKeepARampExact) {
  // h from the stamps, not the nominal period: a ramp sampled with +-30 %
  // jitter is still tracked exactly (the prediction uses the real h).
  VelocityObserver obs(kT, kBw);
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int64_t> jitter(-300'000, 300'000);
  std::int64_t t = 0;
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    t += kTns + jitter(rng);
    const double v = obs.update(1.0 - 0.4 * static_cast<double>(t) * 1e-9, t);
    if (k > 60) worst = std::max(worst, std::abs(v + 0.4));
  }
  EXPECT_LT(worst, 1e-9);
}

}  // namespace
}  // namespace stewart::estimation
