// Ten minutes of simulated tracking (the MATLAB demo's sinusoid, scaled into
// the soft limits, repeated) with encoder quantisation, sensor noise and the
// one-cycle delay: the adaptive gains of the proposed law stay inside their
// bounds and the loop stays stable.
#include <gtest/gtest.h>

#include "stewart/scenario/scenario.hpp"
#include "stewart/trajectory/sinusoid.hpp"

namespace stewart::scenario {
namespace {

TEST(LongRun, AdaptiveGainsStayInsideTheirBoundsOverTenMinutes) {
  const PlatformDescription ref = reference_platform();
  trajectory::SinusoidOptions so;
  so.amplitude_scale = 0.8;
  so.duration = 600.0;
  const trajectory::DemoSinusoid traj(so);
  for (const char* name : {"proposed", "proposed-paper"}) {
    RunSpec spec;
    spec.controller = name;
    spec.gains = control::default_gains(name);
    spec.plant = plant_config(PlantVariant::kRealistic, ref);
    spec.plant.sensor.position_noise = 2e-6;
    spec.plant.sensor.velocity_noise = 1e-4;
    spec.duration = 600.0;
    spec.record = false;
    // Bounds low enough that a law which kept growing would meet them: the
    // projection must hold the gains there, never above.
    auto& g = spec.gains.proposed;
    g.kr_max = 1.5 * g.kr0;
    g.dg_max = g.dg0 + 50.0;
    g.dm_max = g.dm0 + 0.5;
    g.dc_max = g.dc0 + 0.5;
    const RunResult r = run(ref, traj, spec);
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_FALSE(r.diverged) << name;
    EXPECT_EQ(r.fault_cycles, 0u) << name;
    EXPECT_EQ(r.end_stop_hits, 0u) << name;
    const GainExtremes& x = r.gains;
    for (int i = 0; i < kLegs; ++i) {
      EXPECT_GE(x.kr_min[i], g.kr0 - 1e-9) << name << " leg " << i + 1;
      EXPECT_LE(x.kr_max[i], g.kr_max) << name << " leg " << i + 1;
      EXPECT_LE(x.dm_max[i], g.dm_max) << name << " leg " << i + 1;
      EXPECT_LE(x.dc_max[i], g.dc_max) << name << " leg " << i + 1;
      EXPECT_LE(x.dg_max[i], g.dg_max) << name << " leg " << i + 1;
      EXPECT_LE(x.bias_max[i], g.bias_max) << name << " leg " << i + 1;
      EXPECT_GE(x.bias_min[i], -g.bias_max) << name << " leg " << i + 1;
    }
    // The paper's laws only grow: over ten minutes K̂r must have reached its bound.
    if (std::string(name) == "proposed-paper") {
      EXPECT_GE(x.kr_max.minCoeff(), 0.999 * g.kr_max) << name;
    }
  }
}

}  // namespace
}  // namespace stewart::scenario
