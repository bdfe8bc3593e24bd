// The safety chain ([safety], runtime/safety.hpp) on the sim backend: each
// input role in each state it can change in, what the runtime does and what
// the drives are asked; the debounce and a silent source; the outputs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fixture.hpp"

#include "stewart/runtime/brake_test.hpp"
#include "stewart/runtime/config_loader.hpp"
#include "stewart/sim/sim_digital_io.hpp"

namespace stewart::runtime::test {
namespace {

using hal::DigitalSource;

// An emergency-stop chain's feedback (leg 1's drive, bit 31: "STO active",
// healthy low), a gate and a UPS relay on a CiA 401 module (healthy high:
// normally closed), an enable key on a GPIO line, leg 3's two limit switches.
enum Line { kEstop, kGate, kUps, kKey, kLimitLow, kLimitHigh, kLines };

daemon::DaemonConfig safety_config() {
  daemon::DaemonConfig c = sim_config();
  c.motion.engage_velocity = 0.25;
  c.motion.engage_acceleration = 1.0;
  c.motion.settle_time = 0.2;
  SafetyConfig& s = c.safety;
  auto drive = [](int leg, int bit) {
    DigitalSource d;
    d.kind = DigitalSource::Kind::kDrive;
    d.leg = leg;
    d.bit = static_cast<std::uint8_t>(bit);
    return d;
  };
  auto io = [](int bit) {
    DigitalSource d;
    d.kind = DigitalSource::Kind::kIoModule;
    d.node = 20;
    d.bit = static_cast<std::uint8_t>(bit);
    return d;
  };
  DigitalSource gpio;
  gpio.kind = DigitalSource::Kind::kGpio;
  gpio.chip = "gpiochip0";
  gpio.line = 4;
  s.inputs = {
      {"estop", SafetyRole::kEstopChain, drive(0, 31), false, 0.005},
      {"gate", SafetyRole::kInterlock, io(0), true, 0.005},
      {"ups", SafetyRole::kPower, io(1), true, 0.005},
      {"key", SafetyRole::kEnableKey, gpio, true, 0.005},
      {"leg3-lower", SafetyRole::kLimit, drive(2, 0), false, 0.002, 2, -1},
      {"leg3-upper", SafetyRole::kLimit, drive(2, 1), false, 0.002, 2, +1},
  };
  s.power_hold_time = 60.0;
  SafetyOutput beacon{"beacon", OutputRole::kMotionActive, io(0), true};
  SafetyOutput lamp{"fault-lamp", OutputRole::kFault, io(1), true};
  SafetyOutput ready{"ready", OutputRole::kReady, io(2), true};
  s.outputs = {beacon, lamp, ready};
  return c;
}

// A runtime on the plant with the safety lines healthy, stepped by hand.
struct Rig {
  explicit Rig(const daemon::DaemonConfig& cfg = safety_config())
      : config(cfg), plant(cfg.platform, cfg.sim), drives(plant), clock(plant), io(plant) {
    plant.reset_at_rest(cfg.platform.park);
    const auto in = cfg.safety.input_sources(), out = cfg.safety.output_sources();
    EXPECT_TRUE(io.configure(in, out).ok);
    for (int i = 0; i < static_cast<int>(cfg.safety.inputs.size()); ++i) heal(i);
    rt = std::make_unique<Runtime>(config, drives, nullptr, &io);
    EXPECT_TRUE(rt->error().empty()) << rt->error();
  }
  void heal(int i) { io.set_input(i, config.safety.inputs[static_cast<std::size_t>(i)].healthy_high); }
  void open(int i) { io.set_input(i, !config.safety.inputs[static_cast<std::size_t>(i)].healthy_high); }
  void cycles(int n) {
    for (int k = 0; k < n; ++k) {
      rt->cycle(clock.now_ns());
      clock.sleep_until(clock.now_ns() + 1'000'000);
    }
  }
  void post(OperatorCommand c) {
    rt->post(c);
    cycles(1);
  }
  // Cycles until the state is `s` (at most n); true when it got there.
  bool until(State s, int n) {
    for (int k = 0; k < n && rt->state() != s; ++k) cycles(1);
    return rt->state() == s;
  }
  bool tracking_after_engage() {
    post(OperatorCommand::kEngage);
    return until(State::kEngaged, 6000);
  }

