// The cyclic path: enable sequence, drive faults and the fault-reset edge,
// heartbeat and bus faults as link faults, back-pressure, the SYNC delay.
#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

#include <gtest/gtest.h>

#include "rig.hpp"
#include "stewart/drives/sdo_client.hpp"

namespace stewart::test {
namespace {

using canopen::PowerState;

struct Booted : ::testing::Test {
  Booted() : Booted(1) {}
  explicit Booted(int buses) : rig(buses) {
    const hal::Result r = rig.act->boot();
    EXPECT_TRUE(r.ok) << r.message;
    for (auto* b : rig.bus) b->log.clear();
  }
  bool all(hal::DriveState s) const {
    for (const auto& l : rig.fb.leg)
      if (l.state != s) return false;
    return true;
  }
  Rig rig;
};

TEST_F(Booted, EnableStepsThroughTheControlwordsInAFewCycles) {
  rig.idle_cycle();
  EXPECT_TRUE(all(hal::DriveState::kDisabled));
  ASSERT_TRUE(rig.act->request_enable().ok());
  int cycles = 0;
  // While it waits for kEnabled the runtime writes the hold every cycle
  // (the output contract); the sequencer's controlwords go out with it.
  hal::Command hold;
  hold.force.fill(2000.0);
  while (!all(hal::DriveState::kEnabled) && cycles < 20) {
    rig.cycle(hold);
    ++cycles;
  }
  EXPECT_TRUE(all(hal::DriveState::kEnabled));
  EXPECT_LE(cycles, 5);
  // Shutdown -> Switch on -> Enable operation, each applied once at a SYNC.
  const auto& cw = rig.controlwords(2);
  std::vector<std::uint16_t> distinct;
  for (const auto c : cw)
    if (distinct.empty() || distinct.back() != c) distinct.push_back(c);
  EXPECT_EQ(distinct, (std::vector<std::uint16_t>{0x0000, 0x0006, 0x0007, 0x000F}));
}

TEST_F(Booted, TorqueOnlyWhileEnabledAndOneCycleLate) {
  hal::Command cmd;
  cmd.force.fill(1000.0);
  rig.cycle(cmd);
  EXPECT_EQ(rig.drive(0).target_torque(), 0) << "no torque to a disabled drive";
  ASSERT_TRUE(rig.act->request_enable().ok());
  for (int i = 0; i < 6; ++i) rig.cycle(cmd);
  const canopen::DriveScaling sc{};
  const int p = sc.force_to_permille(1000.0);
  EXPECT_EQ(rig.drive(0).target_torque(), p);
  // The drive applied it at the last SYNC; its torque reading comes back in the next read.
  rig.act->read(rig.fb);
  EXPECT_NEAR(rig.fb.leg[0].force, 1000.0, sc.newtons_per_permille());
}

TEST_F(Booted, NonFiniteForceSendsZero) {
  ASSERT_TRUE(rig.act->request_enable().ok());
  for (int i = 0; i < 6; ++i) rig.cycle();
  hal::Command cmd;
  cmd.force.fill(std::numeric_limits<double>::quiet_NaN());
  cmd.force[1] = 1e9;
  rig.cycle(cmd);
  EXPECT_EQ(rig.drive(0).target_torque(), 0);
  EXPECT_EQ(rig.drive(1).target_torque(), 3000) << "saturated to max_torque_permille";
}

TEST_F(Booted, DriveFaultShowsItsEmcyCodeAndResetIsAnEdge) {
  ASSERT_TRUE(rig.act->request_enable().ok());
  for (int i = 0; i < 6; ++i) rig.cycle();
  ASSERT_TRUE(all(hal::DriveState::kEnabled));
  rig.drive(2).raise_fault(0x2310, false);  // leg 2: overcurrent
  rig.cycle();
  rig.cycle();
  EXPECT_EQ(rig.fb.leg[2].state, hal::DriveState::kFault);
  EXPECT_EQ(rig.fb.leg[2].fault_code, 0x2310);
  EXPECT_EQ(rig.fb.leg[1].state, hal::DriveState::kEnabled);
  EXPECT_FALSE(rig.act->request_enable().ok());
  EXPECT_EQ(rig.act->counters(0).emcys, 1u);

  rig.act->disable();
  rig.controlwords(2).clear();
  ASSERT_TRUE(rig.act->request_fault_reset().ok());
  for (int i = 0; i < 4; ++i) rig.cycle();
  const auto& cw = rig.controlwords(2);
  ASSERT_GE(cw.size(), 2u);
  EXPECT_EQ(cw[0], 0x0000) << "bit 7 clear first";
  EXPECT_EQ(cw[1], 0x0080) << "then the rising edge";
  EXPECT_EQ(rig.fb.leg[2].state, hal::DriveState::kDisabled);
  EXPECT_EQ(rig.fb.leg[2].fault_code, 0);
  EXPECT_TRUE(rig.act->request_enable().ok());
}

// An EMCY with an error code on a drive's EMCY id (from the drive, or any
// other sender) is a fault on that leg even while the statusword still says
// operation enabled; EMCY 0x0000 (error reset) or an operator reset clears it.
TEST_F(Booted, ForeignEmcyIsAFaultUntilErrorResetOrOperatorReset) {
  ASSERT_TRUE(rig.act->request_enable().ok());
  for (int i = 0; i < 6; ++i) rig.cycle();
  ASSERT_TRUE(all(hal::DriveState::kEnabled));
  canopen::Emcy e;
  e.code = 0x4310;  // temperature
  rig.bus[0]->deliver(canopen::emcy(2, e));
  rig.cycle();
  EXPECT_EQ(rig.fb.leg[1].state, hal::DriveState::kFault);
  EXPECT_EQ(rig.fb.leg[1].fault_code, 0x4310);
  EXPECT_EQ(rig.fb.leg[0].state, hal::DriveState::kEnabled);
  EXPECT_FALSE(rig.act->request_enable().ok());
  rig.bus[0]->deliver(canopen::emcy(2, canopen::Emcy{}));  // error reset
  rig.cycle();
  EXPECT_EQ(rig.fb.leg[1].state, hal::DriveState::kEnabled);

  rig.bus[0]->deliver(canopen::emcy(2, e));
  rig.cycle();
  ASSERT_EQ(rig.fb.leg[1].state, hal::DriveState::kFault);
  ASSERT_TRUE(rig.act->request_fault_reset().ok());
  rig.cycle();
  EXPECT_NE(rig.fb.leg[1].state, hal::DriveState::kFault);
}

// EMCY 0x3220 (DC link undervoltage: the mains gone, a UPS running down)
// from a drive that stays operation enabled is a power warning, not a drive
// fault: the leg stays kEnabled (the runtime parks while the DC link still
// holds), fault_code says which, until EMCY 0x0000. A fault that latched
// before keeps its code; a drive that faults on it is a fault as any other.
TEST_F(Booted, ADcLinkUndervoltageEmcyIsAPowerWarningNotAFault) {
  ASSERT_TRUE(rig.act->request_enable().ok());
  for (int i = 0; i < 6; ++i) rig.cycle();
  ASSERT_TRUE(all(hal::DriveState::kEnabled));
  canopen::Emcy e;
  e.code = 0x3220;
  e.error_register = 0x05;  // generic + voltage
  rig.bus[0]->deliver(canopen::emcy(3, e));
  rig.cycle();
  EXPECT_EQ(rig.fb.leg[2].state, hal::DriveState::kEnabled);
  EXPECT_TRUE(rig.fb.leg[2].power_warning);
  EXPECT_EQ(rig.fb.leg[2].fault_code, 0x3220);
  EXPECT_FALSE(rig.fb.leg[1].power_warning);
  EXPECT_EQ(rig.act->counters(0).emcys, 1u);
  for (int i = 0; i < 50; ++i) rig.cycle();
  EXPECT_TRUE(rig.fb.leg[2].power_warning) << "until the drive says it is gone";
  EXPECT_EQ(rig.fb.leg[2].state, hal::DriveState::kEnabled);
  rig.bus[0]->deliver(canopen::emcy(3, canopen::Emcy{}));
  rig.cycle();
  EXPECT_FALSE(rig.fb.leg[2].power_warning);
  EXPECT_EQ(rig.fb.leg[2].fault_code, 0);

  // A fault first, then the warning: the fault's code stays the one shown.
  e.code = 0x4310;
  rig.bus[0]->deliver(canopen::emcy(2, e));
  e.code = 0x3220;
  rig.bus[0]->deliver(canopen::emcy(2, e));
  rig.cycle();
  EXPECT_EQ(rig.fb.leg[1].state, hal::DriveState::kFault);
  EXPECT_EQ(rig.fb.leg[1].fault_code, 0x4310);
  EXPECT_TRUE(rig.fb.leg[1].power_warning);

  // A drive that faults on its undervoltage: its statusword says fault.
  rig.drive(4).raise_fault(0x3220, false);
  rig.cycle();
  rig.cycle();
  EXPECT_EQ(rig.fb.leg[4].state, hal::DriveState::kFault);
  EXPECT_EQ(rig.fb.leg[4].fault_code, 0x3220);
  EXPECT_TRUE(rig.fb.leg[4].power_warning);
}

// [can.drive] dc_link_min: the DC-link voltage 0x6079, read at boot and
// then in TPDO4 every 100 SYNCs (at 1 kHz), a power warning below the
// minimum (with no EMCY from the drive) until back above 1.05 x it; the
// leg stays enabled (the runtime parks while the DC link holds). A drive
// without 0x6079 is refused at boot, naming the object and the way out.
TEST(DcLink, A0x6079BelowTheMinimumIsAPowerWarningUntilItIsBackAboveItsHysteresis) {
  drives::MasterOptions o = Rig::default_options();
  o.dc_link_min = 450.0;
  Rig rig(1, o);
  const hal::Result booted = rig.act->boot();
  ASSERT_TRUE(booted.ok) << booted.message;
  EXPECT_EQ(drives::dc_link_every(1000.0), 100);
  EXPECT_EQ(drives::dc_link_every(250.0), 25);
  EXPECT_EQ(drives::dc_link_every(5.0), 1);
  // TPDO4 on every drive: one per 100 SYNCs.
  int tpdo4 = 0;
  rig.bus[0]->rewrite_in = [&](can::Frame& f) {
    if (f.id == canopen::tpdo_id(4, 3)) ++tpdo4;
  };
  ASSERT_TRUE(rig.act->request_enable().ok());
  for (int i = 0; i < 300; ++i) rig.cycle();
  EXPECT_EQ(tpdo4, 3) << "300 SYNCs";
  for (const auto& l : rig.fb.leg) {
    EXPECT_EQ(l.state, hal::DriveState::kEnabled);
    EXPECT_FALSE(l.power_warning) << "560 V";
  }
  // Leg 3's DC link sags to 300 V: a warning within one TPDO4 period.
  rig.drive(2).set_dc_link(300.0);
  int took = 0;
  while (!rig.fb.leg[2].power_warning && took < 200) {
    rig.cycle();
    ++took;
  }
  EXPECT_TRUE(rig.fb.leg[2].power_warning);
  EXPECT_LE(took, 101);
  EXPECT_EQ(rig.fb.leg[2].fault_code, 0x3220);
  EXPECT_EQ(rig.fb.leg[2].state, hal::DriveState::kEnabled);
  EXPECT_FALSE(rig.fb.leg[1].power_warning);
  // Back to 460 V: above the minimum, below 1.05 x it: still a warning.
  rig.drive(2).set_dc_link(460.0);
  for (int i = 0; i < 250; ++i) rig.cycle();
  EXPECT_TRUE(rig.fb.leg[2].power_warning) << "460 V < 1.05 x 450 V";
  rig.drive(2).set_dc_link(480.0);
  for (int i = 0; i < 250; ++i) rig.cycle();
  EXPECT_FALSE(rig.fb.leg[2].power_warning);
  EXPECT_EQ(rig.fb.leg[2].fault_code, 0);
}

TEST(DcLink, ALowDcLinkAtBootIsAWarningFromTheFirstCycleAndADriveWithout0x6079IsRefused) {
  drives::MasterOptions o = Rig::default_options();
  o.dc_link_min = 450.0;
  {
    Rig rig(1, o, {}, [](int leg, drive_sim::DriveSettings& d) {
      if (leg == 4) d.dc_link = 200.0;
    });
    const hal::Result booted = rig.act->boot();
    ASSERT_TRUE(booted.ok) << booted.message;
    rig.idle_cycle();
    EXPECT_TRUE(rig.fb.leg[4].power_warning);
    EXPECT_FALSE(rig.fb.leg[0].power_warning);
  }
  Rig rig(1, o, [](Rig& r) {
    r.drive(1).refuse_object(canopen::od::kDcLinkVoltage, drive_sim::SimulatedDrive::kAnySub, canopen::abort::kNoObject);
  });
  const hal::Result booted = rig.act->boot();
  ASSERT_FALSE(booted.ok);
  EXPECT_NE(booted.message.find("leg 2"), std::string::npos) << booted.message;
  EXPECT_NE(booted.message.find("0x6079"), std::string::npos) << booted.message;
  EXPECT_NE(booted.message.find("dc_link_min = 0"), std::string::npos) << booted.message;
}

TEST_F(Booted, QuickStopAndDisable) {
  ASSERT_TRUE(rig.act->request_enable().ok());
  for (int i = 0; i < 6; ++i) rig.cycle();
  rig.act->quick_stop();
  rig.cycle();
  rig.cycle();
  EXPECT_TRUE(all(hal::DriveState::kQuickStop));
  rig.act->disable();
  rig.cycle();
  rig.cycle();
  EXPECT_TRUE(all(hal::DriveState::kDisabled));
}

// The target torque goes out with the "enable operation" controlword: the
// drive takes it at the SYNC it enables at, so its leg is held from that
// cycle on (the master learns of the new state only one TPDO later).
TEST_F(Booted, TheTorqueGoesOutWithTheEnableOperationControlword) {
  hal::Command cmd;
  cmd.force.fill(1000.0);
  ASSERT_TRUE(rig.act->request_enable().ok());
  for (int i = 0; i < 6; ++i) rig.cycle(cmd);
  const int want = canopen::DriveScaling{}.force_to_permille(1000.0);
  bool seen = false;
  for (const Frame& f : rig.bus[0]->log) {
    if (f.id != canopen::rpdo_id(1, 1) || f.len < 4) continue;
    const auto cw = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
    const auto torque = static_cast<std::int16_t>(f.data[2] | (f.data[3] << 8));
    if (cw == canopen::controlword::kEnableOperation) {
      EXPECT_EQ(torque, want) << "the first RPDO1 with 0x000F";
      seen = true;
      break;
    }
    EXPECT_EQ(torque, 0) << "no torque before the enable (controlword 0x" << std::hex << cw << ")";
  }
  EXPECT_TRUE(seen);
}

TEST_F(Booted, HeartbeatTimeoutIsALinkFaultOfThatLegOnly) {
  rig.drive(4).stop_heartbeat();
  for (int i = 0; i < 100; ++i) rig.cycle();  // 100 ms, timeout 60 ms
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(rig.fb.leg[static_cast<std::size_t>(i)].link, i == 4 ? hal::LinkFault::kHeartbeatLost : hal::LinkFault::kNone) << i;
  EXPECT_EQ(rig.act->counters(0).heartbeats_lost, 1u);
  EXPECT_FALSE(rig.act->request_enable().ok());
  // Back: a reset clears it.
  rig.drive(4).stop_heartbeat(false);
  for (int i = 0; i < 25; ++i) rig.cycle();
  ASSERT_TRUE(rig.act->request_fault_reset().ok());
  rig.cycle();
  EXPECT_EQ(rig.fb.leg[4].link, hal::LinkFault::kNone);
}

struct TwoBuses : Booted {
  TwoBuses() : Booted(2) {}
};

TEST_F(TwoBuses, BusOffIsALinkFaultOnThatBusOnly) {
  rig.cycle();
  Frame e;
  e.flags = Frame::kError;
  e.id = can::err::kBusOff;
  e.len = 8;
  rig.bus[1]->deliver(e);
  rig.cycle();
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(rig.fb.leg[static_cast<std::size_t>(i)].link, i >= 3 ? hal::LinkFault::kBusOff : hal::LinkFault::kNone) << i;
  EXPECT_EQ(rig.act->counters(1).bus_off, 1u);
  EXPECT_EQ(rig.act->counters(0).bus_off, 0u);
}

TEST_F(TwoBuses, ErrorPassiveIsALinkFault) {
  rig.cycle();
  Frame e;
  e.flags = Frame::kError;
  e.id = can::err::kController;
  e.len = 8;
  e.data[1] = can::err::kCtrlTxPassive;
  rig.bus[0]->deliver(e);
  rig.cycle();
  EXPECT_EQ(rig.fb.leg[0].link, hal::LinkFault::kErrorPassive);
  EXPECT_EQ(rig.fb.leg[5].link, hal::LinkFault::kNone);
  // A warning alone is not a fault.
  e.data[1] = can::err::kCtrlRxWarning;
  rig.bus[1]->deliver(e);
  rig.cycle();
  EXPECT_EQ(rig.fb.leg[5].link, hal::LinkFault::kNone);
}

TEST_F(Booted, BusyTransmitQueueIsCountedNotRetried) {
  rig.cycle();
  rig.bus[0]->busy_left = 3;  // three RPDOs refused with ENOBUFS
  const std::size_t sent_before = rig.bus[0]->log.size();
  rig.cycle();
  EXPECT_EQ(rig.bus[0]->busy_calls, 3) << "each refused frame tried once";
  EXPECT_EQ(rig.bus[0]->log.size() - sent_before, 3u + 1u + 0u) << "the other 3 RPDOs and the SYNC";
  EXPECT_EQ(rig.act->counters(0).busy, 3u);
  // The drives answered the SYNC anyway.
  rig.cycle();
  for (const auto& l : rig.fb.leg) EXPECT_EQ(l.state, hal::DriveState::kDisabled);
}

TEST_F(Booted, FeedbackIsStampedWithItsSyncAndVelocityDerived) {
  rig.cycle();
  const std::int64_t sync_time = rig.clock.now - 1'000'000;  // the last write's SYNC
  rig.move_counts(0, 131);  // per cycle
  rig.cycle();
  rig.move_counts(0, 131);
  rig.cycle();
  EXPECT_EQ(rig.fb.leg[0].stamp_ns, sync_time + 1'000'000);
  EXPECT_GT(rig.fb.leg[0].sequence, 2u);
  // The velocity observer (tests/can_drives/velocity_test.cpp) has settled
  // on the ramp within 60 samples: exact, the counts are whole.
  for (int k = 0; k < 60; ++k) {
    rig.move_counts(0, 131);
    rig.cycle();
  }
  EXPECT_NEAR(rig.fb.leg[0].velocity, 131 / 13107200.0 / 1e-3, 1e-9);
}

TEST_F(Booted, VelocityFromPositionsLagsConstantAccelerationByTheObserversLag) {
  // counts(k) = 50 k^2: the velocity at sample k is 100 k counts per cycle;
  // the observer reads a (alpha/beta - 1/2) T behind it (2.176 T at 125 Hz).
  for (int k = 0; k < 100; ++k) {
    rig.set_counts(0, 1000 + 50 * k * k);
    rig.cycle();
  }
  // The last read saw the sample with k = 98 (one cycle behind the drive).
  const double r = std::exp(-2.0 * std::numbers::pi * 250.0 * 1e-3);  // the default bandwidth, a quarter of the rate
  const double alpha = 1.0 - r * r, beta = (1.0 - r) * (1.0 - r);
  const double counts_per_s2 = 100.0 / 1e-6;
  const double expect = (100.0 * 98 / 1e-3 - counts_per_s2 * 1e-3 * (alpha / beta - 0.5)) / 13107200.0;
  EXPECT_NEAR(rig.fb.leg[0].velocity, expect, 1e-9);
}

TEST_F(Booted, LockstepWaitReturnsWhenEveryDriveAnswered) {
  rig.cycle();
  EXPECT_TRUE(rig.act->wait_for_answers(1'000'000));
  rig.drive(3).go_silent();
  rig.cycle();
  const std::int64_t t0 = drives::wall_ns();
  EXPECT_FALSE(rig.act->wait_for_answers(2'000'000));
  EXPECT_GE(drives::wall_ns() - t0, 2'000'000);
  // Still waited for a few SYNCs (a drive late once must not fall behind)...
  rig.cycle();
  EXPECT_FALSE(rig.act->wait_for_answers(1'000'000));
  // ...but silent for ten: no longer (its feedback is stale by then), so the
  // lockstep loop does not crawl at the timeout.
  for (int k = 0; k < 10; ++k) rig.cycle();
  EXPECT_TRUE(rig.act->wait_for_answers(2'000'000));
  // It answers again: waited for again.
  rig.drive(3).go_silent(false);
  rig.cycle();
  rig.cycle();
  EXPECT_TRUE(rig.act->wait_for_answers(2'000'000));
  rig.drive(3).go_silent();
  rig.cycle();
  EXPECT_FALSE(rig.act->wait_for_answers(2'000'000));
}

// Lockstep: the loop's clock is the SYNC count, and the drives count theirs
// in SYNCs too, so a heartbeat is late after heartbeat_timeout_ms (60) of
// SYNCs whatever the wall clock did meanwhile. The test spends 200 ms of wall
// time on purpose: a loaded machine, 5 ms of wall time per 1 ms SYNC.
TEST(Lockstep, AHeartbeatIsJudgedInSyncsWhateverTheWallClockDoes) {
  drives::MasterOptions o = Rig::default_options();
  o.lockstep = true;
  Rig rig(1, o);
  const hal::Result r = rig.act->boot();
  ASSERT_TRUE(r.ok) << r.message;
  for (int i = 0; i < 40; ++i) {
    rig.cycle();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (const auto& l : rig.fb.leg) EXPECT_EQ(l.link, hal::LinkFault::kNone) << "heartbeats every 20 SYNCs are on time";
  // A fast machine: leg 5's heartbeat stops; late 60 SYNCs after its last
  // one (at most 20 before the stop), in far less than 60 ms of wall time.
  rig.drive(4).stop_heartbeat();
  int n = 0;
  while (rig.fb.leg[4].link != hal::LinkFault::kHeartbeatLost && n < 200) {
    rig.cycle();
    ++n;
  }
  EXPECT_GE(n, 40);
  EXPECT_LE(n, 62);
}

TEST_F(Booted, MissingTpdosLeaveTheStampOld) {
  rig.cycle();
  rig.drive(1).go_silent();
  for (int i = 0; i < 10; ++i) rig.cycle();
  EXPECT_GE(rig.clock.now - rig.fb.leg[1].stamp_ns, 9'000'000);
  EXPECT_LE(rig.clock.now - rig.fb.leg[0].stamp_ns, 2'000'000);
  EXPECT_GE(rig.act->counters(0).tpdo_missing, 9u);
}

TEST_F(Booted, EveryCycleHasOneSyncWithOrWithoutWrite) {
  for (int i = 0; i < 10; ++i) (i % 3 == 0) ? rig.idle_cycle() : rig.cycle();
  rig.act->end_cycle();  // outside a cycle: nothing
  int syncs = 0, rpdos = 0;
  for (const Frame& f : rig.bus[0]->log) {
    syncs += canopen::is_sync(f) ? 1 : 0;
    rpdos += canopen::classify(f.id).kind == canopen::CobKind::kRpdo ? 1 : 0;
  }
  EXPECT_EQ(syncs, 10);
  EXPECT_EQ(rpdos, 60);
  EXPECT_EQ(rig.drive(0).target_torque(), 0);
}

// The output contract (hal/actuators.hpp), on the master: a commanded cycle
// without write() sends the last command again (counted), a second one in a
// row quick-stops every drive; a drive that is not commanded gets no torque
// and nothing is counted.
TEST_F(Booted, ACommandedCycleWithoutAWriteRepeatsTheLastCommandThenQuickStops) {
  for (int i = 0; i < 5; ++i) rig.idle_cycle();
  EXPECT_EQ(rig.act->output_counters().repeated, 0u) << "parked: nothing is commanded";
  ASSERT_TRUE(rig.act->request_enable().ok());
  hal::Command cmd;
  cmd.force.fill(1500.0);
  for (int i = 0; i < 8; ++i) rig.cycle(cmd);
  ASSERT_TRUE(all(hal::DriveState::kEnabled));
  const canopen::DriveScaling sc{};
  const int p = sc.force_to_permille(1500.0);
  ASSERT_EQ(rig.drive(3).target_torque(), p);
  rig.idle_cycle();  // the loop had nothing to say
  EXPECT_EQ(rig.drive(3).target_torque(), p) << "the last command, not torque 0";
  EXPECT_EQ(rig.act->output_counters().repeated, 1u);
  EXPECT_EQ(rig.act->output_counters().stopped, 0u);
  rig.cycle(cmd);  // one missed cycle alone changes nothing
  rig.act->read(rig.fb);
  EXPECT_TRUE(all(hal::DriveState::kEnabled));
  rig.idle_cycle();
  rig.idle_cycle();  // two in a row: the loop stopped driving
  EXPECT_EQ(rig.act->output_counters().repeated, 3u);
  EXPECT_EQ(rig.act->output_counters().stopped, 1u);
  EXPECT_EQ(rig.controlwords(3).back(), canopen::controlword::kQuickStop);
  for (int i = 0; i < 3; ++i) rig.idle_cycle();
  EXPECT_TRUE(all(hal::DriveState::kQuickStop)) << "every drive holds its leg on its own";
  EXPECT_EQ(rig.act->output_counters().repeated, 3u) << "quick-stopped: no longer commanded";
}

TEST_F(Booted, MasterHeartbeatEveryPeriod) {
  int hb = 0;
  for (int i = 0; i < 100; ++i) rig.cycle();
  for (const Frame& f : rig.bus[0]->log)
    if (f.id == canopen::heartbeat_id(127)) {
      ++hb;
      EXPECT_EQ(f.data[0], 0x05);
    }
  EXPECT_EQ(hb, 5);  // 100 ms at 20 ms
}

}  // namespace
}  // namespace stewart::test
