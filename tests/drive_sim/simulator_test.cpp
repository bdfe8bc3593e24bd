// DriveSimulator: six drives on an in-memory bus and the reference plant, in
// lockstep with SYNC: boot-up, torque -> plant force, the static check
// (enabled at neutral with the static leg forces the platform stays put;
// disabled, the brakes hold), the fault knobs on the bus (scheduled
// drive-fault EMCY, bus-off error frame), transmit retries, two buses,
// heartbeats on simulated time, and the --fault parser.
#include <gtest/gtest.h>

#include <cmath>

#include "drive_sim/fake_bus.hpp"
#include "stewart/canopen/cia402.hpp"
#include "stewart/drive_sim/simulator.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::drive_sim {
namespace {

using can::Frame;
using test::FakeBus;
namespace co = canopen;

constexpr std::int64_t kMs = 1'000'000;

SimulatorSettings settings_for(const PlatformDescription& p) {
  SimulatorSettings s;
  for (auto& k : s.scaling) k.zero_offset = p.limits.hard_min;
  return s;
}

class SimulatorTest : public ::testing::Test {
 protected:
  explicit SimulatorTest(const Pose* start = nullptr)
      : platform(reference_platform()), plant(platform, sim::PlantConfig{}) {
    plant.reset_at_rest(start != nullptr ? *start : platform.neutral);
    buses[0] = &bus;
  }
  void make(std::span<const FaultSpec> faults = {}) {
    SimulatorSettings s = settings_for(platform);
    s.real_time = real_time;
    sim = std::make_unique<DriveSimulator>(plant, s, std::span<can::Transport* const>(buses.data(), 1), faults);
    sim->start(wall);
  }
  void sdo_write(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size) {
    bus.inject(co::sdo_download(node, index, sub, v, size));
    sim->poll(wall);
  }
  static Frame rpdo(std::uint8_t node, std::uint16_t cw, std::int16_t torque) {
    return Frame::make(0x200u + node, {static_cast<std::uint8_t>(cw), static_cast<std::uint8_t>(cw >> 8), static_cast<std::uint8_t>(torque),
                                       static_cast<std::uint8_t>(static_cast<std::uint16_t>(torque) >> 8)});
  }
  void cycle(std::uint16_t cw, const std::array<std::int16_t, kLegs>& torque) {
    for (int i = 0; i < kLegs; ++i) bus.inject(rpdo(static_cast<std::uint8_t>(i + 1), cw, torque[static_cast<std::size_t>(i)]));
    bus.inject(co::sync_frame());
    wall += kMs;
    sim->poll(wall);
  }
  void enable_all(const std::array<std::int16_t, kLegs>& torque) {
    bus.inject(co::nmt(co::NmtCommand::kStart, 0));
    sim->poll(wall);
    for (int i = 1; i <= kLegs; ++i) sdo_write(static_cast<std::uint8_t>(i), co::od::kModesOfOperation, 0, 10, 1);
    for (std::uint16_t cw : {co::controlword::kShutdown, co::controlword::kSwitchOn, co::controlword::kEnableOperation}) cycle(cw, torque);
    for (int i = 0; i < kLegs; ++i) ASSERT_EQ(sim->drive(i).power_state(), co::PowerState::kOperationEnabled) << "leg " << i + 1;
  }
  std::array<std::int16_t, kLegs> static_torque() const {
    const LegVec f = plant.dynamics().static_forces(platform.neutral);
    std::array<std::int16_t, kLegs> t{};
    const double fpp = DriveScaling{}.newtons_per_permille();
    for (int i = 0; i < kLegs; ++i) t[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(std::lround(f[i] / fpp));
    return t;
  }

  PlatformDescription platform;
  sim::Plant plant;
  FakeBus bus;
  std::array<can::Transport*, 1> buses{};
  std::unique_ptr<DriveSimulator> sim;
  std::int64_t wall = 1000 * kMs;
  bool real_time = false;
};

TEST_F(SimulatorTest, SixBootUpMessagesAtStart) {
  make();
  const auto out = bus.take();
  ASSERT_EQ(out.size(), 6u);
  for (int i = 0; i < kLegs; ++i) EXPECT_EQ(out[static_cast<std::size_t>(i)], Frame::make(0x701u + static_cast<std::uint32_t>(i), {0x00}));
}

TEST_F(SimulatorTest, SdoReadOfDeviceTypeIsAnswered) {
  make();
  bus.take();
  bus.inject(co::sdo_upload(4, 0x1000, 0));
  sim->poll(wall);
  const auto out = test::with_id(bus.take(), 0x584);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], Frame::make(0x584, {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));
}

TEST_F(SimulatorTest, EachSyncAnswersWithTpdo1PerDriveAndAdvancesThePlantOnePeriod) {
  make();
  enable_all(static_torque());
  bus.take();
  const double t0 = plant.time();
  cycle(co::controlword::kEnableOperation, static_torque());
  EXPECT_NEAR(plant.time() - t0, 1e-3, 1e-12);
  const auto out = bus.take();
  for (int i = 1; i <= kLegs; ++i) {
    EXPECT_EQ(test::with_id(out, 0x180u + static_cast<std::uint32_t>(i)).size(), 1u);
    EXPECT_EQ(test::with_id(out, 0x280u + static_cast<std::uint32_t>(i)).size(), 0u) << "TPDO2 only with velocity_pdo";
  }
  EXPECT_EQ(sim->counters().cycles, 4u);
}

TEST_F(SimulatorTest, TorqueScalingToPlantForce) {
  make();
  std::array<std::int16_t, kLegs> t = static_torque();
  enable_all(t);
  t[2] = 1500;
  cycle(co::controlword::kEnableOperation, t);
  EXPECT_NEAR(plant.force_command()[2], 1500 * DriveScaling{}.newtons_per_permille(), 1e-6);
  // 1500 x 0.1 % of 10 N m = 15 N m -> 15 * 2 pi 0.9 / 0.01 N.
  EXPECT_NEAR(plant.force_command()[2], 15.0 * 2.0 * M_PI * 0.9 / 0.01, 1e-6);
}

TEST_F(SimulatorTest, StaticCheckEnabledAtNeutralThePlatformStaysPut) {
  make();
  // Settled on the brakes first (they sag under the load; a platform still
  // moving when the torque takes over would drift on, nothing here closes a loop).
  bus.inject(co::nmt(co::NmtCommand::kStart, 0));
  for (int k = 0; k < 300; ++k) cycle(co::controlword::kDisableVoltage, {});
  enable_all(static_torque());
  const LegVec l0 = plant.leg_length();
  for (int k = 0; k < 200; ++k) cycle(co::controlword::kEnableOperation, static_torque());
  // 0.1 % torque steps are 5.7 N of force: over 0.2 s that leaves well under a millimetre.
  EXPECT_LT((plant.leg_length() - l0).cwiseAbs().maxCoeff(), 0.5e-3);
  // Feedback in TPDO1 matches the plant: position counts from hard_min.
  const auto out = test::with_id(bus.take(), 0x181);
  ASSERT_FALSE(out.empty());
  const auto counts = static_cast<std::int32_t>(co::get_le(&out.back().data[2], 4));
  EXPECT_NEAR(platform.limits.hard_min + counts / 13107200.0, plant.leg_length()[0], 1e-3);
}

TEST_F(SimulatorTest, DisabledTheBrakesHold) {
  make();
  const LegVec l0 = plant.leg_length();
  bus.inject(co::nmt(co::NmtCommand::kStart, 0));
  for (int k = 0; k < 1000; ++k) cycle(co::controlword::kDisableVoltage, {});
  // The brake is a 5e6 N/m spring about where it engaged: ~4 kN sag it by under a millimetre.
  EXPECT_LT((plant.leg_length() - l0).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_LT(plant.leg_velocity().cwiseAbs().maxCoeff(), 1e-3);
}

TEST_F(SimulatorTest, ScheduledDriveFaultSendsItsEmcyAtItsSimulatedTime) {
  FaultSpec f;
  f.kind = FaultSpec::Kind::kDriveFault;
  f.at = 0.010;
  f.leg = 2;
  f.arg = 0x3210;
  const std::array<FaultSpec, 1> faults{f};
  make(faults);
  enable_all(static_torque());
  bus.take();
  std::vector<Frame> emcy;
  int at_cycle = -1;
  for (int k = 0; k < 20 && emcy.empty(); ++k) {
    cycle(co::controlword::kEnableOperation, static_torque());
    emcy = test::with_id(bus.take(), 0x083);
    at_cycle = k;
  }
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0], Frame::make(0x083, {0x10, 0x32, 0x05, 0, 0, 0, 0, 0}));
  EXPECT_NEAR(sim->sim_time(), 0.011, 1.5e-3) << "cycle " << at_cycle;
  EXPECT_EQ(sim->counters().faults_raised, 1u);
  cycle(co::controlword::kEnableOperation, static_torque());
  EXPECT_EQ(sim->drive(2).power_state(), co::PowerState::kFault);
  EXPECT_EQ(sim->drive(2).mechanics(), Mechanics::kOff);  // the fault reaction: power off, on its brake
}

