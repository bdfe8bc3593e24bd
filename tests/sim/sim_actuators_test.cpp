// The simulated drives behind the HAL: sensor model, latency, simulated time,
// enable/disable/quick-stop and fault knobs, the velocity estimated from the
// reported positions ([sim.sensor] velocity = "estimated").
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "stewart/estimation/velocity_observer.hpp"
#include "stewart/sim/drive_mechanics.hpp"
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

// The output contract (hal/actuators.hpp), on the sim backend: the same
// rules as the CAN master's (tests/can_drives/cyclic_test.cpp).
TEST(SimActuators, ACommandedCycleWithoutAWriteKeepsTheLastCommandThenQuickStops) {
  PlantConfig c;
  Plant plant(kRef, c);
  plant.reset_at_rest(kRef.neutral);
  SimActuators act(plant);
  SimClock clock(plant);
  struct Rec final : DriveInputObserver {
    std::vector<std::array<DriveInput, kLegs>> rows;
    void on_cycle(double, const std::array<DriveInput, kLegs>& in) noexcept override { rows.push_back(in); }
  } rec;
  act.set_observer(&rec);
  hal::Feedback fb;
  auto cycle = [&](const hal::Command* cmd) {
    act.read(fb);
    if (cmd != nullptr) act.write(*cmd);
    act.end_cycle();
    clock.sleep_until(clock.now_ns() + 1'000'000);
  };
  for (int i = 0; i < 3; ++i) cycle(nullptr);
  EXPECT_EQ(act.output_counters().repeated, 0u) << "not commanded: nothing to repeat";
  ASSERT_TRUE(act.request_enable().ok());
  hal::Command cmd;
  for (int i = 0; i < kLegs; ++i) cmd.force[static_cast<std::size_t>(i)] = plant.actuator_force()[i] + 10.0;
  cycle(&cmd);
  cycle(nullptr);
  EXPECT_EQ(act.output_counters().repeated, 1u);
  EXPECT_DOUBLE_EQ(rec.rows.back()[2].force, cmd.force[2]) << "the last command, not zero";
  EXPECT_FALSE(rec.rows.back()[2].written);
  EXPECT_EQ(rec.rows.back()[2].state, hal::DriveState::kEnabled);
  cycle(&cmd);
  cycle(nullptr);
  cycle(nullptr);  // two in a row
  EXPECT_EQ(act.output_counters().repeated, 3u);
  EXPECT_EQ(act.output_counters().stopped, 1u);
  act.read(fb);
  for (const auto& l : fb.leg) EXPECT_EQ(l.state, hal::DriveState::kQuickStop);
  EXPECT_EQ(rec.rows.back()[0].request, DriveRequest::kQuickStop);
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

// One leg carrying a 100 kg share of the platform, held in torque mode at
// rest, then let go at t = 0 with a brake that closes 0.1 s later. A faulted
// drive (kOff) leaves it free: it falls g t^2 / 2 = 49 mm before the brake
// catches it (physics, not the model's own constants); a disabled one (kBrake)
// holds it where it was until the brake holds it there.
double fall_when_let_go(Mechanics how) {
  constexpr double m = 100.0, g = 9.81, dt = 1e-5, delay = 0.1;
  DriveMechanics d(1e6, delay);
  double x = 2.0, v = 0.0, f = m * g;
  for (double t = -0.01; t < 0.0; t += dt) f = d.force(Mechanics::kTorque, m * g, x, v, f, t);
  double lowest = x;
  for (int k = 0; k < static_cast<int>(0.5 / dt); ++k) {
    const double t = static_cast<double>(k) * dt;
    f = d.force(how, 0.0, x, v, f, t);
    v += (f / m - g) * dt;  // semi-implicit Euler
    x += v * dt;
    lowest = std::min(lowest, x);
    if (t < delay - dt) {
      EXPECT_TRUE(d.brake_closing()) << "t = " << t;
    }
  }
  EXPECT_FALSE(d.brake_closing());
  EXPECT_LT(std::abs(v), 1e-3) << "the brake holds the leg in the end";
  return 2.0 - lowest;
}

TEST(DriveMechanics, AFaultedDriveLeavesItsLegFreeUntilTheLateBrakeCloses) {
  const double fall = fall_when_let_go(Mechanics::kOff);
  EXPECT_NEAR(fall, 0.5 * 9.81 * 0.1 * 0.1, 1.5e-3);  // + the brake spring's give
}

TEST(DriveMechanics, ADisabledDriveHoldsItsLegUntilTheLateBrakeCloses) {
  // No fall while the drive holds; then only the brake spring's give under
  // the leg's load, m g / stiffness = 0.2 mm.
  EXPECT_LT(fall_when_let_go(Mechanics::kBrake), 100.0 * 9.81 / DriveMechanics::kBrakeStiffness + 1e-5);
}

// A quick stop from 0.5 m/s with the quick stop deceleration at 20 m/s^2
// (0x6085): the leg slows at about that rate and comes to rest v^2 / 2a =
// 6.25 mm on, then is held there; without it (0) the hold stops it at once,
// far harder. A 250 kg share of the platform, no gravity (a horizontal leg).
struct Stop {
  double distance = 0.0, peak_deceleration = 0.0, speed_after = 0.0;
};
Stop quick_stop(double deceleration) {
  constexpr double m = 250.0, dt = 1e-5, v0 = 0.5;
  DriveMechanics d(1e6);
  d.set_quick_stop_deceleration(deceleration);
  double x = 2.0, v = v0, f = 0.0;
  f = d.force(Mechanics::kTorque, 0.0, x, v, f, -dt);
  Stop s;
  for (int k = 0; k < static_cast<int>(1.0 / dt); ++k) {
    f = d.force(Mechanics::kHold, 0.0, x, v, f, static_cast<double>(k) * dt);
    s.peak_deceleration = std::max(s.peak_deceleration, -f / m);
    v += f / m * dt;
    x += v * dt;
  }
  s.distance = x - 2.0;
  s.speed_after = v;
  return s;
}

TEST(DriveMechanics, AQuickStopSlowsTheLegAtItsDeceleration) {
  const Stop ramp = quick_stop(20.0), hard = quick_stop(0.0);
  std::printf("quick stop from 0.5 m/s: 20 m/s^2 -> %.2f mm, peak %.1f m/s^2; at once -> %.2f mm, peak %.1f m/s^2\n",
              ramp.distance * 1e3, ramp.peak_deceleration, hard.distance * 1e3, hard.peak_deceleration);
  EXPECT_NEAR(ramp.distance, 0.5 * 0.5 / (2 * 20.0), 0.5e-3);
  EXPECT_LT(ramp.peak_deceleration, 1.3 * 20.0);
  EXPECT_LT(std::abs(ramp.speed_after), 1e-4) << "held at rest in the end";
  EXPECT_GT(hard.peak_deceleration, 2.0 * ramp.peak_deceleration);
  EXPECT_LT(hard.distance, ramp.distance);
}

TEST(DriveMechanics, WithoutADelayTheBrakeHoldsAtOnce) {
  DriveMechanics d(1e6, 0.0);
  d.force(Mechanics::kTorque, 500.0, 2.0, 0.0, 0.0, 0.0);
  EXPECT_NEAR(d.force(Mechanics::kOff, 0.0, 2.0, 0.0, 500.0, 0.001), 0.0, 1e-9);
  EXPECT_FALSE(d.brake_closing());
  EXPECT_LT(d.force(Mechanics::kOff, 0.0, 2.001, 0.0, 0.0, 0.002), -1e3);  // the brake's spring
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
  ASSERT_TRUE(act.request_enable().ok());
  act.write(cmd);
  EXPECT_EQ(plant.force_command()[4], 1000.0);
  hal::Feedback fb;
  act.read(fb);
  EXPECT_EQ(fb.leg[4].state, hal::DriveState::kEnabled);
}

TEST(SimActuators, DriveFaultRemovesForceAndIsReported) {
  Plant plant(kRef, PlantConfig{});
  SimActuators act(plant);
  ASSERT_TRUE(act.request_enable().ok());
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
  const hal::RequestResult r = act.request_enable();
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.refusal, hal::Refusal::kDriveFault);
  EXPECT_EQ(r.leg, 2);
  EXPECT_EQ(r.code, 0x2310);
  EXPECT_EQ(hal::describe(r), "leg 3: in fault (code 0x2310)");
}

