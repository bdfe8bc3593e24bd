// stewart-sweep's parts without running a cell: the grids, the cell keys
// written into a base file and read back by the real loader, the payload on
// the plant only, and the default law's bounds.
#include <algorithm>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "stewart/control/factory.hpp"
#include "stewart/sweep/cell_config.hpp"
#include "stewart/sweep/grid.hpp"
#include "stewart/sweep/targets.hpp"

namespace stewart::sweep {
namespace {

const std::string kBase = STEWART_CONFIG_DIR "/stewartd.toml";

Cell cell(double rate, int delay, double payload = 1.0, double noise = 0.0,
          sim::VelocitySource v = sim::VelocitySource::kExact, const char* law = "proposed") {
  Cell c;
  c.rate_hz = rate;
  c.delay_cycles = delay;
  c.payload_scale = payload;
  c.noise_um = noise;
  c.velocity = v;
  c.controller = law;
  c.feedforward = control::default_feedforward(law);
  return c;
}

TEST(SweepGrid, FullIsTheWholeProductWithDistinctKeysAndSeeds) {
  const std::vector<Cell> cells = product(full_dimensions());
  EXPECT_EQ(cells.size(), 2048u);
  std::set<std::string> keys;
  std::set<std::uint64_t> seeds;
  for (const Cell& c : cells) {
    keys.insert(c.key());
    seeds.insert(c.seed());
  }
  EXPECT_EQ(keys.size(), cells.size());
  EXPECT_EQ(seeds.size(), cells.size());
}

TEST(SweepGrid, ReducedCoversEveryValueForTheDefaultLawAndIsInTheFullGrid) {
  const std::vector<Cell> reduced = reduced_grid();
  std::set<std::string> full;
  for (const Cell& c : product(full_dimensions())) full.insert(c.key());
  std::set<std::string> keys;
  const Dimensions d = full_dimensions();
  for (const Cell& c : reduced) {
    EXPECT_TRUE(full.count(c.key())) << c.key();
    EXPECT_TRUE(keys.insert(c.key()).second) << "twice: " << c.key();
  }
  const auto has = [&](auto pred) {
    return std::any_of(reduced.begin(), reduced.end(), [&](const Cell& c) { return c.controller == kDefaultLaw && pred(c); });
  };
  for (double r : d.rates_hz)
    for (int dl : d.delays)
      EXPECT_TRUE(has([&](const Cell& c) { return c.rate_hz == r && c.delay_cycles == dl; })) << r << " Hz, delay " << dl;
  for (double p : d.payloads) EXPECT_TRUE(has([&](const Cell& c) { return c.payload_scale == p; })) << p;
  for (auto v : d.velocities) EXPECT_TRUE(has([&](const Cell& c) { return c.velocity == v; }));
  for (double n : d.noises_um) EXPECT_TRUE(has([&](const Cell& c) { return c.noise_um == n; }));
  EXPECT_TRUE(std::any_of(reduced.begin(), reduced.end(), [](const Cell& c) { return c.controller == "pid"; }));
  // Both feedforwards of the default law at every rate x every delay, side by side.
  for (const std::string_view f : kFeedforwards)
    for (double r : d.rates_hz)
      for (int dl : d.delays)
        EXPECT_TRUE(has([&](const Cell& c) { return c.feedforward == f && c.rate_hz == r && c.delay_cycles == dl; }))
            << f << ", " << r << " Hz, delay " << dl;
  EXPECT_EQ(reduced_grid_description().rfind(std::to_string(reduced.size()) + " cells:", 0), 0u);
}

TEST(SweepGrid, NoiseNames) {
  EXPECT_EQ(parse_noise("none"), 0.0);
  EXPECT_EQ(parse_noise("2um"), 2.0);
  EXPECT_EQ(parse_noise("0.5um"), 0.5);
  EXPECT_FALSE(parse_noise("2"));
  EXPECT_FALSE(parse_noise("um"));
  EXPECT_FALSE(parse_noise("0um"));
  EXPECT_FALSE(parse_noise("-1um"));
  EXPECT_EQ(noise_name(2.0), "2um");
  EXPECT_EQ(noise_name(0.0), "none");
}

TEST(SweepOverlay, ReplacesInsertsAndAppends) {
  const std::string text =
      "[loop]\n"
      "rate_hz = 1000.0   # comment\n"
      "[controller]\n"
      "name = \"pid\"\n";
  const OverlayResult r = apply_overlay(text, "base.toml",
                                        {{"loop", "rate_hz", "250"}, {"controller", "feedback_delay_cycles", "2"},
                                         {"sim.sensor", "latency_cycles", "2"}, {"sim.sensor", "seed", "7"}});
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.text,
            "[loop]\n"
            "rate_hz = 250  # stewart-sweep\n"
            "[controller]\n"
            "feedback_delay_cycles = 2  # stewart-sweep\n"
            "name = \"pid\"\n"
            "\n[sim.sensor]  # stewart-sweep\n"
            "latency_cycles = 2  # stewart-sweep\n"
            "seed = 7  # stewart-sweep\n");
}

TEST(SweepOverlay, RefusesKeysItCannotPlace) {
  const OverlayResult dotted = apply_overlay("loop.rate_hz = 500\n", "base.toml", {{"loop", "rate_hz", "250"}});
  EXPECT_EQ(dotted.text, "");
  EXPECT_NE(dotted.error.find("base.toml:1: [loop] rate_hz"), std::string::npos) << dotted.error;
  const OverlayResult inline_table = apply_overlay("sim = { sensor = { seed = 1 } }\n", "base.toml", {{"sim.sensor", "latency_cycles", "1"}});
  EXPECT_NE(inline_table.error.find("[sim.sensor] latency_cycles"), std::string::npos) << inline_table.error;
}

TEST(SweepCellConfig, TheLoaderReadsTheCellBack) {
  const auto base = load_base(kBase);
  ASSERT_TRUE(base.ok()) << (base.errors.empty() ? "" : base.errors.front());
  const Cell c = cell(500.0, 2, 1.6, 2.0, sim::VelocitySource::kExact, "pid");
  const CellConfig cc = make_cell_config(*base.value, c);
  ASSERT_TRUE(cc.errors.empty()) << cc.errors.front();
  const daemon::DaemonConfig& r = cc.runtime;
  EXPECT_EQ(r.loop.rate_hz, 500.0);
  EXPECT_EQ(r.sim.sensor.latency_cycles, 2);
  EXPECT_EQ(r.controller.feedback_delay_cycles, 2);
  EXPECT_EQ(r.controller.name, "pid");
  EXPECT_EQ(r.sim.sensor.position_noise, 2e-6);
  EXPECT_EQ(r.sim.sensor.velocity_noise, 2e-3);
  EXPECT_EQ(r.sim.sensor.seed, c.seed());
  // The payload: the plant's platform body only; the runtime keeps the nominal one.
  const PlatformDescription& nominal = base.value->config.platform;
  EXPECT_EQ(r.platform.mass.platform.mass, nominal.mass.platform.mass);
  EXPECT_DOUBLE_EQ(cc.plant_platform.mass.platform.mass, 1.6 * nominal.mass.platform.mass);
  EXPECT_TRUE(cc.plant_platform.mass.platform.inertia.isApprox(1.6 * nominal.mass.platform.inertia));
  EXPECT_EQ(cc.plant_platform.mass.upper.mass, nominal.mass.upper.mass);
  EXPECT_EQ(cc.plant_platform.mass.lower.mass, nominal.mass.lower.mass);
  // The loader derives the timeout from the rate and the delay: max(5 ms,
  // (d + 4) periods) = 12 ms, above the sweep's floor of (d + 2) periods.
  EXPECT_FALSE(cc.feedback_timeout_raised);
  EXPECT_DOUBLE_EQ(r.watchdog.feedback_timeout, 0.012);
}

TEST(SweepCellConfig, EstimatedVelocityCarriesNoVelocityNoiseAndTheBaseTimeoutStaysWhereItFits) {
  const auto base = load_base(kBase);
  ASSERT_TRUE(base.ok());
  const CellConfig cc = make_cell_config(*base.value, cell(1000.0, 1, 1.0, 2.0, sim::VelocitySource::kEstimated));
  ASSERT_TRUE(cc.errors.empty()) << cc.errors.front();
  EXPECT_EQ(cc.runtime.sim.sensor.velocity, sim::VelocitySource::kEstimated);
  EXPECT_EQ(cc.runtime.sim.sensor.position_noise, 2e-6);
  EXPECT_EQ(cc.runtime.sim.sensor.velocity_noise, 0.0);
  EXPECT_FALSE(cc.feedback_timeout_raised);
  EXPECT_EQ(cc.runtime.watchdog.feedback_timeout, base.value->config.watchdog.feedback_timeout);
}

TEST(SweepCellConfig, ARateThatIsNotAWholeNumberOfPlantStepsIsRefused) {
  const auto base = load_base(kBase);
  ASSERT_TRUE(base.ok());
  const CellConfig cc = make_cell_config(*base.value, cell(300.0, 0));
  ASSERT_EQ(cc.errors.size(), 1u);
  EXPECT_NE(cc.errors.front().find("not a whole number of its steps"), std::string::npos) << cc.errors.front();
}

TEST(SweepTargets, Bounds) {
  EXPECT_EQ(dq_bound_mm(cell(2000.0, 1)), 1.0);  // tau 1 ms
  EXPECT_EQ(dq_bound_mm(cell(1000.0, 1)), 1.5);  // 2 ms
  EXPECT_EQ(dq_bound_mm(cell(1000.0, 2)), 2.0);  // 3 ms
  EXPECT_EQ(dq_bound_mm(cell(250.0, 0)), 3.0);   // 4 ms
  EXPECT_FALSE(dq_bound_mm(cell(500.0, 2)));     // 6 ms
  EXPECT_EQ(dq_bound_mm(cell(2000.0, 1, 0.8)), 1.0);
  EXPECT_EQ(dq_bound_mm(cell(2000.0, 1, 1.3)), 1.0);
  EXPECT_EQ(dq_bound_mm(cell(2000.0, 1, 1.6)), 2.0);
  EXPECT_EQ(dq_bound_mm(cell(1000.0, 1, 1.6)), 2.0);
  EXPECT_FALSE(dq_bound_mm(cell(1000.0, 2, 1.6)));
  EXPECT_EQ(force_step_rms_bound_n(cell(1000.0, 3)), 300.0);
  EXPECT_EQ(force_step_rms_bound_n(cell(2000.0, 0)), 300.0);
  EXPECT_EQ(force_step_rms_bound_n(cell(500.0, 1)), 600.0);
  EXPECT_EQ(force_step_rms_bound_n(cell(250.0, 0)), 1200.0);
  EXPECT_EQ(force_step_rms_bound_n(cell(250.0, 0, 1.0, 2.0)), 2000.0);
  EXPECT_FALSE(force_step_rms_bound_n(cell(250.0, 1)));
  // Assured: the target, or 1.25 mm per ms of tau (an estimated velocity one period more), 3.5 mm above payload 1.3.
  EXPECT_EQ(dq_assured_mm(cell(2000.0, 0)), 1.0);   // tau 0.5 ms: the target
  EXPECT_EQ(dq_assured_mm(cell(1000.0, 1)), 2.5);   // 2 ms
  EXPECT_EQ(dq_assured_mm(cell(1000.0, 1, 1.0, 0.0, sim::VelocitySource::kEstimated)), 3.75);  // 2 ms + 1 period
  EXPECT_EQ(dq_assured_mm(cell(1000.0, 1, 1.6)), 3.5);
  EXPECT_FALSE(dq_assured_mm(cell(500.0, 2)));      // no target there, nothing asserted
}

TEST(SweepTargets, OnlyTheDefaultLawIsAsserted) {
  CellResult r;
  r.cell = cell(1000.0, 1);
  r.m.max_dq_mm = 2.6;
  r.m.force_step_rms_n = 301.0;
  r.fault = "feedback-jump";
  r.cell.feedforward = "decentralised";
  const std::vector<Failure> f = check(r);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].metric, "fault");
  EXPECT_EQ(f[1].text, "max_dq_mm 2.600 > 2.5 (assured) (tau 2 ms, payload 1.00)");  // 1.25 mm/ms x 2 ms, above the target 1.5
  EXPECT_EQ(f[2].bound, 300.0);
  // The model feedforward's cell is held to its own target besides.
  r.cell.feedforward = "model";
  const std::vector<Failure> g = check(r);
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[2].text, "max_dq_mm 2.600 > 0.5 (the model feedforward's target) (tau 2 ms, payload 1.00)");
  r.cell.controller = "pid";
  EXPECT_TRUE(check(r).empty());
  r.cell = cell(1000.0, 1);
  r.m = {};
  r.fault = "none";
  EXPECT_TRUE(check(r).empty());
}