TEST_F(SimulatorTest, BusOffSendsAnErrorFrameOnTheUserSpaceBusThenSilence) {
  make();
  enable_all(static_torque());
  bus.take();
  FaultSpec f;
  f.kind = FaultSpec::Kind::kBusOff;
  f.leg = 0;
  sim->apply_fault(f);
  auto out = bus.take();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].is_error());
  EXPECT_EQ(out[0].id, can::err::kBusOff);
  EXPECT_TRUE(sim->bus_off(0));
  for (int k = 0; k < 50; ++k) cycle(co::controlword::kEnableOperation, static_torque());
  EXPECT_TRUE(bus.take().empty());
}

TEST_F(SimulatorTest, BusOffOnSocketCanIsSilenceOnly) {
  FakeBus can0("socketcan:vcan0");
  buses[0] = &can0;
  make();
  can0.take();
  FaultSpec f;
  f.kind = FaultSpec::Kind::kBusOff;
  sim->apply_fault(f);
  EXPECT_TRUE(can0.take().empty());
}

TEST_F(SimulatorTest, BusyTransportIsRetriedNotLost) {
  make();
  bus.take();
  bus.busy_next = 3;
  bus.inject(co::sdo_upload(1, 0x1000, 0));
  bus.inject(co::sdo_upload(2, 0x1000, 0));
  sim->poll(wall);
  EXPECT_EQ(sim->tx_pending(0), 2u);
  sim->poll(wall);  // still one refusal left
  sim->poll(wall);
  const auto out = bus.take();
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].id, 0x581u);
  EXPECT_EQ(out[1].id, 0x582u);
  EXPECT_EQ(sim->counters().tx_retries, 3u);
}

