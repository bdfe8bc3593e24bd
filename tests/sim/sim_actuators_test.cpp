// The simulated drives behind the HAL: sensor model, latency, simulated time,
// enable/disable/quick-stop and fault knobs.
#include <cmath>

#include <gtest/gtest.h>

#include "stewart/sim/sim_actuators.hpp"

namespace stewart::sim {
namespace {

const PlatformDescription kRef = reference_platform();

TEST(SimActuators, PositionIsQuantisedToTheEncoderStep) {
  PlantConfig c;
  Plant plant(kRef, c);
  SimActuators act(plant);
  hal::Feedback fb;
  act.read(fb);
  for (int i = 0; i < kLegs; ++i) {
    const double q = fb.leg[static_cast<std::size_t>(i)].position;
    const double counts = q / c.sensor.position_quantum;
    EXPECT_NEAR(counts, std::round(counts), 1e-6);
    EXPECT_LE(std::abs(q - plant.leg_length()[i]), 0.5 * c.sensor.position_quantum + 1e-15);
  }
}

TEST(SimActuators, LatencyDelaysFeedbackByWholeCycles) {
  PlantConfig c;
  c.sensor.position_quantum = 0.0;
  c.sensor.latency_cycles = 3;
  Plant plant(kRef, c);
  plant.reset(kRef.neutral, Vec6::Zero(), LegVec::Zero());  // falls: lengths change every cycle
  SimActuators act(plant);
  SimClock clock(plant);
  std::vector<double> truth;
  std::vector<double> seen;
  for (int k = 0; k < 20; ++k) {
    truth.push_back(plant.leg_length()[0]);
    hal::Feedback fb;
    act.read(fb);
    seen.push_back(fb.leg[0].position);
    clock.sleep_until(clock.now_ns() + 1'000'000);
  }
  for (int k = 3; k < 20; ++k) EXPECT_DOUBLE_EQ(seen[static_cast<std::size_t>(k)], truth[static_cast<std::size_t>(k - 3)]);
}

TEST(SimActuators, NoiseIsSeededAndReproducible) {
  PlantConfig c;
  c.sensor.position_noise = 1e-5;
  c.sensor.seed = 99;
  Plant a(kRef, c), b(kRef, c);
  SimActuators sa(a), sb(b);
  hal::Feedback fa, fb;
  double spread = 0.0;
  for (int k = 0; k < 100; ++k) {
    sa.read(fa);
    sb.read(fb);
    EXPECT_EQ(fa.leg[2].position, fb.leg[2].position);
    spread = std::max(spread, std::abs(fa.leg[2].position - a.leg_length()[2]));
  }
  EXPECT_GT(spread, 1e-6);
}

TEST(SimClock, SleepUntilAdvancesThePlantToTheDeadline) {
  Plant plant(kRef, PlantConfig{});
  SimClock clock(plant);
  EXPECT_EQ(clock.now_ns(), 0);
  clock.sleep_until(2'500'000);  // 2.5 ms = 25 steps at 10 kHz
  EXPECT_EQ(plant.step_count(), 25);
  EXPECT_EQ(clock.now_ns(), 2'500'000);
}

TEST(SimActuators, DisabledDrivesHoldOnTheirBrakesEnabledOnesFollowTheCommand) {
  PlantConfig c;
  c.drive.force_lag = 0.0;
  Plant plant(kRef, c);
  SimActuators act(plant);
  SimClock clock(plant);
  hal::Command cmd;
  cmd.force.fill(1000.0);
  act.write(cmd);
  // Disabled: the command is ignored and the brakes hold the platform where it was.
  const LegVec start = plant.leg_length();
  hal::Feedback fb0;
  for (int k = 0; k < 1000; ++k) {
    act.read(fb0);
    clock.sleep_until(clock.now_ns() + 1'000'000);
  }
  EXPECT_LT((plant.leg_length() - start).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_LT(plant.rigid_state().twist.norm(), 1e-3);
  ASSERT_TRUE(act.enable().ok);
  act.write(cmd);
  EXPECT_EQ(plant.force_command()[4], 1000.0);
  hal::Feedback fb;
  act.read(fb);
  EXPECT_EQ(fb.leg[4].state, hal::DriveState::kEnabled);
}

TEST(SimActuators, DriveFaultRemovesForceAndIsReported) {
  Plant plant(kRef, PlantConfig{});
  SimActuators act(plant);
  ASSERT_TRUE(act.enable().ok);
  act.inject_drive_fault(2, 0x2310);
  hal::Command cmd;
  cmd.force.fill(500.0);
  act.write(cmd);
  EXPECT_NE(plant.force_command()[2], 500.0);  // its brake holds it, the command is ignored
  EXPECT_EQ(plant.force_command()[3], 500.0);
  hal::Feedback fb;
  act.read(fb);
  EXPECT_EQ(fb.leg[2].state, hal::DriveState::kFault);
  EXPECT_EQ(fb.leg[2].fault_code, 0x2310);
  const hal::Result r = act.enable();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("leg 3"), std::string::npos);
}

TEST(SimActuators, QuickStopHoldsThePlatformWithoutCommands) {
  Plant plant(kRef, PlantConfig{});
  SimActuators act(plant);
  SimClock clock(plant);
  ASSERT_TRUE(act.enable().ok);
  const LegVec start = plant.leg_length();
  act.quick_stop();
  hal::Feedback fb;
  for (int k = 0; k < 2000; ++k) {
    act.read(fb);
    clock.sleep_until(clock.now_ns() + 1'000'000);
  }
  EXPECT_LT((plant.leg_length() - start).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(fb.leg[0].state, hal::DriveState::kQuickStop);
}

TEST(SimActuators, ASeizedLegIsHeldOnItsBrakeWhileItsDriveReportsEnabled) {
  PlantConfig c;
  c.drive.force_lag = 0.0;
  Plant plant(kRef, c);
  plant.reset(kRef.neutral, Vec6::Zero(), LegVec::Zero());
  SimActuators act(plant);
  SimClock clock(plant);
  ASSERT_TRUE(act.enable().ok);
  act.seize(1);
  const double held = plant.leg_length()[1];
  hal::Command cmd;
  cmd.force.fill(8000.0);  // pushes every leg out
  hal::Feedback fb;
  for (int k = 0; k < 200; ++k) {
    act.read(fb);
    act.write(cmd);
    clock.sleep_until(clock.now_ns() + 1'000'000);
  }
  EXPECT_EQ(fb.leg[1].state, hal::DriveState::kEnabled);  // it says nothing
  EXPECT_LT(std::abs(plant.leg_length()[1] - held), 2e-3);
  EXPECT_NE(plant.force_command()[1], 8000.0);  // the brake's force, not the command
  EXPECT_EQ(plant.force_command()[0], 8000.0);
  // A quick stop or a disable does not release it.
  act.quick_stop();
  act.disable();
  for (int k = 0; k < 200; ++k) {
    act.read(fb);
    clock.sleep_until(clock.now_ns() + 1'000'000);
  }
  EXPECT_LT(std::abs(plant.leg_length()[1] - held), 2e-3);
}

TEST(SimActuators, AScaledDriveAppliesItsFactorTimesTheCommand) {
  PlantConfig c;
  c.drive.force_lag = 0.0;
  Plant plant(kRef, c);
  SimActuators act(plant);
  ASSERT_TRUE(act.enable().ok);
  hal::Command cmd;
  cmd.force.fill(1000.0);
  act.scale_force(4, 3.0);
  act.write(cmd);
  EXPECT_EQ(plant.force_command()[4], 3000.0);
  EXPECT_EQ(plant.force_command()[3], 1000.0);
  act.scale_force(-1, 8.0);  // every leg
  act.write(cmd);
  EXPECT_EQ(plant.force_command()[0], 8000.0);
  cmd.force.fill(5000.0);
  act.write(cmd);
  EXPECT_EQ(plant.force_command()[5], plant.force_limit());  // the plant's own limit still holds
}

TEST(SimActuators, FrozenFeedbackKeepsItsOldStampAndSequence) {
  Plant plant(kRef, PlantConfig{});
  SimActuators act(plant);
  SimClock clock(plant);
  hal::Feedback fb;
  act.read(fb);
  const auto seq = fb.leg[1].sequence;
  act.freeze_feedback(1, true);
  clock.sleep_until(5'000'000);
  act.read(fb);
  EXPECT_EQ(fb.leg[1].sequence, seq);
  EXPECT_EQ(fb.leg[1].stamp_ns, 0);
  EXPECT_EQ(fb.leg[0].stamp_ns, 5'000'000);
}

}  // namespace
}  // namespace stewart::sim