  daemon::DaemonConfig config;
  sim::Plant plant;
  sim::SimActuators drives;
  sim::SimClock clock;
  sim::SimDigitalIo io;
  std::unique_ptr<Runtime> rt;
};

TEST(SafetyMonitor, AChangeCountsOnlyOnceItHeldForTheDebounceTime) {
  SafetyConfig c;
  c.inputs = {{"gate", SafetyRole::kInterlock, {}, true, 0.005}};
  SafetyMonitor m(c);
  std::array<hal::InputLevel, 1> l{hal::InputLevel{true, true, 0}};
  constexpr std::int64_t ms = 1'000'000;
  m.update(l, 0);
  EXPECT_TRUE(m.closed(0)) << "the first reading stands";
  l[0] = {true, false, 1 * ms};
  m.update(l, 1 * ms);
  EXPECT_TRUE(m.closed(0)) << "1 ms of open is a bounce";
  l[0] = {true, true, 2 * ms};
  m.update(l, 2 * ms);
  for (std::int64_t t = 3; t <= 7; ++t) {
    l[0] = {true, false, t * ms};
    m.update(l, t * ms);
  }
  EXPECT_TRUE(m.closed(0)) << "4 ms of open";
  l[0] = {true, false, 8 * ms};
  m.update(l, 8 * ms);
  EXPECT_FALSE(m.closed(0)) << "5 ms of open: open";
  EXPECT_EQ(m.opened_now(), 1u);
  EXPECT_EQ(m.first_open(SafetyRole::kInterlock), 0);
}

TEST(SafetyMonitor, ALineItsSourceStoppedConfirmingReadsOpen) {
  SafetyConfig c;
  c.input_timeout = 0.3;
  c.inputs = {{"estop", SafetyRole::kEstopChain, {}, false, 0.0}};
  SafetyMonitor m(c);
  constexpr std::int64_t ms = 1'000'000;
  std::array<hal::InputLevel, 1> l{hal::InputLevel{true, false, 0}};
  m.update(l, 0);
  ASSERT_TRUE(m.closed(0));
  m.update(l, 300 * ms);
  EXPECT_TRUE(m.closed(0)) << "confirmed 300 ms ago: still within input_timeout";
  m.update(l, 301 * ms);
  EXPECT_FALSE(m.closed(0)) << "stale";
  EXPECT_EQ(m.unknown_mask(), 1u);
  std::array<hal::InputLevel, 1> never{};
  SafetyMonitor fresh(c);
  fresh.update(never, 0);
  EXPECT_FALSE(fresh.closed(0)) << "never heard: open";
}

TEST(SafetyMonitor, ALineFirstHeardLateTakesItsFirstReadingAsIsWithoutDebounce) {
  SafetyConfig c;
  c.inputs = {{"estop", SafetyRole::kEstopChain, {}, false, 0.005}, {"gate", SafetyRole::kInterlock, {}, true, 0.005}};
  SafetyMonitor m(c);
  constexpr std::int64_t ms = 1'000'000;
  std::array<hal::InputLevel, 2> l{};  // both sources still booting
  for (std::int64_t t = 0; t < 3; ++t) m.update(l, t * ms);
  EXPECT_EQ(m.first_open(SafetyRole::kEstopChain), 0) << "not heard: open";
  EXPECT_EQ(m.first_open_heard(SafetyRole::kEstopChain), -1) << "but not heard, so nothing to latch";
  EXPECT_FALSE(m.all_heard());
  l[0] = {true, false, 3 * ms};  // the drive's first TPDO: chain closed
  l[1] = {true, false, 3 * ms};  // the module's first TPDO: gate open
  m.update(l, 3 * ms);
  EXPECT_TRUE(m.closed(0)) << "closed at once: a first reading has nothing to debounce";
  EXPECT_FALSE(m.closed(1));
  EXPECT_EQ(m.opened_now(), 0u) << "open from its first reading is not an opening edge";
  EXPECT_EQ(m.first_open_heard(SafetyRole::kInterlock), 1);
  EXPECT_TRUE(m.all_heard());
  l[0] = {true, true, 4 * ms};  // from now on a change is debounced
  m.update(l, 4 * ms);
  EXPECT_TRUE(m.closed(0));
}

TEST(Safety, AnEstopLineNotHeardYetRefusesEngageButLatchesNothing) {
  Rig r;
  r.io.silence(kEstop, true);  // leg 1's drive has not sent its 0x60FD yet
  r.cycles(20);
  EXPECT_EQ(r.rt->fault().fault, Fault::kNone) << "a line still booting is no emergency stop";
  r.post(OperatorCommand::kEngage);
  EXPECT_EQ(r.rt->state(), State::kParked);
  EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kEstopOpen);
  r.io.silence(kEstop, false);  // heard, closed
  r.cycles(1);
  EXPECT_EQ(r.rt->fault().fault, Fault::kNone);
  r.post(OperatorCommand::kEngage);
  EXPECT_EQ(r.rt->state(), State::kEngaging) << "closed from its first reading: no debounce wait";
  r.cycles(5);
  r.io.silence(kEstop, true);  // heard once, then silent: open
  r.cycles(400);
  EXPECT_EQ(r.rt->fault().fault, Fault::kEmergencyStop);
}

TEST(Safety, ParkedWithAPermissiveOpenEngageIsRefusedWithItsReason) {
  Rig r;
  r.cycles(5);
  for (int i : {kGate, kKey}) {
    r.open(i);
    r.cycles(10);
    r.post(OperatorCommand::kEngage);
    EXPECT_EQ(r.rt->state(), State::kParked);
    EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kInterlockOpen) << i;
    EXPECT_EQ(r.rt->last_refusal().code, static_cast<std::uint32_t>(i));
    EXPECT_EQ(r.rt->fault().fault, Fault::kNone) << "a permissive latches nothing";
    EXPECT_FALSE(r.io.output(2)) << "not ready";
    r.heal(i);
    r.cycles(10);
  }
  EXPECT_TRUE(r.io.output(2)) << "ready: parked, no fault, every permissive closed";
  r.post(OperatorCommand::kEngage);
  EXPECT_EQ(r.rt->state(), State::kEngaging);
  EXPECT_TRUE(r.io.output(0)) << "motion active";
}