TEST_F(SimulatorTest, InRealTimeASkippedSyncSlotIsAPeriodThePlantMovesThrough) {
  real_time = true;
  make();
  enable_all(static_torque());
  const auto periods = [&](std::initializer_list<std::int64_t> gaps_us) {
    std::vector<long> n;
    for (const std::int64_t g : gaps_us) {
      const double t0 = plant.time();
      for (int i = 0; i < kLegs; ++i) bus.inject(rpdo(static_cast<std::uint8_t>(i + 1), co::controlword::kEnableOperation, 0));
      bus.inject(co::sync_frame());
      wall += g * 1000;
      sim->poll(wall);
      n.push_back(std::lround((plant.time() - t0) / 1e-3));
    }
    return n;
  };
  // On time; one slot left out; jitter (0.6 ms late, then on time again) is no skip.
  EXPECT_EQ(periods({1000, 1000, 2000, 1000, 1600, 400, 1000}), (std::vector<long>{1, 1, 2, 1, 1, 1, 1}));
  // The master paused (a second): at most four periods, then one per slot again.
  EXPECT_EQ(periods({1'000'000, 1000, 1000}), (std::vector<long>{4, 1, 1}));
  // Lockstep-fast SYNCs: one period each.
  EXPECT_EQ(periods({10, 10, 10}), (std::vector<long>{1, 1, 1}));
}