// The model feedforward's target: 0.5 / 1.0 / 2.0 mm for tau <= 2 / 4 / 8 ms
// at every payload 0.8..1.6, x 1.3 with an estimated velocity, + 0.3 mm with
// noise; not asserted where a leg reached the force limit; and the payload
// identified within 3 %.
TEST(SweepTargets, TheModelFeedforwardsTargetAndItsPayload) {
  EXPECT_EQ(dq_model_target_mm(cell(2000.0, 3)), 0.5);
  EXPECT_EQ(dq_model_target_mm(cell(500.0, 1)), 1.0);
  EXPECT_EQ(dq_model_target_mm(cell(250.0, 1)), 2.0);
  EXPECT_FALSE(dq_model_target_mm(cell(250.0, 2)));
  EXPECT_EQ(dq_model_target_mm(cell(1000.0, 1, 1.6)), 0.5);
  EXPECT_FALSE(dq_model_target_mm(cell(1000.0, 1, 1.7)));
  EXPECT_DOUBLE_EQ(*dq_model_target_mm(cell(1000.0, 1, 1.0, 0.0, sim::VelocitySource::kEstimated)), 0.65);
  EXPECT_DOUBLE_EQ(*dq_model_target_mm(cell(1000.0, 1, 1.0, 2.0)), 0.8);
  EXPECT_FALSE(dq_model_target_mm(cell(1000.0, 1, 1.0, 0.0, sim::VelocitySource::kExact, "pid")));
  Cell d = cell(1000.0, 1);
  d.feedforward = "decentralised";
  EXPECT_FALSE(dq_model_target_mm(d));

  CellResult r;
  r.cell = cell(1000.0, 1, 1.6);
  r.m.max_dq_mm = 1.7;  // within the assured 3.5 mm, above the model's 0.5
  r.m.identification = true;
  r.m.payload_ratio = 1.0;
  ASSERT_EQ(check(r).size(), 1u);
  r.m.saturated_ms = 81.0;  // the reference asks for more than the actuators give
  EXPECT_TRUE(check(r).empty());
  r.m.payload_ratio = 1.031;
  const std::vector<Failure> f = check(r);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].metric, "payload_ratio");
  r.m.payload_ratio = 0.0;  // on, but not excited by the end of ENGAGING
  ASSERT_EQ(check(r).size(), 1u);
  EXPECT_EQ(check(r)[0].metric, "payload_ratio");
  r.m.identification = false;  // off: nothing to assert
  EXPECT_TRUE(check(r).empty());
  r.m.identification = true;
  // A run that faulted is failed for the fault, not for an identification it never finished.
  r.m.payload_ratio = 0.625;
  r.fault = "following-error";
  ASSERT_EQ(check(r).size(), 1u);
  EXPECT_EQ(check(r)[0].metric, "fault");
  // The decentralised feedforward's assured bound is for a centred payload.
  CellResult off;
  off.cell = cell(1000.0, 1, 1.6);
  off.cell.feedforward = "decentralised";
  off.m.max_dq_mm = 3.6;  // above the assured 3.5 mm
  ASSERT_EQ(check(off).size(), 1u);
  off.cell.com_m = 0.3;
  EXPECT_TRUE(check(off).empty());
}

}  // namespace
}  // namespace stewart::sweep