TEST(Safety, AGateOpenedWhileEngagedParksTheBaseAndKeepsItParked) {
  Rig r;
  r.cycles(5);
  ASSERT_TRUE(r.tracking_after_engage());
  r.cycles(200);
  r.open(kGate);
  r.cycles(10);
  EXPECT_EQ(r.rt->state(), State::kParking) << "a park, stop category 2";
  EXPECT_EQ(r.rt->fault().fault, Fault::kNone);
  ASSERT_TRUE(r.until(State::kParked, 20000));
  r.post(OperatorCommand::kEngage);
  EXPECT_EQ(r.rt->state(), State::kParked) << "refused while the gate is open";
  EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kInterlockOpen);
  EXPECT_EQ(r.rt->counters().unwritten, 0u);
}

TEST(Safety, AGateOpenedWhileEngagingParksToo) {
  Rig r;
  r.cycles(5);
  r.post(OperatorCommand::kEngage);
  ASSERT_TRUE(r.until(State::kEngaging, 5));
  r.cycles(300);
  ASSERT_EQ(r.rt->state(), State::kEngaging);
  r.open(kKey);
  r.cycles(10);
  EXPECT_EQ(r.rt->state(), State::kParking);
  EXPECT_TRUE(r.until(State::kParked, 20000));
}

TEST(Safety, TheEmergencyStopChainDisablesTheDrivesInEveryMovingStateAndBlocksUntilClosedAndReset) {
  for (const State when : {State::kEngaging, State::kEngaged, State::kParking}) {
    Rig r;
    r.cycles(5);
    r.post(OperatorCommand::kEngage);
    if (when != State::kEngaging) {
      ASSERT_TRUE(r.until(State::kEngaged, 6000));
    }
    if (when == State::kParking) {
      r.post(OperatorCommand::kPark);
      r.cycles(200);
    } else {
      r.cycles(100);
    }
    ASSERT_EQ(r.rt->state(), when);
    r.open(kEstop);
    r.cycles(10);
    EXPECT_EQ(r.rt->fault().fault, Fault::kEmergencyStop) << to_string(when);
    EXPECT_EQ(r.rt->state(), State::kFaultHold);
    hal::Feedback fb;
    r.drives.read(fb);
    for (const auto& l : fb.leg) EXPECT_EQ(l.state, hal::DriveState::kDisabled) << "disabled (on the brakes), not quick-stopped";
    r.post(OperatorCommand::kReset);
    EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kEstopOpen);
    r.post(OperatorCommand::kEngage);
    EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kEstopOpen);
    r.heal(kEstop);
    r.cycles(20);
    EXPECT_EQ(r.rt->fault().fault, Fault::kEmergencyStop) << "closing the chain alone clears nothing";
    r.post(OperatorCommand::kReset);
    r.cycles(20);
    EXPECT_EQ(r.rt->fault().fault, Fault::kNone);
    EXPECT_EQ(r.rt->state(), State::kParked);
    EXPECT_EQ(r.rt->counters().unwritten, 0u);
  }
}