TEST_F(SimulatorTest, InLockstepEverySyncIsOnePeriodWhateverItsTiming) {
  make();
  enable_all(static_torque());
  for (const std::int64_t g_us : {1000, 2000, 5000, 10}) {
    const double t0 = plant.time();
    bus.inject(co::sync_frame());
    wall += g_us * 1000;
    sim->poll(wall);
    EXPECT_NEAR(plant.time() - t0, 1e-3, 1e-12) << "a SYNC " << g_us << " us after the previous one";
  }
}

TEST_F(SimulatorTest, HeartbeatsRunOnSimulatedTimeOnceSyncsFlow) {
  make();
  bus.inject(co::nmt(co::NmtCommand::kStart, 0));
  sim->poll(wall);
  bus.take();
  // A lockstep master: 100 SYNCs within 1 ms of wall time = 100 ms simulated.
  for (int k = 0; k < 100; ++k) {
    bus.inject(co::sync_frame());
    wall += 10'000;
    sim->poll(wall);
  }
  const auto hb = test::with_id(bus.take(), 0x701);
  EXPECT_EQ(hb.size(), 5u) << "20 ms heartbeats over 100 ms of simulated time";
}

TEST_F(SimulatorTest, HeartbeatsRunOnWallTimeBeforeTheFirstSyncAndAfterSyncsStop) {
  make();
  bus.take();
  for (int k = 0; k < 100; ++k) {  // 100 ms of wall time, no SYNC
    wall += kMs;
    sim->poll(wall);
  }
  EXPECT_EQ(test::with_id(bus.take(), 0x701).size(), 5u);
  bus.inject(co::sync_frame());
  sim->poll(wall);
  bus.take();
  // The master stops: the clock stands for idle_wall (2 s), then follows the wall clock again.
  for (int k = 0; k < 2000; ++k) {
    wall += kMs;
    sim->poll(wall);
  }
  EXPECT_TRUE(test::with_id(bus.take(), 0x701).empty());
  for (int k = 0; k < 100; ++k) {
    wall += kMs;
    sim->poll(wall);
  }
  const auto hb = test::with_id(bus.take(), 0x701);
  EXPECT_GE(hb.size(), 4u);
  EXPECT_LE(hb.size(), 6u);
}

struct TwoBusRig {
  explicit TwoBusRig(bool real_time) : p(reference_platform()), plant(p, sim::PlantConfig{}) {
    plant.reset_at_rest(p.neutral);
    SimulatorSettings s = settings_for(p);
    s.leg_bus = {0, 0, 0, 1, 1, 1};
    s.leg_node = {1, 2, 3, 1, 2, 3};
    s.real_time = real_time;
    sim = std::make_unique<DriveSimulator>(plant, s, buses);
    sim->start(0);
    EXPECT_EQ(a.take().size(), 3u);
    EXPECT_EQ(b.take().size(), 3u);
  }
  PlatformDescription p;
  sim::Plant plant;
  FakeBus a{"udp:/a"}, b{"udp:/b"};
  std::array<can::Transport*, 2> buses{&a, &b};
  std::unique_ptr<DriveSimulator> sim;
};

TEST(DriveSimulatorTwoBuses, ACycleWaitsForTheSyncOfEveryBus) {
  TwoBusRig r(false);
  DriveSimulator& sim = *r.sim;
  r.a.inject(co::sync_frame());
  sim.poll(kMs);
  EXPECT_EQ(sim.counters().cycles, 0u);
  EXPECT_TRUE(sim.sync_pending(0)) << "bus a's SYNC waits (its descriptor is not polled meanwhile)";
  EXPECT_FALSE(sim.sync_pending(1));
  r.b.inject(co::sync_frame());
  sim.poll(kMs);
  EXPECT_EQ(sim.counters().cycles, 1u);
  EXPECT_FALSE(sim.sync_pending(0));
}

