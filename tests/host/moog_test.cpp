// The Moog 6DOF2000E wire format (stewart/host/moog.hpp) byte for byte, from
// the documented layouts: big-endian 32-bit words, IEEE-754 singles, the
// Motion Command Words, the status datagram's words; every malformed
// datagram rejected for its reason; the state and fault mapping of
// docs/host-protocol.md; the DOF frame about neutral.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "stewart/host/moog.hpp"
#include "stewart/host/moog_filter.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::host::moog {
namespace {

// 130 NEW_POSITION, roll 0.1, pitch -0.05, heave -0.2286, surge 0.25, yaw 0, lateral -0.125.
// Singles, big-endian: 0.1 = 3DCCCCCD, -0.05 = BD4CCCCD, -0.2286 = BE6A161E,
// 0.25 = 3E800000, 0 = 00000000, -0.125 = BE000000.
const std::vector<std::uint8_t> kNewPosition = {
    0x00, 0x00, 0x00, 0x82, 0x3D, 0xCC, 0xCC, 0xCD, 0xBD, 0x4C, 0xCC, 0xCD, 0xBE, 0x6A, 0x16, 0x1E,
    0x3E, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xBE, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00};

TEST(Moog, ACommandDatagramDecodesWordByWord) {
  CommandFrame f;
  ASSERT_EQ(decode_command(kNewPosition, f), Reject::kNone);
  EXPECT_EQ(f.mcw, 130u);
  EXPECT_EQ(to_string(static_cast<Mcw>(f.mcw)), std::string("NEW_POSITION"));
  EXPECT_FLOAT_EQ(f.word[0], 0.1f);
  EXPECT_FLOAT_EQ(f.word[1], -0.05f);
  EXPECT_FLOAT_EQ(f.word[2], -0.2286f);
  EXPECT_FLOAT_EQ(f.word[3], 0.25f);
  EXPECT_FLOAT_EQ(f.word[4], 0.0f);
  EXPECT_FLOAT_EQ(f.word[5], -0.125f);
  // And back, byte for byte.
  std::array<std::uint8_t, kCommandBytes> out{};
  encode_command(f, out);
  EXPECT_EQ(std::vector<std::uint8_t>(out.begin(), out.end()), kNewPosition);
}

TEST(Moog, EveryMotionCommandWordIsKnownAndNothingElse) {
  const std::uint32_t words[] = {220, 210, 200, 190, 180, 175, 172, 170, 160, 150, 140, 130};
  for (std::uint32_t w : words) EXPECT_TRUE(known(w)) << w;
  int others = 0;
  for (std::uint32_t w = 0; w < 1000; ++w) others += known(w) ? 1 : 0;
  EXPECT_EQ(others, 12);
  EXPECT_STREQ(to_string(Mcw::kMdaMode), "MDA_MODE");
  EXPECT_STREQ(to_string(Mcw::kEngage), "ENGAGE");
}

TEST(Moog, MalformedDatagramsAreRejectedForTheirReason) {
  CommandFrame f;
  f.mcw = 7;  // left as it was by a rejection
  EXPECT_EQ(decode_command(std::span<const std::uint8_t>(kNewPosition.data(), 31), f), Reject::kLength);
  std::vector<std::uint8_t> longer = kNewPosition;
  longer.push_back(0);
  EXPECT_EQ(decode_command(longer, f), Reject::kLength);
  EXPECT_EQ(decode_command({}, f), Reject::kLength);
  std::vector<std::uint8_t> b = kNewPosition;
  b[3] = 131;
  EXPECT_EQ(decode_command(b, f), Reject::kUnknownWord);
  b = kNewPosition;
  b[4] = 0x7F;  // roll = NaN (7FCCCCCD)
  EXPECT_EQ(decode_command(b, f), Reject::kNonFinite);
  b = kNewPosition;
  b[16] = 0x7F, b[17] = 0x80, b[18] = 0, b[19] = 0;  // surge = +inf
  EXPECT_EQ(decode_command(b, f), Reject::kNonFinite);
  b = kNewPosition;
  b[31] = 1;
  EXPECT_EQ(decode_command(b, f), Reject::kSpareNotZero);
  EXPECT_EQ(f.mcw, 7u) << "a rejected datagram writes nothing";
}

TEST(Moog, TheStatusDatagramIsTenBigEndianWords) {
  StatusFrame s;
  s.faults = kFaultCommandRange | kFaultEstop;
  s.io = 0x12345678;
  s.machine_state = machine_state_word(MachineState::kEngaged, CommandMode::kDof);
  s.dof = {0.1f, -0.05f, -0.2286f, 0.25f, 0.0f, -0.125f};
  std::array<std::uint8_t, kStatusBytes> out{};
  encode_status(s, out);
  const std::vector<std::uint8_t> want = {0x00, 0x00, 0x82, 0x00, 0x12, 0x34, 0x56, 0x78, 0x00, 0x00, 0x00, 0x23,
                                          0x3D, 0xCC, 0xCC, 0xCD, 0xBD, 0x4C, 0xCC, 0xCD, 0xBE, 0x6A, 0x16, 0x1E,
                                          0x3E, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xBE, 0x00, 0x00, 0x00,
                                          0x00, 0x00, 0x00, 0x00};
  EXPECT_EQ(std::vector<std::uint8_t>(out.begin(), out.end()), want);
  StatusFrame back;
  ASSERT_TRUE(decode_status(out, back));
  EXPECT_EQ(back.faults, s.faults);
  EXPECT_EQ(back.machine_state, 0x23u);
  EXPECT_EQ(back.dof, s.dof);
  EXPECT_FALSE(decode_status(std::span<const std::uint8_t>(out.data(), 39), back));
}

TEST(Moog, OurStatesAndFaultsAsThatBaseReportsThem) {
  using runtime::Fault;
  using runtime::State;
  EXPECT_EQ(machine_state(State::kBoot, Fault::kNone, false), MachineState::kPowerUp);
  EXPECT_EQ(machine_state(State::kParked, Fault::kNone, false), MachineState::kIdle);
  EXPECT_EQ(machine_state(State::kParked, Fault::kDriveFault, false), MachineState::kFault1);
  EXPECT_EQ(machine_state(State::kEngaging, Fault::kNone, false), MachineState::kStandby);
  EXPECT_EQ(machine_state(State::kEngaged, Fault::kNone, false), MachineState::kEngaged);
  EXPECT_EQ(machine_state(State::kEngaged, Fault::kNone, true), MachineState::kInhibited);
  EXPECT_EQ(machine_state(State::kParking, Fault::kNone, false), MachineState::kParking);
  EXPECT_EQ(machine_state(State::kSafeStop, Fault::kOperatorStop, false), MachineState::kFault2);
  EXPECT_EQ(machine_state(State::kFaultHold, Fault::kHeartbeatLost, false), MachineState::kFault3);
  EXPECT_EQ(fault_bits(Fault::kNone), 0u);
  EXPECT_EQ(fault_bits(Fault::kOperatorStop), kFaultEstop);
  EXPECT_EQ(fault_bits(Fault::kBusFault), kFaultDriveBus);
  EXPECT_EQ(fault_bits(Fault::kLoopOverrun), kFaultWatchdog);
  // Every fault of ours has a bit.
  for (int f = 1; f < static_cast<int>(Fault::kCount); ++f) EXPECT_NE(fault_bits(static_cast<Fault>(f)), 0u) << f;
  EXPECT_EQ(machine_state_word(MachineState::kFault3, CommandMode::kMda), 0x4Au);
}

TEST(Moog, TheDofFrameIsAboutNeutral) {
  Pose neutral;
  neutral.position = Vec3(0.0, 0.0, 2.0);
  const std::array<float, 6> dof = {0.1f, -0.05f, -0.2f, 0.25f, 0.3f, -0.125f};
  const Pose p = dof_to_pose(dof, neutral);
  EXPECT_FLOAT_EQ(static_cast<float>(p.position[0]), 0.25f);   // surge: X
  EXPECT_FLOAT_EQ(static_cast<float>(p.position[1]), -0.125f); // lateral: Y
  EXPECT_FLOAT_EQ(static_cast<float>(p.position[2]), 1.8f);    // heave: Z about neutral, negative down
  EXPECT_FLOAT_EQ(static_cast<float>(p.angles[0]), 0.1f);      // roll: alpha
  EXPECT_FLOAT_EQ(static_cast<float>(p.angles[1]), -0.05f);    // pitch: beta
  EXPECT_FLOAT_EQ(static_cast<float>(p.angles[2]), 0.3f);      // yaw: gamma
  const std::array<float, 6> back = pose_to_dof(p, neutral);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(back[i], dof[i], 1e-6) << i;
  EXPECT_EQ(pose_to_dof(neutral, neutral), (std::array<float, 6>{}));
}

// The receive path (moog_filter.hpp) on datagrams made with the codec.
class MoogReceive : public ::testing::Test {
 protected:
  MoogReceive() {
    cfg.platform = reference_platform();
    cfg.host.allow_parsed = {runtime::HostAllow{0x7f000001, 32}};
  }
  std::vector<std::uint8_t> frame(Mcw w, std::array<float, 6> words = {}) {
    std::array<std::uint8_t, kCommandBytes> b{};
    encode_command(CommandFrame{static_cast<std::uint32_t>(w), words}, b);
    return {b.begin(), b.end()};
  }
  Reject feed(MoogFilter& f, const std::vector<std::uint8_t>& d, std::uint32_t source = 0x7f000001) {
    now += 16'666'667;
    return f.process(d, source, now, out);
  }
  runtime::RuntimeConfig cfg;
  Setpoint out;
  std::int64_t now = 0;
};

TEST_F(MoogReceive, ANewPositionInDofModeIsAPoseSetpointAboutNeutral) {
  MoogFilter f(cfg);
  EXPECT_EQ(f.mode(), CommandMode::kDof);
  ASSERT_EQ(feed(f, frame(Mcw::kNewPosition, {0.05f, 0.0f, -0.1f, 0.1f, 0.0f, 0.0f})), Reject::kNone);
  ASSERT_TRUE(out.has_pose);
  EXPECT_FALSE(out.has_velocity) << "the frames carry none";
  EXPECT_TRUE(out.new_stream);
  EXPECT_EQ(out.host_time_ns, now) << "stamped with its arrival";
  EXPECT_NEAR(out.pose[0], cfg.platform.neutral.position[0] + 0.1, 1e-6);
  EXPECT_NEAR(out.pose[2], cfg.platform.neutral.position[2] - 0.1, 1e-6);
  EXPECT_NEAR(out.pose[3], 0.05, 1e-6);
  EXPECT_EQ(f.latched_faults(), 0u);
  ASSERT_EQ(feed(f, frame(Mcw::kNewPosition, {0.05f, 0.0f, -0.1f, 0.1f, 0.0f, 0.0f})), Reject::kNone);
  EXPECT_FALSE(out.new_stream);
}

TEST_F(MoogReceive, AFrameOutsideTheEnvelopeIsScaledTowardNeutralAndLatchesTheRangeBit) {
  MoogFilter f(cfg);
  const std::array<float, 6> far = {0.0f, 0.0f, 0.9f, 0.6f, 0.0f, 0.0f};  // heave 0.9 m up, surge 0.6 m
  ASSERT_EQ(feed(f, frame(Mcw::kNewPosition, far)), Reject::kNone) << "scaled, never dropped";
  ASSERT_TRUE(out.has_pose);
  const double dz = out.pose[2] - cfg.platform.neutral.position[2], dx = out.pose[0] - cfg.platform.neutral.position[0];
  EXPECT_GT(dz, 0.0);
  EXPECT_LT(dz, 0.9);
  EXPECT_NEAR(dx / dz, 0.6 / 0.9, 1e-6) << "along the frame's own direction";
  Vec6 x;
  for (int i = 0; i < 6; ++i) x(i) = out.pose[static_cast<std::size_t>(i)];
  const LegVec l = leg_lengths(cfg.platform.geometry, Pose::from_vec(x));
  EXPECT_LE(l.maxCoeff(), cfg.platform.limits.soft_max + 1e-9);
  for (int i = 0; i < 6; ++i) EXPECT_LE(x(i), cfg.limits.pose_max(i) + 1e-9);
  EXPECT_EQ(f.latched_faults(), kFaultCommandRange);
  EXPECT_EQ(f.counters().scaled.load(), 1u);
  ASSERT_EQ(feed(f, frame(Mcw::kNewPosition)), Reject::kNone);
  EXPECT_EQ(f.latched_faults(), kFaultCommandRange) << "latched";
  ASSERT_EQ(feed(f, frame(Mcw::kReset)), Reject::kNone);
  EXPECT_EQ(out.command, Command::kReset);
  EXPECT_EQ(f.latched_faults(), 0u);
}

TEST_F(MoogReceive, CommandWordsAreTheRuntimesCommandsAndModes) {
  MoogFilter f(cfg);
  const std::pair<Mcw, Command> map[] = {{Mcw::kEngage, Command::kEngage}, {Mcw::kPark, Command::kPark},
                                         {Mcw::kDisable, Command::kStop},  {Mcw::kInhibit, Command::kInhibit},
                                         {Mcw::kStart, Command::kResume},  {Mcw::kReset, Command::kReset}};
  for (const auto& [w, c] : map) {
    ASSERT_EQ(feed(f, frame(w)), Reject::kNone) << to_string(w);
    EXPECT_EQ(out.command, c) << to_string(w);
    EXPECT_FALSE(out.has_pose);
  }
  ASSERT_EQ(feed(f, frame(Mcw::kLowLimitDisable)), Reject::kNone);
  EXPECT_EQ(out.command, Command::kNone);
  EXPECT_EQ(f.counters().ignored.load(), 1u);
  // LENGTH mode: six leg lengths, through forward kinematics.
  ASSERT_EQ(feed(f, frame(Mcw::kLengthMode)), Reject::kNone);
  EXPECT_EQ(f.mode(), CommandMode::kLength);
  const LegVec l = leg_lengths(cfg.platform.geometry, cfg.platform.neutral);
  std::array<float, 6> lengths{};
  for (int i = 0; i < 6; ++i) lengths[static_cast<std::size_t>(i)] = static_cast<float>(l[i]);
  ASSERT_EQ(feed(f, frame(Mcw::kNewPosition, lengths)), Reject::kNone);
  EXPECT_NEAR(out.pose[2], cfg.platform.neutral.position[2], 1e-5);
  lengths.fill(1.0f);  // no pose has every leg at 1 m
  EXPECT_EQ(feed(f, frame(Mcw::kNewPosition, lengths)), Reject::kNoPose);
  // MDA: a cue for the washout (specific force, angular rate), not a pose.
  ASSERT_EQ(feed(f, frame(Mcw::kMdaMode)), Reject::kNone);
  EXPECT_EQ(f.mode(), CommandMode::kMda);
  ASSERT_EQ(feed(f, frame(Mcw::kNewPosition, {2.0f, 0.0f, 9.81f, 0.0f, 0.0f, 0.1f})), Reject::kNone);
  EXPECT_TRUE(out.has_cue);
  EXPECT_FALSE(out.has_pose);
  EXPECT_FLOAT_EQ(static_cast<float>(out.cue[0]), 2.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(out.cue[2]), 9.81f);
  EXPECT_FLOAT_EQ(static_cast<float>(out.cue[5]), 0.1f);
}

TEST_F(MoogReceive, HostileDatagramsAreRejectedByReasonAndCounted) {
  MoogFilter f(cfg);
  EXPECT_EQ(feed(f, frame(Mcw::kEngage), 0x0a000001), Reject::kSourceNotAllowed);
  std::vector<std::uint8_t> bad = frame(Mcw::kNewPosition);
  bad.pop_back();
  EXPECT_EQ(feed(f, bad), Reject::kLength);
  bad = frame(Mcw::kNewPosition);
  bad[3] = 99;
  EXPECT_EQ(feed(f, bad), Reject::kUnknownWord);
  EXPECT_EQ(feed(f, frame(Mcw::kNewPosition, {std::numeric_limits<float>::quiet_NaN(), 0, 0, 0, 0, 0})), Reject::kNonFinite);
  EXPECT_EQ(f.rejected(Reject::kSourceNotAllowed), 1u);
  EXPECT_EQ(f.rejected(Reject::kLength), 1u);
  EXPECT_EQ(f.counters().rejected[0].load(), 4u);
  EXPECT_EQ(f.latched_faults() & kFaultInvalidFrame, kFaultInvalidFrame);
  EXPECT_EQ(f.counters().accepted_setpoints.load(), 0u);
}

}  // namespace
}  // namespace stewart::host::moog