TEST(Safety, TheEmergencyStopReplacesTheDriveFaultItsTorqueOffCauses) {
  Rig r;
  r.cycles(5);
  ASSERT_TRUE(r.tracking_after_engage());
  r.drives.inject_drive_fault(0, 0x5441);  // STO: the drive faults first
  r.cycles(2);
  ASSERT_EQ(r.rt->fault().fault, Fault::kDriveFault);
  r.open(kEstop);
  r.cycles(10);
  EXPECT_EQ(r.rt->fault().fault, Fault::kEmergencyStop) << "the cause, not its consequence";
}

TEST(Safety, ALimitSwitchHoldsThePlatformByTheDrivesQuickStopAndNamesLegAndSide) {
  Rig r;
  r.cycles(5);
  ASSERT_TRUE(r.tracking_after_engage());
  r.cycles(100);
  r.open(kLimitHigh);
  r.cycles(5);
  EXPECT_EQ(r.rt->fault().fault, Fault::kLimitSwitch);
  EXPECT_EQ(r.rt->fault().leg, 2);
  EXPECT_EQ(r.rt->fault().code, (static_cast<std::uint32_t>(kLimitHigh) << 8) | 1u);
  EXPECT_EQ(r.rt->state(), State::kFaultHold);
  hal::Feedback fb;
  r.drives.read(fb);
  for (const auto& l : fb.leg) EXPECT_EQ(l.state, hal::DriveState::kQuickStop);
  r.post(OperatorCommand::kReset);
  r.cycles(250);
  EXPECT_EQ(r.rt->fault().fault, Fault::kLimitSwitch) << "the switch is still open: the cause remains";
}

TEST(Safety, MainsLostParksAtOnceAtTheEngageSpeedAndLatches) {
  Rig r;
  r.cycles(5);
  ASSERT_TRUE(r.tracking_after_engage());
  r.cycles(100);
  r.open(kUps);
  r.cycles(10);
  EXPECT_EQ(r.rt->fault().fault, Fault::kPowerLost);
  EXPECT_EQ(r.rt->state(), State::kParking) << "a park, not the slower safe stop";
  ASSERT_TRUE(r.until(State::kParked, 20000));
  EXPECT_LT(r.plant.time(), 60.0) << "within the UPS's hold time";
  r.post(OperatorCommand::kEngage);
  EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kPowerLost);
  EXPECT_TRUE(r.io.output(1)) << "the fault lamp";
}

TEST(Safety, ADriveReportingItsDcLinkLowParksAtOnceWithoutAPowerInput) {
  daemon::DaemonConfig c = safety_config();
  c.safety.inputs.clear();
  c.safety.outputs.clear();
  Rig r(c);
  r.cycles(5);
  ASSERT_TRUE(r.tracking_after_engage());
  r.cycles(100);
  r.drives.warn_undervoltage(2);
  r.cycles(3);  // the sensor's latency
  EXPECT_EQ(r.rt->fault().fault, Fault::kPowerLost);
  EXPECT_EQ(r.rt->fault().code, 0x102u) << "0x100 + leg 3";
  EXPECT_EQ(r.rt->state(), State::kParking) << "a park while the drives still hold, not the slower safe stop";
  ASSERT_TRUE(r.until(State::kParked, 20000));
  r.post(OperatorCommand::kEngage);
  EXPECT_EQ(r.rt->state(), State::kParked) << "latched";
  // A reset while the drive still reports its DC link low clears nothing
  // (as on CAN: the warning stays until the drive's EMCY 0000).
  r.post(OperatorCommand::kReset);
  r.cycles(300);
  EXPECT_EQ(r.rt->fault().fault, Fault::kPowerLost) << "the DC link is still low";
  r.post(OperatorCommand::kEngage);
  EXPECT_EQ(r.rt->state(), State::kParked);
  // The mains back: the reset clears it, and an engage is taken.
  r.drives.restore_power(2);
  r.cycles(5);
  r.post(OperatorCommand::kReset);
  r.cycles(300);
  EXPECT_EQ(r.rt->fault().fault, Fault::kNone);
  r.post(OperatorCommand::kEngage);
  EXPECT_EQ(r.rt->state(), State::kEngaging);
}