TEST(SimActuators, QuickStopHoldsThePlatformWithoutCommands) {
  Plant plant(kRef, PlantConfig{});
  SimActuators act(plant);
  SimClock clock(plant);
  ASSERT_TRUE(act.request_enable().ok());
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
  ASSERT_TRUE(act.request_enable().ok());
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
  ASSERT_TRUE(act.request_enable().ok());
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

// [sim.sensor] velocity = "estimated": the velocity observer on the positions
// the drive reports, against the plant's true leg velocity.

PlantConfig estimated_config(double bandwidth_hz = 0.0) {
  PlantConfig c;
  c.drive.force_lag = 0.0;
  c.sensor.velocity = VelocitySource::kEstimated;
  c.sensor.velocity_bandwidth_hz = bandwidth_hz;
  return c;
}

// Drives enabled with no force: the platform falls, every leg shortens with
// a smoothly varying acceleration. Per read: (reported, true velocity) of
// every leg, and the reported sample.
struct Fall {
  std::vector<hal::Feedback> fb;
  std::vector<LegVec> truth;  // the plant's leg velocity when the sample was taken
};
Fall fall(Plant& plant, SimActuators& act, double period, int cycles, int freeze_leg = -1, int freeze_from = 0, int freeze_for = 0) {
  SimClock clock(plant);
  EXPECT_TRUE(act.request_enable().ok());
  hal::Command cmd;
  cmd.force.fill(0.0);
  act.write(cmd);
  Fall f;
  const auto step = static_cast<std::int64_t>(std::llround(period * 1e9));
  for (int k = 0; k < cycles; ++k) {
    if (freeze_leg >= 0) act.freeze_feedback(freeze_leg, k >= freeze_from && k < freeze_from + freeze_for);
    f.truth.push_back(plant.leg_velocity());
    hal::Feedback fb;
    act.read(fb);
    f.fb.push_back(fb);
    act.write(cmd);
    clock.sleep_until(clock.now_ns() + step);
  }
  return f;
}

struct EstimatedCase {
  double period, bandwidth_hz;
};

class EstimatedVelocity : public ::testing::TestWithParam<EstimatedCase> {};

TEST_P(EstimatedVelocity, FollowsTheTrueLegVelocityWithTheObserversLag) {
  const EstimatedCase p = GetParam();
  Plant plant(kRef, estimated_config(p.bandwidth_hz));
  SimActuators act(plant, p.period);
  const int cycles = static_cast<int>(0.12 / p.period);
  const Fall f = fall(plant, act, p.period, cycles);
  const estimation::ObserverGains g = estimation::design_observer(p.period, p.bandwidth_hz);
  const double lag = estimation::acceleration_lag(g);
  double worst = 0.0, worst_lag_model = 0.0, min_lag_err = 1e9;
  for (int k = 40; k < cycles; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    for (int i = 0; i < kLegs; ++i) {
      const double v = f.fb[uk].leg[static_cast<std::size_t>(i)].velocity, vt = f.truth[uk][i];
      const double a = (f.truth[uk][i] - f.truth[uk - 1][i]) / p.period;
      worst = std::max(worst, std::abs(v - vt));
      worst_lag_model = std::max(worst_lag_model, std::abs(v - (vt - a * lag)));
      if (k == cycles - 1) min_lag_err = std::min(min_lag_err, std::abs(v - vt) / std::abs(a * lag));
    }
  }
  std::printf("sim estimated velocity: period %.0f ms, f_o %.1f Hz, falling legs (up to %.2f m/s): max |v^ - v| %.3e m/s, max |v^ - (v - a "
              "lag)| %.3e m/s (lag %.3f ms)\n",
              p.period * 1e3, g.bandwidth_hz, f.truth.back().cwiseAbs().maxCoeff(), worst, worst_lag_model, lag * 1e3);
  // The error is the observer's lag behind an accelerating leg, and little
  // else (the rest: the change of acceleration over the lag, quantisation).
  EXPECT_LT(worst_lag_model, 0.01 * worst);
  EXPECT_GT(min_lag_err, 0.9) << "the lag is there: this is an estimate, not the plant's velocity";
}

INSTANTIATE_TEST_SUITE_P(Sim, EstimatedVelocity,
                         ::testing::Values(EstimatedCase{1e-3, 0.0}, EstimatedCase{1e-3, 40.0}, EstimatedCase{2e-3, 0.0}),
                         [](const ::testing::TestParamInfo<EstimatedCase>& i) {
                           return "period_" + std::to_string(static_cast<int>(i.param.period * 1e3)) + "ms_bandwidth_" +
                                  std::to_string(static_cast<int>(i.param.bandwidth_hz));
                         });

TEST(SimActuators, EstimatedVelocityIsTheObserverOnTheReportedSamples) {
  Plant plant(kRef, estimated_config());
  SimActuators act(plant, 1e-3);
  const Fall f = fall(plant, act, 1e-3, 100);
  estimation::VelocityObserver ref(1e-3, 0.0);
  for (const hal::Feedback& fb : f.fb) EXPECT_EQ(ref.update(fb.leg[3].position, fb.leg[3].stamp_ns), fb.leg[3].velocity);
}

TEST(SimActuators, EstimatedVelocityNoiseAtRestMatchesTheFormulaAndIgnoresVelocityNoise) {
  PlantConfig c = estimated_config();
  c.sensor.position_noise = 2e-6;
  c.sensor.velocity_noise = 0.5;  // no measured velocity: must not show
  Plant plant(kRef, c);
  SimActuators act(plant, 1e-3);  // disabled: the brakes hold the platform
  SimClock clock(plant);
  hal::Feedback fb;
  double sum2 = 0.0;
  int n = 0;
  for (int k = 0; k < 20000; ++k) {
    const LegVec truth = plant.leg_velocity();
    act.read(fb);
    if (k >= 500) {
      for (int i = 0; i < kLegs; ++i) {
        const double e = fb.leg[static_cast<std::size_t>(i)].velocity - truth[i];
        sum2 += e * e;
        ++n;
      }
    }
    clock.sleep_until(clock.now_ns() + 1'000'000);
  }
  const double rms = std::sqrt(sum2 / n);
  const double formula = estimation::white_noise_gain(estimation::design_observer(1e-3, 0.0)) * 2e-6 / 1e-3;
  std::printf("sim estimated velocity: 2 um position noise at rest: RMS %.4e m/s, formula %.4e m/s (ratio %.3f)\n", rms, formula,
              rms / formula);
  EXPECT_NEAR(rms / formula, 1.0, 0.03);
}

TEST(SimActuators, EstimatedVelocityTravelsWithItsDelayedSample) {
  PlantConfig c = estimated_config();
  c.sensor.position_noise = 1e-6;
  Plant p0(kRef, c);
  c.sensor.latency_cycles = 3;
  Plant p3(kRef, c);
  SimActuators a0(p0, 1e-3), a3(p3, 1e-3);
  const Fall f0 = fall(p0, a0, 1e-3, 60), f3 = fall(p3, a3, 1e-3, 60);
  for (std::size_t k = 3; k < 60; ++k)
    for (std::size_t i = 0; i < kLegs; ++i) {
      EXPECT_EQ(f3.fb[k].leg[i].position, f0.fb[k - 3].leg[i].position);
      EXPECT_EQ(f3.fb[k].leg[i].velocity, f0.fb[k - 3].leg[i].velocity) << "the estimate of its own sample, k = " << k;
    }
}

TEST(SimActuators, FrozenLegFeedsNoSampleAndRestartsAfterTheGap) {
  Plant plant(kRef, estimated_config());
  SimActuators act(plant, 1e-3);
  const Fall f = fall(plant, act, 1e-3, 100, /*leg*/ 2, /*from*/ 50, /*for*/ 20);
  for (std::size_t k = 50; k < 70; ++k) {
    EXPECT_EQ(f.fb[k].leg[2].velocity, f.fb[49].leg[2].velocity);
    EXPECT_EQ(f.fb[k].leg[2].stamp_ns, f.fb[49].leg[2].stamp_ns);
  }
  // The first sample after 21 ms: the filter restarts at the mean velocity over the gap.
  const hal::LegFeedback& before = f.fb[49].leg[2];
  const hal::LegFeedback& after = f.fb[70].leg[2];
  const double mean = (after.position - before.position) / (static_cast<double>(after.stamp_ns - before.stamp_ns) * 1e-9);
  EXPECT_NEAR(after.velocity, mean, 1e-12);
  EXPECT_NE(after.velocity, f.fb[49].leg[2].velocity);
  // The other legs went on as if nothing happened.
  EXPECT_NE(f.fb[60].leg[1].velocity, f.fb[49].leg[1].velocity);
}

TEST(SimActuators, ExactVelocityIsThePlantsWithoutNoise) {
  Plant plant(kRef, PlantConfig{});
  SimActuators act(plant, 1e-3);
  const Fall f = fall(plant, act, 1e-3, 30);
  for (std::size_t k = 0; k < 30; ++k) EXPECT_EQ(f.fb[k].leg[0].velocity, f.truth[k][0]);
}

}  // namespace
}  // namespace stewart::sim
