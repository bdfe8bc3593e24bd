// The gain margin the loop analysis computes is the simulated plant's: with
// the shipped configuration (1 kHz, one cycle of feedback delay, the derived
// gains), the platform engaged and holding neutral, every drive's force is
// scaled by a factor (a drive whose torque scaling is off, `--inject gain`).
// 1 dB below the computed gain margin the loop stays quiet; 1 dB above, it
// oscillates until the oscillation watchdog stops it. The plant is the full
// nonlinear rigid-body model with the drives' force lag, the sensor's
// latency and quantisation, and the force limit; the analysis is linear.
#include <cmath>

#include <gtest/gtest.h>

#include "stewart/control/tuning.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/config_loader.hpp"

#include "fixture.hpp"

namespace stewart::runtime::test {
namespace {

struct Outcome {
  bool scaled = false;    // the factor was applied, in ENGAGED
  std::size_t samples = 0;
  Fault fault = Fault::kNone;
  double step_rms = 0.0;  // cycle-to-cycle force change, RMS over the legs and the last 0.3 s [N]
};

Outcome run_scaled(const daemon::DaemonConfig& cfg, double factor) {
  SimRig rig(cfg, nullptr);  // no reference: ENGAGED holds neutral
  rig.runtime->post(OperatorCommand::kEngage);
  double engaged_at = -1.0, sum = 0.0;
  std::size_t n = 0;
  std::array<double, 6> last{};
  bool scaled = false;
  rig.recorder.hook = [&](const Runtime&, const LogRecord& rec) {
    if (rec.state == State::kEngaged && engaged_at < 0.0) engaged_at = rec.t;
    if (engaged_at < 0.0) return;
    if (!scaled && rec.t > engaged_at + 0.5) {
      for (int i = 0; i < kLegs; ++i) rig.drives->scale_force(i, factor);
      scaled = true;
    }
    if (rec.t > engaged_at + 1.7 && rec.state == State::kEngaged) {
      for (int i = 0; i < kLegs; ++i) {
        const double d = rec.tau[static_cast<std::size_t>(i)] - last[static_cast<std::size_t>(i)];
        sum += d * d;
        ++n;
      }
    }
    last = rec.tau;
  };
  rig.run(static_cast<std::uint64_t>(20.0 * cfg.loop.rate_hz));
  rig.recorder.hook = nullptr;
  Outcome o;
  o.scaled = scaled;
  o.samples = n;
  o.fault = rig.runtime->fault().fault;
  o.step_rms = n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
  return o;
}

TEST(MarginValidation, ThePlantOscillatesJustAboveTheComputedGainMarginAndNotBelow) {
  const auto loaded = daemon::load_daemon_config(STEWARTD_CONFIG);
  ASSERT_TRUE(loaded.ok());
  daemon::DaemonConfig cfg = *loaded.value;
  // Engaging takes ~4 s at the shipped speed; quicker here.
  cfg.motion.engage_velocity = 0.4;
  cfg.motion.engage_acceleration = 2.0;
  const control::TuningInputs in = tuning_inputs(cfg);
  const control::ProposedGains& g = cfg.controller.gains.proposed;
  // At rest the adaptation has barely moved: K = K^r_0 (the switching
  // term's slope k^n / phi is a few hundred N s/m of it).
  const control::Margins m = control::loop_margins(control::leg_mass_matrix(cfg.platform, cfg.platform.neutral),
                                                   control::linear_law(g, g.kr0), in.timing);
  ASSERT_TRUE(m.stable);
  ASSERT_LT(m.gain_margin_db, 30.0);
  const double below = std::pow(10.0, (m.gain_margin_db - 1.0) / 20.0);
  const double above = std::pow(10.0, (m.gain_margin_db + 1.0) / 20.0);
  const Outcome quiet = run_scaled(cfg, below);
  const Outcome loud = run_scaled(cfg, above);
  std::printf("computed gain margin %.2f dB (x%.2f): forces x%.2f: %s, step RMS %.0f N; x%.2f: %s, step RMS %.0f N\n",
              m.gain_margin_db, std::pow(10.0, m.gain_margin_db / 20.0), below, to_string(quiet.fault), quiet.step_rms, above,
              to_string(loud.fault), loud.step_rms);
  ASSERT_TRUE(quiet.scaled && loud.scaled) << "ENGAGED was not reached";
  EXPECT_GT(quiet.samples, 1000u);
  EXPECT_EQ(quiet.fault, Fault::kNone);
  EXPECT_LT(quiet.step_rms, 200.0);
  EXPECT_EQ(loud.fault, Fault::kOscillation) << "a loop past its gain margin must oscillate and be stopped";
}

}  // namespace
}  // namespace stewart::runtime::test
