// The CiA 402 power state machine: statusword decoding against the profile's
// table, the master's controlword sequence, and the drive side's transitions.
#include <gtest/gtest.h>

#include "stewart/canopen/cia402.hpp"

using namespace stewart::canopen;

TEST(Statusword, ProfileTable) {
  EXPECT_EQ(decode_statusword(0x0000), PowerState::kNotReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0250), PowerState::kSwitchOnDisabled);
  EXPECT_EQ(decode_statusword(0x0231), PowerState::kReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0233), PowerState::kSwitchedOn);
  EXPECT_EQ(decode_statusword(0x0237), PowerState::kOperationEnabled);
  EXPECT_EQ(decode_statusword(0x1637), PowerState::kOperationEnabled);  // + target reached, torque followed
  EXPECT_EQ(decode_statusword(0x0217), PowerState::kQuickStopActive);
  EXPECT_EQ(decode_statusword(0x021F), PowerState::kFaultReactionActive);
  EXPECT_EQ(decode_statusword(0x0218), PowerState::kFault);
  EXPECT_EQ(decode_statusword(0x0208), PowerState::kFault);
  EXPECT_EQ(decode_statusword(0x02B7), PowerState::kOperationEnabled);  // warning bit does not change the state
  EXPECT_EQ(decode_statusword(0x0001), PowerState::kUnknown);
  EXPECT_STREQ(to_string(PowerState::kOperationEnabled), "operation enabled");
}

TEST(PowerSequencer, EnableStepsThroughEveryState) {
  PowerSequencer s;
  EXPECT_EQ(s.next(PowerState::kSwitchOnDisabled, DriveRequest::kEnabled), 0x0006);
  EXPECT_EQ(s.next(PowerState::kReadyToSwitchOn, DriveRequest::kEnabled), 0x0007);
  EXPECT_EQ(s.next(PowerState::kSwitchedOn, DriveRequest::kEnabled), 0x000F);
  EXPECT_EQ(s.next(PowerState::kOperationEnabled, DriveRequest::kEnabled), 0x000F);
  EXPECT_EQ(s.next(PowerState::kNotReadyToSwitchOn, DriveRequest::kEnabled), 0x0000);
  EXPECT_EQ(s.next(PowerState::kOperationEnabled, DriveRequest::kDisabled), 0x0000);
  EXPECT_EQ(s.next(PowerState::kOperationEnabled, DriveRequest::kQuickStop), 0x0002);
  EXPECT_EQ(s.next(PowerState::kQuickStopActive, DriveRequest::kQuickStop), 0x0002);
  // Out of quick stop: through switch on disabled.
  EXPECT_EQ(s.next(PowerState::kQuickStopActive, DriveRequest::kEnabled), 0x0000);
  // A fault is never enabled through; without a reset request it stays.
  EXPECT_EQ(s.next(PowerState::kFault, DriveRequest::kEnabled), 0x0000);
}

TEST(PowerSequencer, FaultResetIsARisingEdge) {
  PowerSequencer s;
  s.request_fault_reset();
  EXPECT_TRUE(s.fault_reset_pending());
  EXPECT_EQ(s.next(PowerState::kFault, DriveRequest::kDisabled), 0x0000);  // bit 7 clear first
  EXPECT_EQ(s.next(PowerState::kFault, DriveRequest::kDisabled), 0x0080);  // then set
  EXPECT_FALSE(s.fault_reset_pending());
  EXPECT_EQ(s.next(PowerState::kFault, DriveRequest::kDisabled), 0x0000);  // one edge per request
  // A request while not in fault is dropped.
  s.request_fault_reset();
  EXPECT_EQ(s.next(PowerState::kSwitchOnDisabled, DriveRequest::kDisabled), 0x0000);
  EXPECT_FALSE(s.fault_reset_pending());
}

TEST(DrivePowerMachine, MasterAndDriveReachOperationEnabled) {
  DrivePowerMachine d;
  PowerSequencer m;
  EXPECT_EQ(d.state(), PowerState::kNotReadyToSwitchOn);
  d.update();
  EXPECT_EQ(d.state(), PowerState::kSwitchOnDisabled);
  int steps = 0;
  while (d.state() != PowerState::kOperationEnabled && steps < 10) {
    d.controlword(m.next(decode_statusword(d.statusword()), DriveRequest::kEnabled));
    ++steps;
  }
  EXPECT_EQ(steps, 3);  // shutdown, switch on, enable operation
  EXPECT_TRUE(d.torque_enabled());
  EXPECT_EQ(decode_statusword(d.statusword()), PowerState::kOperationEnabled);
}

TEST(DrivePowerMachine, QuickStopFaultAndReset) {
  DrivePowerMachine d;
  d.update();
  d.controlword(0x06);
  d.controlword(0x07);
  d.controlword(0x0F);
  ASSERT_EQ(d.state(), PowerState::kOperationEnabled);
  d.controlword(0x02);
  EXPECT_EQ(d.state(), PowerState::kQuickStopActive);
  EXPECT_FALSE(d.torque_enabled());
  EXPECT_EQ(decode_statusword(d.statusword()), PowerState::kQuickStopActive);
  d.controlword(0x0F);
  EXPECT_EQ(d.state(), PowerState::kOperationEnabled);  // transition 16

  d.fault();
  EXPECT_EQ(decode_statusword(d.statusword()), PowerState::kFaultReactionActive);
  d.update();
  EXPECT_EQ(d.state(), PowerState::kFault);
  d.controlword(0x80);  // bit 7 was clear before (0x0F): a rising edge
  EXPECT_EQ(d.state(), PowerState::kSwitchOnDisabled);

  d.fault();
  d.update();
  d.controlword(0x80);  // still set from the last reset: no edge
  EXPECT_EQ(d.state(), PowerState::kFault);
  d.controlword(0x00);
  d.controlword(0x80);
  EXPECT_EQ(d.state(), PowerState::kSwitchOnDisabled);
}

TEST(DrivePowerMachine, DisableVoltageFromAnyPoweredState) {
  for (int stop_at = 1; stop_at <= 3; ++stop_at) {
    DrivePowerMachine d;
    d.update();
    const std::uint16_t seq[] = {0x06, 0x07, 0x0F};
    for (int i = 0; i < stop_at; ++i) d.controlword(seq[i]);
    d.controlword(0x00);
    EXPECT_EQ(d.state(), PowerState::kSwitchOnDisabled) << "after " << stop_at << " steps";
  }
  // Enable operation straight from ready to switch on (3 + 4), as most drives allow.
  DrivePowerMachine d;
  d.update();
  d.controlword(0x06);
  d.controlword(0x0F);
  EXPECT_EQ(d.state(), PowerState::kOperationEnabled);
}
