// The qualification: its sine fit recovers a known gain and phase; the short
// run meets the goals it is held to (issue 15) on the default configuration
// with 300 N of Coulomb friction per leg, the watchdogs armed.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "stewart/qualify/qualify.hpp"

namespace stewart::qualify {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(SineFit, RecoversAKnownGainAndPhaseThroughNoiseOffsetAndDrift) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-6);
  for (const double f : {0.1, 1.0, 17.0}) {
    std::vector<double> t, u, y;
    for (int k = 0; k < 4000; ++k) {
      const double tk = 1.0 + k * 1e-3 * (f < 1 ? 10.0 : 1.0);  // whole cycles: 4 s at 1 Hz, 40 s at 0.1 Hz
      t.push_back(tk);
      u.push_back(2e-3 * std::sin(2 * kPi * f * tk) + 0.3);
      y.push_back(0.7 * 2e-3 * std::sin(2 * kPi * f * tk - 0.4) + 0.31 + 1e-4 * (tk - 1.0) + noise(rng));
    }
    const SineFit r = fit_response(t, u, y, f);
    EXPECT_NEAR(r.gain, 0.7, 2e-3) << f;
    EXPECT_NEAR(r.phase_rad, -0.4, 2e-3) << f;
    EXPECT_NEAR(r.amplitude_u, 2e-3, 1e-9) << f;
    EXPECT_LT(r.residual, 2e-3) << f;
  }
}

const daemon::DaemonConfig& shipped() {
  static const daemon::DaemonConfig c = [] {
    auto r = daemon::load_daemon_config(STEWART_CONFIG_DIR "/stewartd.toml");
    EXPECT_TRUE(r.ok());
    return *r.value;
  }();
  return c;
}

// One short run (about 4 s of CPU), its figures printed and checked.
TEST(Qualify, TheShortRunMeetsTheBandwidthDelayTurnAroundAndRepeatabilityGoals) {
  QualifyOptions opt;
  opt.quick = true;
  const QualifyResult r = qualify(shipped(), opt);
  for (const std::string& f : r.faults) ADD_FAILURE() << "FAULT " << f;
  for (int dof = 0; dof < 6; ++dof) {
    const DofSummary& d = r.dof[static_cast<std::size_t>(dof)];
    std::printf("[ qualify ] %-5s bandwidth %s%.1f Hz, phase at 1 Hz %.2f deg\n", kDofNames[dof], d.bandwidth_above ? "> " : "",
                d.bandwidth_hz, d.phase_1hz_deg);
  }
  EXPECT_GE(r.dof[2].bandwidth_hz, 8.0) << "heave -3 dB bandwidth (from the limiter)";
  // Phase at 1 Hz within 10 deg in every DOF, heave too: its 300 N of
  // Coulomb friction on six legs at once cost 17 deg at 1 mm before the
  // runtime identified the friction online (friction_adaptation, on by
  // default; 3.7 deg measured).
  for (int dof = 0; dof < 6; ++dof) EXPECT_LE(std::abs(r.dof[static_cast<std::size_t>(dof)].phase_1hz_deg), 10.0) << kDofNames[dof];
  // What it fed forward by the end: 90 % of the plant's 300 N (269 N measured).
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(r.friction_fed_n[i], 270.0, 15.0) << "leg " << i + 1;
  for (const BodePoint& p : r.bode) EXPECT_LT(p.fit_residual, 0.15) << p.path << " " << kDofNames[p.dof] << " " << p.freq_hz;
  ASSERT_EQ(r.delay.size(), 6u);  // {velocities, poses only} x {smooth, low, auto}
  for (const DelayResult& d : r.delay)
    std::printf("[ qualify ] %-12s latency %-6s ramp delay %.1f ms (budget %.1f), step to 0.1 mm %.1f ms, jitter %.0f mm/s^2\n",
                d.host.c_str(), d.latency.c_str(), d.ramp_delay_ms, d.budget_ms, d.step_ms, d.jitter_mm_s2);
  EXPECT_EQ(r.delay[1].latency, "low");
  EXPECT_EQ(r.delay[1].host, "stewart");
  EXPECT_LE(r.delay[1].ramp_delay_ms, 25.0) << "a 60 Hz host that sends velocities, [host] latency = \"low\"";
  // The default, "auto": "low" for a host that sends velocities, "smooth"
  // for one that sends poses only.
  EXPECT_EQ(shipped().host.latency, "auto");
  EXPECT_EQ(r.delay[2].latency, "auto");
  EXPECT_LE(r.delay[2].ramp_delay_ms, 25.0) << "a 60 Hz host that sends velocities, the default configuration";
  EXPECT_NEAR(r.delay[2].ramp_delay_ms, r.delay[1].ramp_delay_ms, 1.0);
  EXPECT_EQ(r.delay[5].host, "moog, string");
  EXPECT_NEAR(r.delay[5].ramp_delay_ms, r.delay[3].ramp_delay_ms, 1.0) << "poses only: played as with smooth";
  EXPECT_NEAR(r.delay[0].ramp_delay_ms, r.delay[0].budget_ms, 5.0) << "smooth: the interpolation delay dominates";
  std::printf("[ qualify ] turn-around %.4f g; leg force spread %.1f N of %.0f N; repeatability %.4f mm, %.4f g\n", r.turnaround_g,
              r.leg_force_spread_n, r.leg_force_mean_n, r.repeat_pose_mm, r.repeat_acc_g);
  EXPECT_LE(r.turnaround_g, 0.05);
  EXPECT_LE(r.repeat_acc_g, 0.05);
  EXPECT_GT(r.repeat_pose_mm, 0.0) << "the runs are seeded apart: some difference";
  EXPECT_LT(r.leg_force_spread_n, 0.01 * std::abs(r.leg_force_mean_n)) << "pure heave on a symmetric platform";
  // The friction the turn-around run identifies is the plant's: 300 N of
  // Coulomb friction per leg (no viscous part), whatever the controller did.
  ASSERT_TRUE(r.friction_identified);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(r.friction_n[i], 300.0, 30.0) << "leg " << i + 1;
}

