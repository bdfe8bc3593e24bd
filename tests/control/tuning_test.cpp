// The loop analysis and the derived gains: the analysis explains what the old
// hand-tuned gains did on the plant (stable at 1 kHz with no delay, a limit
// cycle with one cycle of delay at the park pose, unstable at 500 Hz), and
// the derived gains keep the margins asked for over the rates, delays and
// velocity sources of the robustness sweep. That the margins are the plant's
// (not only the linear model's) is checked against the simulated plant in
// tests/runtime/margin_validation_test.cpp.
#include <cmath>

#include <gtest/gtest.h>

#include "stewart/control/loop_analysis.hpp"
#include "stewart/control/tuning.hpp"

namespace stewart::control {
namespace {

const PlatformDescription kRef = reference_platform();

LoopTiming timing(double rate, int delay, bool estimated = false) {
  LoopTiming t;
  t.rate_hz = rate;
  t.delay_cycles = delay;
  t.velocity_estimated = estimated;
  return t;
}

TEST(LoopAnalysis, ExplainsWhatTheOldGainsDidOnThePlant) {
  const LinearLaw at_bound = linear_law(hand_tuned_gains(), 1.3e5);
  // 1 kHz, no delay: the point they were tuned at; stable with margin.
  const Margins d0 = loop_margins(leg_mass_matrix(kRef, kRef.neutral), at_bound, timing(1000.0, 0));
  EXPECT_TRUE(d0.stable);
  EXPECT_GT(d0.gain_margin_db, 6.0);
  // One cycle of delay (CAN): a fraction of a dB at neutral, and unstable at
  // the park pose, where the CAN park descent chattered at 111 Hz.
  const Margins d1 = loop_margins(leg_mass_matrix(kRef, kRef.neutral), at_bound, timing(1000.0, 1));
  EXPECT_TRUE(d1.stable);
  EXPECT_LT(d1.gain_margin_db, 1.0);
  EXPECT_LT(d1.phase_margin_deg, 5.0);
  EXPECT_FALSE(loop_margins(leg_mass_matrix(kRef, kRef.park), at_bound, timing(1000.0, 1)).stable);
  // 500 Hz with one cycle, and 1 kHz with two: the README's limit cycles.
  EXPECT_FALSE(loop_margins(leg_mass_matrix(kRef, kRef.neutral), at_bound, timing(500.0, 1)).stable);
  EXPECT_FALSE(loop_margins(leg_mass_matrix(kRef, kRef.neutral), at_bound, timing(1000.0, 2)).stable);
}

TEST(LoopAnalysis, MarginsShrinkWithDelayAndTheModeMatters) {
  const TuningResult r = tune_proposed(kRef, TuningInputs{});
  double last = 1e9;
  for (int d = 0; d <= 4; ++d) {
    const Margins m = mode_margins(r.mass_lo, 4.0, r.law_max, timing(1000.0, d));
    if (!m.stable) break;
    EXPECT_LT(m.phase_margin_deg, last + 1e-9) << "delay " << d;
    last = m.phase_margin_deg;
  }
  // The same law on a lighter mode has less gain margin (its crossover is higher).
  const Margins light = mode_margins(r.mass_lo, 4.0, r.law_max, timing(1000.0, 1));
  const Margins heavy = mode_margins(3.0 * r.mass_lo, 4.0, r.law_max, timing(1000.0, 1));
  EXPECT_LT(light.gain_margin_db, heavy.gain_margin_db);
}

TEST(LoopAnalysis, TheObserverResponseIsOneAtLowFrequencyAndLagsAboveIt) {
  const LoopTiming t = timing(1000.0, 1, true);
  const auto low = observer_velocity_response(2.0 * M_PI * 0.5, t);
  EXPECT_NEAR(std::abs(low), 1.0, 1e-3);
  EXPECT_NEAR(std::arg(low), 0.0, 0.01);
  const auto at_bw = observer_velocity_response(2.0 * M_PI * t.observer_hz(), t);
  EXPECT_LT(std::arg(at_bw), -0.3);  // tens of degrees behind at its bandwidth
}

struct Installation {
  double rate;
  int delay;
  bool estimated;
};

class DerivedGains : public ::testing::TestWithParam<Installation> {};

// Every rate and delay of the sweep, both velocity sources: the tuner finds
// gains, and the six legs with the full mass matrix (neutral and park, the
// light payload with the most loop gain, the heavy one with the least) keep
// 6 dB of gain margin both ways and 35 degrees of phase margin.
TEST_P(DerivedGains, KeepTheMarginsOnTheSixLegs) {
  const Installation p = GetParam();
  TuningInputs in;
  in.timing = timing(p.rate, p.delay, p.estimated);
  in.force_limit = kRef.actuator.force_limit();
  const TuningResult r = tune_proposed(kRef, in);
  ASSERT_TRUE(r.met) << r.summary;
  EXPECT_GE(r.worst.gain_margin_db, 6.0 - 0.05) << r.summary;
  EXPECT_GE(r.worst.phase_margin_deg, 35.0 - 0.25) << r.summary;
  for (const Pose& pose : {kRef.neutral, kRef.park}) {
    const Margins light = loop_margins(leg_mass_matrix(kRef, pose, in.payload_min), r.law_max, in.timing);
    const Margins heavy = loop_margins(leg_mass_matrix(kRef, pose, in.payload_max), r.law_min, in.timing);
    for (const Margins& m : {light, heavy}) {
      EXPECT_TRUE(m.stable) << r.summary;
      EXPECT_GE(m.gain_margin_db, 6.0 - 0.05) << r.summary;
      EXPECT_GE(m.lower_gain_margin_db, 6.0 - 0.05) << r.summary;
      EXPECT_GE(m.phase_margin_deg, 35.0 - 0.25) << r.summary;
    }
  }
  // The crossover falls with the delay it has to live with.
  EXPECT_GT(r.crossover, 0.0);
  EXPECT_LT(r.crossover * r.delay, 1.2);
}

// 2 kHz with no delay has the least six-leg phase margin to spare (37.5 deg;
// stewart-margins --check over every pose and payload is the stricter check).
INSTANTIATE_TEST_SUITE_P(Sweep, DerivedGains,
                         ::testing::Values(Installation{250, 0, false}, Installation{250, 3, false}, Installation{500, 1, false},
                                           Installation{500, 1, true}, Installation{1000, 0, false}, Installation{1000, 1, false},
                                           Installation{1000, 1, true}, Installation{1000, 3, false}, Installation{2000, 0, false},
                                           Installation{2000, 1, false}, Installation{2000, 3, true}),
                         [](const auto& param_info) {
                           const Installation& p = param_info.param;
                           return std::to_string(static_cast<int>(p.rate)) + "Hz_d" + std::to_string(p.delay) +
                                  (p.estimated ? "_estimated" : "_exact");
                         });

TEST(DerivedGains, AreDeterministicAndFollowTheInstallation) {
  TuningInputs in;
  const TuningResult a = tune_proposed(kRef, in), b = tune_proposed(kRef, in);
  EXPECT_EQ(a.gains.kr_max, b.gains.kr_max);
  EXPECT_EQ(a.gains.lambda, b.gains.lambda);
  // A longer delay, a slower drive, an estimated velocity: each lowers the loop gain.
  TuningInputs slower = in;
  slower.timing.delay_cycles = 3;
  TuningInputs lag = in;
  lag.timing.torque_lag = 2e-3;
  TuningInputs est = in;
  est.timing.velocity_estimated = true;
  for (const TuningInputs* x : {&slower, &lag, &est}) EXPECT_LT(tune_proposed(kRef, *x).law_max.k, a.law_max.k);
  // Velocity noise caps the derivative gain: 2 mm/s at 1 kHz allows
  // 400 N / (2.5 x 2 mm/s) = 8e4 N s/m in all.
  TuningInputs noisy = in;
  noisy.timing.delay_cycles = 0;
  noisy.velocity_noise = 2e-3;
  const TuningResult n = tune_proposed(kRef, noisy);
  EXPECT_LE(n.law_max.k + n.gains.km * n.gains.lambda, 8e4 + 1.0);
  // The default law is this result for the reference platform.
  EXPECT_EQ(proposed_default_gains().kr_max, proposed_default_tuning().gains.kr_max);
}

TEST(DerivedGains, ReportWhenNoGainsReachTheMargins) {
  TuningInputs in;
  in.timing.rate_hz = 100.0;
  in.timing.delay_cycles = 16;
  in.timing.torque_lag = 0.1;
  in.gain_margin_db = 20.0;
  in.phase_margin_deg = 80.0;
  const TuningResult r = tune_proposed(kRef, in);
  EXPECT_FALSE(r.met);
  EXPECT_NE(r.summary.find("NOT the margins"), std::string::npos) << r.summary;
}

}  // namespace
}  // namespace stewart::control