TEST(Safety, ASilentSourceIsAnOpenLine) {
  Rig r;
  r.cycles(5);
  ASSERT_TRUE(r.tracking_after_engage());
  r.io.silence(kGate, true);
  r.cycles(250);
  EXPECT_EQ(r.rt->state(), State::kEngaged) << "250 ms: within input_timeout";
  r.cycles(100);
  EXPECT_EQ(r.rt->state(), State::kParking) << "past input_timeout: the gate reads open";
  EXPECT_NE(r.rt->safety().unknown_mask() & (1u << kGate), 0u);
}

// Rescue lowering: after an emergency stop with the platform raised, the
// chain closed again, the loop lowers it to park slowly, every leg together.
TEST(Rescue, AfterAnEmergencyStopTheChainClosedTheLoopLowersThePlatformSlowlyToPark) {
  Rig r;
  r.cycles(5);
  ASSERT_TRUE(r.tracking_after_engage());
  r.cycles(100);
  r.open(kEstop);
  r.cycles(200);
  ASSERT_EQ(r.rt->state(), State::kFaultHold);
  r.post(OperatorCommand::kRescue);
  EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kEstopOpen) << "not while the chain is open";
  r.heal(kEstop);
  r.cycles(20);
  r.post(OperatorCommand::kRescue);
  ASSERT_EQ(r.rt->state(), State::kParking);
  EXPECT_EQ(r.rt->counters().rescues, 1u);
  const LegVec start = r.plant.leg_length();
  double fastest = 0.0, worst_spread = 0.0;
  LegVec before = r.plant.leg_length();
  for (int k = 0; k < 200000 && r.rt->state() != State::kParked; ++k) {
    r.cycles(1);
    const LegVec now = r.plant.leg_length();
    fastest = std::max(fastest, ((now - before) / 1e-3).cwiseAbs().maxCoeff());
    before = now;
    worst_spread = std::max(worst_spread, r.rt->record().eps[0]);
  }
  EXPECT_EQ(r.rt->state(), State::kParked);
  EXPECT_LT(fastest, 0.025) << "each leg at most about rescue_velocity (20 mm/s)";
  EXPECT_GT((start - r.plant.leg_length()).cwiseAbs().maxCoeff(), 0.1) << "it came down";
  EXPECT_LT((r.plant.pose().position - r.config.platform.park.position).norm(), 5e-3) << "to the park pose";
  EXPECT_EQ(r.rt->fault().fault, Fault::kEmergencyStop) << "still latched: a reset clears it, parked";
  EXPECT_EQ(r.rt->counters().unwritten, 0u);
  r.post(OperatorCommand::kReset);
  r.cycles(20);
  EXPECT_EQ(r.rt->fault().fault, Fault::kNone);
}

TEST(Rescue, IsRefusedWithItsReason) {
  {
    Rig r;
    r.cycles(5);
    r.post(OperatorCommand::kRescue);
    EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kNotHeld) << "parked: nothing to rescue";
  }
  {
    Rig r;
    r.cycles(5);
    ASSERT_TRUE(r.tracking_after_engage());
    r.drives.inject_drive_fault(3, 0x2310);
    r.cycles(300);
    ASSERT_EQ(r.rt->state(), State::kFaultHold);
    r.post(OperatorCommand::kRescue);
    EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kRescueUnsafe) << "a drive fault";
    EXPECT_NE(describe_refusal(OperatorCommand::kRescue, r.rt->last_refusal().reason, r.rt->last_refusal().leg,
                               r.rt->last_refusal().code)
                  .find("(drive-fault)"),
              std::string::npos);
  }
  {
    Rig r;
    r.cycles(5);
    ASSERT_TRUE(r.tracking_after_engage());
    r.drives.freeze_feedback(4, true);  // leg 5 goes stale, and stays so
    r.cycles(300);
    ASSERT_EQ(r.rt->fault().fault, Fault::kFeedbackStale);
    r.post(OperatorCommand::kRescue);
    EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kFeedbackUntrusted);
    EXPECT_EQ(r.rt->last_refusal().leg, 4);
    EXPECT_EQ(r.rt->state(), State::kFaultHold);
  }
}

