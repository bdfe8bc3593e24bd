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

}  // namespace
}  // namespace stewart::host::moog