// [controller] friction_compensation = the plant's 300 N, fixed (no online
// identification): every DOF within 10 deg at 1 Hz, heave too (2.5 deg
// measured; 17 without).
TEST(Qualify, WithTheLegsFrictionFedForwardEveryDofMeetsThePhaseGoal) {
  daemon::DaemonConfig c = shipped();
  c.controller.friction_compensation = 300.0;
  c.controller.friction_adaptation = 0.0;
  QualifyOptions opt;
  opt.quick = true;
  const QualifyResult r = qualify(c, opt);
  for (const std::string& f : r.faults) ADD_FAILURE() << "FAULT " << f;
  for (int dof = 0; dof < 6; ++dof) {
    const DofSummary& d = r.dof[static_cast<std::size_t>(dof)];
    std::printf("[ qualify ] friction fed forward: %-5s bandwidth %s%.1f Hz, phase at 1 Hz %.2f deg\n", kDofNames[dof],
                d.bandwidth_above ? "> " : "", d.bandwidth_hz, d.phase_1hz_deg);
    EXPECT_LE(std::abs(d.phase_1hz_deg), 10.0) << kDofNames[dof];
    EXPECT_GE(d.bandwidth_hz, 8.0) << kDofNames[dof];
  }
  EXPECT_LE(std::abs(r.dof[2].phase_1hz_deg), 5.0) << "heave";
  EXPECT_LE(r.turnaround_g, 0.05);
  // Fed forward or not, the identification sees the plant's friction.
  ASSERT_TRUE(r.friction_identified);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(r.friction_n[i], 300.0, 30.0) << "leg " << i + 1;
}

// The online identification on a plant without friction: it finds none and
// feeds none forward, so the response is the law's alone (0.4 deg at most
// at 1 Hz, as with friction_adaptation = 0).
TEST(Qualify, OnAPlantWithoutFrictionTheIdentificationFeedsNothingForward) {
  QualifyOptions opt;
  opt.quick = true;
  opt.friction_n = 0.0;
  const QualifyResult r = qualify(shipped(), opt);
  for (const std::string& f : r.faults) ADD_FAILURE() << "FAULT " << f;
  for (std::size_t i = 0; i < 6; ++i) EXPECT_LT(r.friction_fed_n[i], 15.0) << "leg " << i + 1;
  for (int dof = 0; dof < 6; ++dof) EXPECT_LE(std::abs(r.dof[static_cast<std::size_t>(dof)].phase_1hz_deg), 1.0) << kDofNames[dof];
}

// A heave sine of the given amplitude [m] for 2 s.
class Heave final : public HostSignal {
 public:
  explicit Heave(double amplitude) : a_(amplitude) {}
  double duration() const override { return 2.0; }
  void at(double t, Vec6& offset, Vec6& rate) const override {
    offset = Vec6::Zero();
    rate = Vec6::Zero();
    offset(2) = a_ * std::sin(2.0 * std::numbers::pi * t);
    rate(2) = 2.0 * std::numbers::pi * a_ * std::cos(2.0 * std::numbers::pi * t);
  }

 private:
  double a_;
};

// What the CAN backend relies on: a signal beyond the offset limit is
// refused before a backend is even made (so no drive is booted or enabled),
// and one within it runs.
TEST(Qualify, ASignalBeyondTheOffsetLimitIsRefusedBeforeAnythingIsMade) {
  int made = 0;
  const BenchBackendFactory never = [&made](const daemon::DaemonConfig&, std::string& error) -> std::unique_ptr<BenchBackend> {
    ++made;
    error = "not in this test";
    return nullptr;
  };
  const BenchResult big = run_host_session(shipped(), Heave(0.05), {}, &never);
  EXPECT_EQ(made, 0);
  EXPECT_EQ(big.fault.rfind("refused before enabling: the signal's offset in Z reaches 0.03", 0), 0u) << big.fault;
  EXPECT_NE(big.fault.find(", beyond 0.03"), std::string::npos) << big.fault;
  EXPECT_TRUE(big.samples.empty());
  EXPECT_FALSE(big.engaged);
  // Within the limit: the factory is asked (and its failure reported).
  const BenchResult small = run_host_session(shipped(), Heave(0.01), {}, &never);
  EXPECT_EQ(made, 1);
  EXPECT_EQ(small.fault, "backend: not in this test");
  // A tighter limit refuses that one too; the sim backend runs it.
  OffsetLimit tight;
  tight.translation_m = 0.005;
  EXPECT_NE(run_host_session(shipped(), Heave(0.01), {}, nullptr, tight).fault.find("beyond 0.005"), std::string::npos);
  const BenchResult sim = run_host_session(shipped(), Heave(0.01));
  EXPECT_TRUE(sim.fault.empty()) << sim.fault;
  EXPECT_TRUE(sim.engaged && sim.parked);
}

}  // namespace
}  // namespace stewart::qualify