// Lockstep: bus b's SYNC 300 ms (of wall time) after bus a's, as on a
// loaded machine, is still the same cycle: one cycle, one period on the drive
// clock. (A 20 ms rule ran bus a's alone, and the drive clock gained a
// period on the master's SYNC count each time.) Only a bus silent for
// idle_wall (2 s) no longer holds the other up.
TEST(DriveSimulatorTwoBuses, InLockstepALateSyncOnOneBusIsStillTheSameCycle) {
  TwoBusRig r(false);
  DriveSimulator& sim = *r.sim;
  r.a.inject(co::sync_frame());
  sim.poll(kMs);
  sim.poll(kMs + 300 * kMs);
  EXPECT_EQ(sim.counters().cycles, 0u);
  r.b.inject(co::sync_frame());
  sim.poll(kMs + 301 * kMs);
  EXPECT_EQ(sim.counters().cycles, 1u);
  EXPECT_NEAR(sim.sim_time(), 1e-3, 1e-12);
  // Bus b dead: bus a's SYNC runs alone after idle_wall.
  r.a.inject(co::sync_frame());
  sim.poll(400 * kMs);
  sim.poll(400 * kMs + 1900 * kMs);
  EXPECT_EQ(sim.counters().cycles, 1u);
  sim.poll(400 * kMs + 2100 * kMs);
  EXPECT_EQ(sim.counters().cycles, 2u);
}

TEST(DriveSimulatorTwoBuses, WithARealTimeMasterASyncWaitsTwentyMillisecondsForTheOthers) {
  TwoBusRig r(true);
  DriveSimulator& sim = *r.sim;
  r.a.inject(co::sync_frame());
  r.b.inject(co::sync_frame());
  sim.poll(kMs);
  EXPECT_EQ(sim.counters().cycles, 1u);
  r.a.inject(co::sync_frame());
  sim.poll(2 * kMs);
  sim.poll(2 * kMs + 15 * kMs);
  EXPECT_EQ(sim.counters().cycles, 1u);
  sim.poll(2 * kMs + 30 * kMs);
  EXPECT_EQ(sim.counters().cycles, 2u);
}

// ------------------------------------------------------------------ --fault parser

TEST(ParseFault, AcceptsEveryKind) {
  FaultSpec f;
  std::string why;
  ASSERT_TRUE(parse_fault("drop@1.5:3:0.2", f, why)) << why;
  EXPECT_EQ(f.kind, FaultSpec::Kind::kDrop);
  EXPECT_DOUBLE_EQ(f.at, 1.5);
  EXPECT_EQ(f.leg, 2);
  EXPECT_DOUBLE_EQ(f.arg, 0.2);
  ASSERT_TRUE(parse_fault("delay@2:6:3", f, why)) << why;
  EXPECT_EQ(f.kind, FaultSpec::Kind::kDelay);
  EXPECT_DOUBLE_EQ(f.arg, 3);
  ASSERT_TRUE(parse_fault("heartbeat-stop@4", f, why)) << why;
  EXPECT_EQ(f.leg, 0);
  ASSERT_TRUE(parse_fault("drive-fault@5:2", f, why)) << why;
  EXPECT_DOUBLE_EQ(f.arg, 0x2310);
  EXPECT_FALSE(f.persistent);
  ASSERT_TRUE(parse_fault("drive-fault@5:2:0x4310:persistent", f, why)) << why;
  EXPECT_DOUBLE_EQ(f.arg, 0x4310);
  EXPECT_TRUE(f.persistent);
  ASSERT_TRUE(parse_fault("silent@0:4", f, why)) << why;
  EXPECT_EQ(f.kind, FaultSpec::Kind::kSilent);
  ASSERT_TRUE(parse_fault("bus-off@3:1", f, why)) << why;
  EXPECT_EQ(f.kind, FaultSpec::Kind::kBusOff);
  ASSERT_TRUE(parse_fault("glitch@2:5", f, why)) << why;
  EXPECT_EQ(f.kind, FaultSpec::Kind::kGlitch);
  EXPECT_DOUBLE_EQ(f.arg, 0.02);
  ASSERT_TRUE(parse_fault("glitch@2:5:-0.5", f, why)) << why;
  EXPECT_DOUBLE_EQ(f.arg, -0.5);
  ASSERT_TRUE(parse_fault("seize@13.6:3", f, why)) << why;
  EXPECT_EQ(f.kind, FaultSpec::Kind::kSeize);
  EXPECT_EQ(f.leg, 2);
  ASSERT_TRUE(parse_fault("gain@2", f, why)) << why;
  EXPECT_EQ(f.kind, FaultSpec::Kind::kGain);
  EXPECT_EQ(f.leg, -1);  // every leg
  EXPECT_DOUBLE_EQ(f.arg, 8.0);
  ASSERT_TRUE(parse_fault("gain@2:4", f, why)) << why;
  EXPECT_EQ(f.leg, 3);
  EXPECT_DOUBLE_EQ(f.arg, 8.0);
  ASSERT_TRUE(parse_fault("gain@2:all:2.5", f, why)) << why;
  EXPECT_EQ(f.leg, -1);
  EXPECT_DOUBLE_EQ(f.arg, 2.5);
}