TEST(Rescue, AStopHaltsItAtOnce) {
  Rig r;
  r.cycles(5);
  ASSERT_TRUE(r.tracking_after_engage());
  r.open(kEstop);
  r.cycles(200);
  r.heal(kEstop);
  r.cycles(20);
  r.post(OperatorCommand::kRescue);
  r.cycles(500);
  ASSERT_EQ(r.rt->state(), State::kParking);
  r.post(OperatorCommand::kStop);
  EXPECT_EQ(r.rt->state(), State::kFaultHold);
  r.cycles(3);  // the drives' state comes back with the feedback's one cycle of latency
  hal::Feedback fb;
  r.drives.read(fb);
  for (const auto& l : fb.leg) EXPECT_EQ(l.state, hal::DriveState::kQuickStop);
}

// The holding-brake test on the sim backend: brakes that hold pass; a worn
// one slips under the pull and fails the test, naming its leg; the drives get
// a command every cycle they are enabled; the record then refuses engage.
TEST(BrakeTest, HoldingBrakesPassAWornOneSlipsAndEngageIsRefusedAfterIt) {
  daemon::DaemonConfig cfg = sim_config();
  cfg.safety.brake_test_record = (std::filesystem::temp_directory_path() / "stewart-brake-test.toml").string();
  std::filesystem::remove(cfg.safety.brake_test_record);
  std::atomic<bool> stop{false};
  {
    sim::Plant plant(cfg.platform, cfg.sim);
    plant.reset_at_rest(cfg.platform.park);
    sim::SimActuators drives(plant);
    sim::SimClock clock(plant);
    const LegVec before = plant.leg_length();
    const BrakeTestReport r = run_brake_test(drives, clock, cfg, stop);
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_TRUE(r.pass) << r.text();
    for (const LegBrakeResult& l : r.legs) {
      EXPECT_TRUE(l.tested);
      EXPECT_GT(l.load, 1000.0);
      EXPECT_GT(l.pull_travel, l.push_travel) << "pulling loads the brake with the platform and the motor: 2.3 x, pushing 0.3 x";
    }
    EXPECT_LT((plant.leg_length() - before).cwiseAbs().maxCoeff(), 1e-3) << "back where it was, on the brakes";
    EXPECT_EQ(drives.output_counters().repeated, 0u) << "a command every cycle the drives were enabled";
    hal::Feedback fb;
    drives.read(fb);
    for (const auto& l : fb.leg) EXPECT_EQ(l.state, hal::DriveState::kDisabled);
  }
  sim::Plant plant(cfg.platform, cfg.sim);
  plant.reset_at_rest(cfg.platform.park);
  sim::SimActuators drives(plant);
  sim::SimClock clock(plant);
  drives.weaken_brake(3, 0.05);
  const BrakeTestReport r = run_brake_test(drives, clock, cfg, stop);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_FALSE(r.pass);
  EXPECT_TRUE(r.legs[2].pass);
  EXPECT_FALSE(r.legs[3].pass) << r.text();
  EXPECT_FALSE(r.legs[4].tested) << "the test ends at the brake that slipped";
  EXPECT_NE(r.text().find("leg 4: load"), std::string::npos);
  EXPECT_NE(r.text().find("SLIPS"), std::string::npos);
  {
    std::FILE* f = std::fopen(cfg.safety.brake_test_record.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(r.record("2026-12-25T00:00:00Z").c_str(), f);
    std::fclose(f);
  }
  std::string why;
  EXPECT_TRUE(brake_test_failed(cfg.safety.brake_test_record, why)) << why;
  // The runtime reads the record: engage refused.
  sim::Plant p2(cfg.platform, cfg.sim);
  p2.reset_at_rest(cfg.platform.park);
  sim::SimActuators d2(p2);
  sim::SimClock c2(p2);
  Runtime rt(cfg, d2, nullptr);
  for (int k = 0; k < 3; ++k) {
    rt.cycle(c2.now_ns());
    c2.sleep_until(c2.now_ns() + 1'000'000);
  }
  rt.post(OperatorCommand::kEngage);
  rt.cycle(c2.now_ns());
  EXPECT_EQ(rt.state(), State::kParked);
  EXPECT_EQ(rt.last_refusal().reason, CommandRefusal::kBrakeTestFailed);
  std::filesystem::remove(cfg.safety.brake_test_record);
}

// The brake test watches the safety lines: with the gate open nothing is
// enabled; the gate opening during the test ends it (the drives disabled,
// the brakes handed back) and the test counts as started and not passed
// (recorded "fail").
struct OpensAfter final : hal::DigitalIo {
  OpensAfter(sim::SimDigitalIo& lines, int after, int line, bool high)
      : io(lines), reads(after), input(line), healthy_high(high) {}
  hal::Result configure(std::span<const hal::DigitalSource> in, std::span<const hal::DigitalSource> out) override {
    return io.configure(in, out);
  }
  void read_inputs(std::span<hal::InputLevel> out) noexcept override {
    if (++count == reads) io.set_input(input, !healthy_high);
    io.read_inputs(out);
  }
  void write_outputs(std::span<const bool> levels) noexcept override { io.write_outputs(levels); }
  sim::SimDigitalIo& io;
  int reads, input;
  bool healthy_high;
  int count = 0;
};

// (The rig of the other tests resets its plant after its drives are built:
// their brakes would not hold where the test begins. Here the plant rests
// first, as stewartd's does.)
struct BrakeBench {
  BrakeBench() : config(safety_config()), plant(config.platform, config.sim), drives((plant.reset_at_rest(config.platform.park), plant)),
                 clock(plant), io(plant) {
    const auto in = config.safety.input_sources(), out = config.safety.output_sources();
    EXPECT_TRUE(io.configure(in, out).ok);
    for (int i = 0; i < static_cast<int>(config.safety.inputs.size()); ++i)
      io.set_input(i, config.safety.inputs[static_cast<std::size_t>(i)].healthy_high);
  }
  bool all_disabled() {
    hal::Feedback fb;
    drives.read(fb);
    return std::all_of(fb.leg.begin(), fb.leg.end(), [](const hal::LegFeedback& l) { return l.state == hal::DriveState::kDisabled; });
  }
  daemon::DaemonConfig config;
  sim::Plant plant;
  sim::SimActuators drives;
  sim::SimClock clock;
  sim::SimDigitalIo io;
};

TEST(BrakeTest, RunsOnlyWithTheSafetyLinesClosedAndEndsWhenOneOpens) {
  std::atomic<bool> stop{false};
  {
    BrakeBench b;
    const BrakeTestReport t = run_brake_test(b.drives, b.clock, b.config, stop, &b.io);
    EXPECT_TRUE(t.pass) << t.text();
  }
  {
    BrakeBench b;
    b.io.set_input(kGate, !b.config.safety.inputs[kGate].healthy_high);
    const BrakeTestReport t = run_brake_test(b.drives, b.clock, b.config, stop, &b.io);
    EXPECT_FALSE(t.started);
    EXPECT_NE(t.error.find("safety input 2 (gate, interlock) is open: close it first"), std::string::npos) << t.error;
    EXPECT_TRUE(b.all_disabled());
  }
  BrakeBench b;
  // Open after 2 s of cycles: the drives enabled, leg 1 being pushed.
  OpensAfter gate(b.io, 2000, kGate, b.config.safety.inputs[kGate].healthy_high);
  const BrakeTestReport t = run_brake_test(b.drives, b.clock, b.config, stop, &gate);
  EXPECT_TRUE(t.started);
  EXPECT_FALSE(t.pass);
  EXPECT_NE(t.error.find("safety input 2 (gate, interlock) is open during the test"), std::string::npos) << t.error;
  EXPECT_NE(t.text().find("brake test ended early"), std::string::npos) << t.text();
  EXPECT_NE(t.record("2026-12-25T00:00:00Z").find("result = \"fail\""), std::string::npos);
  EXPECT_TRUE(b.all_disabled());
}

// [safety] brake_test_every_parks: the record counts the parks since its
// test (stewartd raises it at each park); once it reaches N, engage is
// refused until a test passes; no record at all: due at once. The count is
// rewritten in place, the record's per-leg tables kept.
TEST(BrakeTest, IsDueAfterEveryNParksAndEngageIsRefusedUntilItPasses) {
  daemon::DaemonConfig cfg = sim_config();
  cfg.motion.engage_velocity = 0.25;
  cfg.motion.engage_acceleration = 1.0;
  cfg.motion.settle_time = 0.2;
  const std::string path = (std::filesystem::temp_directory_path() / ("stewart-brake-due-" + std::to_string(::getpid()) + ".toml")).string();
  std::filesystem::remove(path);
  cfg.safety.brake_test_record = path;
  cfg.safety.brake_test_every_parks = 2;
  {
    Rig none(cfg);
    none.cycles(3);
    none.post(OperatorCommand::kEngage);
    EXPECT_EQ(none.rt->state(), State::kParked);
    EXPECT_EQ(none.rt->last_refusal().reason, CommandRefusal::kBrakeTestDue);
    EXPECT_EQ(none.rt->last_refusal().code, kNoBrakeTest);
    EXPECT_NE(describe_refusal(OperatorCommand::kEngage, CommandRefusal::kBrakeTestDue, -1, kNoBrakeTest).find("none recorded"),
              std::string::npos);
  }
  EXPECT_NE(record_brake_test_parks(path, 1).find("no brake-test record"), std::string::npos);
  BrakeTestReport passed;
  passed.pass = true;
  for (auto& l : passed.legs) l.tested = l.pass = true;
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(passed.record("2026-12-25T00:00:00Z").c_str(), f);
    std::fclose(f);
  }
  EXPECT_EQ(brake_test_parks_since(path), 0);
  ASSERT_EQ(record_brake_test_parks(path, 1), "");
  EXPECT_EQ(brake_test_parks_since(path), 1);
  std::string why;
  EXPECT_FALSE(brake_test_failed(path, why)) << why;
  {
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("[leg6]"), std::string::npos) << text;
    EXPECT_EQ(text.find("parks_since = 0"), std::string::npos) << "the old count replaced: " << text;
  }
  // One park since the test, two allowed: this engage and park run; the next engage is refused.
  Rig r(cfg);
  r.cycles(3);
  ASSERT_TRUE(r.tracking_after_engage());
  EXPECT_EQ(r.rt->parks(), 0u);
  r.post(OperatorCommand::kPark);
  ASSERT_TRUE(r.until(State::kParked, 20000));
  EXPECT_EQ(r.rt->parks(), 1u);
  EXPECT_EQ(r.rt->brake_test_parks_since(), 1);
  r.post(OperatorCommand::kEngage);
  EXPECT_EQ(r.rt->state(), State::kParked);
  EXPECT_EQ(r.rt->last_refusal().reason, CommandRefusal::kBrakeTestDue);
  EXPECT_EQ(r.rt->last_refusal().code, 2u);
  EXPECT_NE(describe_refusal(OperatorCommand::kEngage, CommandRefusal::kBrakeTestDue, -1, 2).find("2 parks since the last"),
            std::string::npos);
  // A park that could not be counted (stewartd's writer failed): refused from then on.
  {
    ASSERT_EQ(record_brake_test_parks(path, 0), "");
    Rig lost(cfg);
    lost.cycles(3);
    lost.rt->park_count_lost();
    lost.post(OperatorCommand::kEngage);
    EXPECT_EQ(lost.rt->state(), State::kParked);
    EXPECT_EQ(lost.rt->last_refusal().reason, CommandRefusal::kBrakeTestDue);
    EXPECT_EQ(lost.rt->last_refusal().code, kParkCountLost);
  }
  // A record cut off or emptied (a power cut mid-write) says neither pass
  // nor a count: failed, and due.
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fclose(f);
  }
  EXPECT_TRUE(brake_test_failed(path, why)) << why;
  ASSERT_EQ(write_brake_test_file(path, "result = \"pass\"\nparks_since = x\n"), "");
  EXPECT_FALSE(brake_test_failed(path, why)) << why;
  EXPECT_EQ(brake_test_parks_since(path), -1) << "a count that does not read as one: due";
  std::filesystem::remove(path);
}

TEST(Safety, ConfiguredLinesWithoutABackendToServeThemAreAnError) {
  const daemon::DaemonConfig cfg = safety_config();
  sim::Plant plant(cfg.platform, cfg.sim);
  sim::SimActuators drives(plant);
  Runtime rt(cfg, drives, nullptr, nullptr);
  EXPECT_NE(rt.error().find("[safety] names 6 input(s) and 3 output(s), but no backend serves safety lines"), std::string::npos)
      << rt.error();
}

}  // namespace
}  // namespace stewart::runtime::test
