// stewartd --home's monitor (firmware/stewartd/homing.hpp) on feedback made
// up cycle by cycle: six legs rising together at 10 mm/s toward home
// switches 30 mm up, as six drives in homing mode report it.
#include <gtest/gtest.h>

#include "homing.hpp"
#include "stewart/canopen/cia402.hpp"

namespace stewartd {
namespace {

namespace sw = stewart::canopen::statusword;
using stewart::hal::DriveState;
using stewart::hal::Feedback;

constexpr double kStart = 3.0309, kHome = 3.06, kSpeed = 0.01, kPeriod = 0.002;

HomingInput input() {
  HomingInput in;
  in.home_length.fill(kHome);
  in.spread = 0.01;
  in.travel = 0.5;
  in.timeout = 10.0;
  return in;
}

// Cycle k of a homing: every leg at kStart + speed t until it reaches kHome,
// where its drive says "homing attained" and reads kHome (it took 0x607C).
// `lag[i]` slows leg i (a stalled leg: 0 = it does not move).
Feedback cycle(int k, const std::array<double, 6>& rate) {
  Feedback fb;
  const double t = k * kPeriod;
  for (std::size_t i = 0; i < 6; ++i) {
    auto& f = fb.leg[i];
    f.state = DriveState::kEnabled;
    f.drive_status = 0x0637;  // operation enabled, target not reached
    const double q = kStart + rate[i] * kSpeed * t;
    f.position = std::min(q, kHome);
    if (q >= kHome) f.drive_status |= sw::kHomingAttained | sw::kTargetReached;
  }
  return fb;
}

TEST(Homing, SixLegsRisingTogetherAreHomedWhenEveryDriveSaysSo) {
  HomingMonitor m(input());
  const std::array<double, 6> together{1, 1, 1, 1, 1, 1};
  HomingVerdict v = HomingVerdict::kRunning;
  int k = 0;
  for (; k < 10000 && v == HomingVerdict::kRunning; ++k) v = m.update(cycle(k, together), k * kPeriod);
  ASSERT_EQ(v, HomingVerdict::kHomed) << m.why();
  EXPECT_NEAR(k * kPeriod, (kHome - kStart) / kSpeed, 2 * kPeriod);
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(m.homed(i));
    EXPECT_NEAR(m.travel(i), kHome - kStart, 1.01 * kSpeed * kPeriod);  // up to the sample before the home one
  }
}

TEST(Homing, AStalledLegStopsEverythingBeforeThePlatformTwists) {
  HomingMonitor m(input());
  const std::array<double, 6> stalled{1, 1, 0, 1, 1, 1};  // leg 3 does not move
  HomingVerdict v = HomingVerdict::kRunning;
  int k = 0;
  for (; k < 10000 && v == HomingVerdict::kRunning; ++k) v = m.update(cycle(k, stalled), k * kPeriod);
  ASSERT_EQ(v, HomingVerdict::kFailed);
  EXPECT_NE(m.why().find("legs 3 and 1 moved apart"), std::string::npos) << m.why();
  // Within the spread: stopped after 10 mm of the others' travel (1 s at 10 mm/s).
  EXPECT_NEAR(k * kPeriod, 1.0, 3 * kPeriod);
}

TEST(Homing, AHomingErrorOrADisabledDriveIsNamed) {
  {
    HomingMonitor m(input());
    Feedback fb = cycle(10, {1, 1, 1, 1, 1, 1});
    fb.leg[4].drive_status |= sw::kHomingError;
    EXPECT_EQ(m.update(fb, 0.02), HomingVerdict::kFailed);
    EXPECT_NE(m.why().find("leg 5: the drive reports a homing error (statusword 0x2637"), std::string::npos) << m.why();
  }
  {
    HomingMonitor m(input());
    Feedback fb = cycle(10, {1, 1, 1, 1, 1, 1});
    fb.leg[1].state = DriveState::kQuickStop;
    EXPECT_EQ(m.update(fb, 0.02), HomingVerdict::kFailed);
    EXPECT_NE(m.why().find("leg 2 left operation enabled"), std::string::npos) << m.why();
  }
}

TEST(Homing, ALegThatNeverFindsItsSwitchTimesOut) {
  HomingInput in = input();
  in.home_length.fill(3.2);  // the switches are further than the drives ever report attained
  in.timeout = 1.0;
  HomingMonitor m(in);
  Feedback fb = cycle(0, {1, 1, 1, 1, 1, 1});
  for (auto& f : fb.leg) f.drive_status = 0x0637;
  HomingVerdict v = HomingVerdict::kRunning;
  for (int k = 0; k < 1000 && v == HomingVerdict::kRunning; ++k) v = m.update(fb, k * kPeriod);
  ASSERT_EQ(v, HomingVerdict::kFailed);
  EXPECT_NE(m.why().find("not homed within 1.0 s (homing_timeout): leg(s) 1, 2, 3, 4, 5, 6"), std::string::npos) << m.why();
}

TEST(Homing, AnAttainedDriveThatDidNotTakeItsHomeOffsetIsRefused) {
  HomingInput in = input();
  in.home_length[5] = 3.07;  // 10 mm from where the drive says it is
  HomingMonitor m(in);
  HomingVerdict v = HomingVerdict::kRunning;
  for (int k = 0; k < 10000 && v == HomingVerdict::kRunning; ++k) v = m.update(cycle(k, {1, 1, 1, 1, 1, 1}), k * kPeriod);
  ASSERT_EQ(v, HomingVerdict::kFailed);
  EXPECT_NE(m.why().find("leg 6 reports homing attained but reads 3.0600 m, not its home_length 3.0700 m"), std::string::npos) << m.why();
}

}  // namespace
}  // namespace stewartd