TEST(ParseFault, RejectsWithAPreciseReason) {
  FaultSpec f;
  std::string why;
  EXPECT_FALSE(parse_fault("drop", f, why));
  EXPECT_EQ(why, "expected KIND@SECONDS[:LEG][:ARG]");
  EXPECT_FALSE(parse_fault("melt@1", f, why));
  EXPECT_EQ(why, "unknown kind 'melt' (accepted: drop, delay, heartbeat-stop, drive-fault, silent, bus-off, glitch, seize, gain, "
                 "no-object, no-boot-up, slow-enable, drift, input, io-input, io-silent, undervoltage, brake-slip, dc-link)");
  EXPECT_FALSE(parse_fault("glitch@1:1:0", f, why));
  EXPECT_EQ(why, "glitch '0' must be metres, non-zero, |x| <= 10");
  EXPECT_FALSE(parse_fault("drop@x", f, why));
  EXPECT_EQ(why, "time 'x' is not a number of seconds >= 0");
  EXPECT_FALSE(parse_fault("drop@1:7", f, why));
  EXPECT_EQ(why, "leg '7' must be 1..6");
  EXPECT_FALSE(parse_fault("delay@1:1:0", f, why));
  EXPECT_EQ(why, "delay '0' must be a whole number of SYNC periods in 1..100");
  EXPECT_FALSE(parse_fault("drive-fault@1:1:0x10000", f, why));
  EXPECT_EQ(why, "EMCY code '0x10000' must be 0x0001..0xFFFF");
  EXPECT_FALSE(parse_fault("drive-fault@1:1:0x2310:sticky", f, why));
  EXPECT_EQ(why, "'sticky': the only flag after the EMCY code is 'persistent'");
  EXPECT_FALSE(parse_fault("silent@1:1:5", f, why));
  EXPECT_EQ(why, "too many fields for silent (silent@SECONDS[:LEG], no argument)");
  EXPECT_FALSE(parse_fault("seize@1:2:3", f, why));
  EXPECT_EQ(why, "too many fields for seize (seize@SECONDS[:LEG], no argument)");
  EXPECT_FALSE(parse_fault("seize@1:all", f, why));
  EXPECT_EQ(why, "leg 'all' must be 1..6");
  EXPECT_FALSE(parse_fault("gain@1:0", f, why));
  EXPECT_EQ(why, "leg '0' must be 1..6 or all");
  EXPECT_FALSE(parse_fault("gain@1:all:0", f, why));
  EXPECT_EQ(why, "gain factor '0' must be a number in (0, 100] (the motor makes it x the torque commanded; default 8)");
  EXPECT_FALSE(parse_fault("gain@1:all:1e3", f, why));
  EXPECT_EQ(why, "gain factor '1e3' must be a number in (0, 100] (the motor makes it x the torque commanded; default 8)");
  EXPECT_FALSE(parse_fault("gain@1:all:2:3", f, why));
  EXPECT_EQ(why, "too many fields for gain (gain@SECONDS[:LEG][:FACTOR])");
  EXPECT_FALSE(parse_fault("drop@1:1:-1", f, why));
  EXPECT_EQ(why, "drop duration '-1' must be seconds > 0");
}

}  // namespace
}  // namespace stewart::drive_sim
