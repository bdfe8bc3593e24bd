// The [sim] loader: defaults when the table or a key is absent, values when
// given, and precise errors for bad ones.
#include "stewart/sim/config_loader.hpp"

#include <gtest/gtest.h>

#include "config_test_util.hpp"

namespace stewart::sim {
namespace {

using config::test::find_error;
using config::test::line_of;
using config::test::reference_text;
using config::test::replace_line;

void expect_defaults(const PlantConfig& c) {
  const PlantConfig d{};
  EXPECT_EQ(c.rate_hz, d.rate_hz);
  EXPECT_EQ(c.end_stop.stiffness, d.end_stop.stiffness);
  EXPECT_EQ(c.end_stop.damping, d.end_stop.damping);
  EXPECT_EQ(c.friction.viscous, d.friction.viscous);
  EXPECT_EQ(c.friction.coulomb, d.friction.coulomb);
  EXPECT_EQ(c.friction.coulomb_smoothing, d.friction.coulomb_smoothing);
  EXPECT_EQ(c.drive.force_limit, d.drive.force_limit);
  EXPECT_EQ(c.drive.force_lag, d.drive.force_lag);
  EXPECT_EQ(c.sensor.position_quantum, d.sensor.position_quantum);
  EXPECT_EQ(c.sensor.position_noise, d.sensor.position_noise);
  EXPECT_EQ(c.sensor.velocity_noise, d.sensor.velocity_noise);
  EXPECT_EQ(c.sensor.latency_cycles, d.sensor.latency_cycles);
  EXPECT_EQ(c.sensor.seed, d.sensor.seed);
}

TEST(SimConfig, AbsentTableGivesDefaults) {
  const auto r = parse_plant_config("[platform]\nname = 'x'\n", "s.toml");
  ASSERT_TRUE(r.ok()) << config::test::all(r.errors);
  expect_defaults(*r.value);
}

TEST(SimConfig, ReferenceFileStatesTheDefaults) {
  const auto r = load_plant_config(STEWART_REFERENCE_CONFIG);
  ASSERT_TRUE(r.ok()) << config::test::all(r.errors);
  expect_defaults(*r.value);
}

TEST(SimConfig, GivenValuesAreUsedAndScalarsFillEveryLeg) {
  const auto r = parse_plant_config(
      "[sim]\nrate_hz = 5000\n"
      "[sim.friction]\nviscous = 200.0\ncoulomb = [1, 2, 3, 4, 5, 6]\n"
      "[sim.sensor]\nlatency_cycles = 3\nseed = 42\nposition_noise = 1e-6\n",
      "s.toml");
  ASSERT_TRUE(r.ok()) << config::test::all(r.errors);
  EXPECT_EQ(r.value->rate_hz, 5000.0);
  EXPECT_EQ(r.value->friction.viscous, LegVec::Constant(200.0));
  EXPECT_EQ(r.value->friction.coulomb(5), 6.0);
  EXPECT_EQ(r.value->sensor.latency_cycles, 3);
  EXPECT_EQ(r.value->sensor.seed, 42u);
  EXPECT_EQ(r.value->sensor.position_noise, 1e-6);
  EXPECT_EQ(r.value->end_stop.stiffness, PlantConfig{}.end_stop.stiffness);
}

TEST(SimConfig, EveryBadValueIsReportedAtItsLine) {
  std::string text = reference_text();
  const int l1 = replace_line(text, "damping = 1.0e5", "damping = -1");
  const int l2 = replace_line(text, "latency_cycles", "latency_cycles = 17");
  const int l3 = replace_line(text, "seed = 1", "seed = 1.5");
  const int l4 = replace_line(text, "viscous = ", "viscous = [1, 2, 3]");
  const int l5 = replace_line(text, "rate_hz", "rate_hz = nan");
  const int l6 = replace_line(text, "force_lag", "force_lagg = 0.001");
  const auto r = parse_plant_config(text, "s.toml");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(find_error(r.errors, "s.toml", l1, "sim.end_stop.damping"),
            "s.toml:" + std::to_string(l1) + ": sim.end_stop.damping: must be >= 0, got -1");
  EXPECT_EQ(find_error(r.errors, "s.toml", l2, "sim.sensor.latency_cycles"),
            "s.toml:" + std::to_string(l2) + ": sim.sensor.latency_cycles: must be an integer in [0, 16], got 17");
  find_error(r.errors, "s.toml", l3, "sim.sensor.seed");
  find_error(r.errors, "s.toml", l4, "sim.friction.viscous");
  find_error(r.errors, "s.toml", l5, "sim.rate_hz");
  find_error(r.errors, "s.toml", l6, "sim.drive.force_lagg");
  EXPECT_EQ(r.errors.size(), 6u) << config::test::all(r.errors);
}

TEST(SimConfig, ScalarOrArrayRejectsOtherTypes) {
  const auto r = parse_plant_config("[sim.friction]\ncoulomb = 'some'\n", "s.toml");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0],
            "s.toml:2: sim.friction.coulomb: expected a finite number >= 0 or an array of 6 of them, got string "
            "\"some\"");
}

}  // namespace
}  // namespace stewart::sim
