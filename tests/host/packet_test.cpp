// The host protocol's wire format: round trip, the documented byte layout,
// every structural rejection, and decode() on arbitrary bytes.
#include <bit>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "stewart/host/packet.hpp"

namespace stewart::host {
namespace {

HostPacket sample_packet() {
  HostPacket p;
  p.flags = kFlagPose | kFlagVelocity;
  p.command = Command::kPark;
  p.sender = 0xdeadbeef;
  p.sequence = 0x0102030405060708ull;
  p.host_time_ns = 123456789;
  p.pose = {0.01, -0.02, 2.4, 0.1, -0.2, 0.3};
  p.velocity = {0.5, 0.0, -0.5, 0.01, 0.02, -0.03};
  return p;
}

// A Mac good enough for layout tests: tag = bytes summed into 32 slots.
class ToyMac final : public Mac {
 public:
  bool compute(std::span<const std::uint8_t> d, std::span<std::uint8_t, kTagBytes> out) noexcept override {
    std::memset(out.data(), 0, out.size());
    for (std::size_t i = 0; i < d.size(); ++i) out[i % kTagBytes] = static_cast<std::uint8_t>(out[i % kTagBytes] + d[i] + 1);
    return true;
  }
};

TEST(HostPacket, RoundTripKeepsEveryField) {
  const HostPacket p = sample_packet();
  std::uint8_t buf[kMaxHostPacket];
  ToyMac mac;
  ASSERT_EQ(encode_host_packet(p, &mac, buf), kMaxHostPacket);
  HostPacket q;
  ASSERT_EQ(decode_host_packet(buf, q), Reject::kNone);
  EXPECT_EQ(q.flags, p.flags);
  EXPECT_EQ(q.command, p.command);
  EXPECT_EQ(q.sender, p.sender);
  EXPECT_EQ(q.sequence, p.sequence);
  EXPECT_EQ(q.host_time_ns, p.host_time_ns);
  EXPECT_EQ(q.pose, p.pose);
  EXPECT_EQ(q.velocity, p.velocity);
  std::array<std::uint8_t, kTagBytes> want{};
  mac.compute(std::span<const std::uint8_t>(buf, kMaxHostPacket - kTagBytes), want);
  EXPECT_EQ(q.tag, want);
}

TEST(HostPacket, LayoutIsLittleEndianAsDocumented) {
  std::uint8_t buf[kMaxHostPacket];
  ASSERT_EQ(encode_host_packet(sample_packet(), nullptr, buf), 160u);
  EXPECT_EQ(std::memcmp(buf, "STWH", 4), 0);
  EXPECT_EQ(buf[4], 1);     // version
  EXPECT_EQ(buf[5], 3);     // flags
  EXPECT_EQ(buf[6], 2);     // command park, u16
  EXPECT_EQ(buf[7], 0);
  EXPECT_EQ(buf[8], 0xef);  // sender, u32
  EXPECT_EQ(buf[11], 0xde);
  EXPECT_EQ(buf[12] | buf[13] | buf[14] | buf[15], 0);  // reserved
  EXPECT_EQ(buf[16], 0x08);  // sequence, u64
  EXPECT_EQ(buf[23], 0x01);
  double z = 0;
  std::memcpy(&z, buf + 32 + 16, 8);  // pose Z at 32 + 2*8 (this host is little-endian too)
  EXPECT_EQ(z, 2.4);
  for (std::size_t i = 128; i < 160; ++i) EXPECT_EQ(buf[i], 0) << i;  // no key: zero tag
  EXPECT_EQ(host_packet_length(0), 64u);
  EXPECT_EQ(host_packet_length(kFlagPose), 112u);
}

TEST(HostPacket, EveryStructuralRejection) {
  std::uint8_t good[kMaxHostPacket];
  const std::size_t n = encode_host_packet(sample_packet(), nullptr, good);
  HostPacket q;
  auto with = [&](auto edit, std::size_t len) {
    std::vector<std::uint8_t> b(good, good + n);
    edit(b);
    b.resize(len);
    return decode_host_packet(b, q);
  };
  auto none = [](std::vector<std::uint8_t>&) {};
  EXPECT_EQ(with(none, n), Reject::kNone);
  EXPECT_EQ(with(none, 0), Reject::kTooShort);
  EXPECT_EQ(with(none, kMinHostPacket - 1), Reject::kTooShort);
  EXPECT_EQ(with(none, n - 1), Reject::kBadLength);
  EXPECT_EQ(with(none, kMaxHostPacket + 1), Reject::kBadLength);
  EXPECT_EQ(with([](auto& b) { b[0] = static_cast<std::uint8_t>(b[0] ^ 1u); }, n), Reject::kBadMagic);
  EXPECT_EQ(with([](auto& b) { b[4] = 2; }, n), Reject::kBadVersion);
  EXPECT_EQ(with([](auto& b) { b[4] = 0; }, n), Reject::kBadVersion);
  EXPECT_EQ(with([](auto& b) { b[5] = 0x80 | 3; }, n), Reject::kBadFlags);
  EXPECT_EQ(with([](auto& b) { b[5] = kFlagVelocity; }, n), Reject::kBadFlags);
  EXPECT_EQ(with([](auto& b) { b[5] = kFlagPose; }, n), Reject::kBadLength);  // flags say 112 bytes
  EXPECT_EQ(with([](auto& b) { b[6] = 8; }, n), Reject::kBadCommand);
  EXPECT_EQ(with([](auto& b) { b[7] = 1; }, n), Reject::kBadCommand);
  EXPECT_EQ(with([](auto& b) { b[13] = 1; }, n), Reject::kBadFlags);  // reserved
}

// A motion cue (flags bit 2): specific force and angular rate where a pose
// would be, 112 bytes; never together with a pose or a velocity.
TEST(HostPacket, ACueTakesThePosesPlaceAndNeverComesWithOne) {
  HostPacket p;
  p.flags = kFlagCue;
  p.sender = 5;
  p.sequence = 9;
  p.cue = {-2.5, 0.25, 9.81, 0.01, -0.02, 0.3};
  std::uint8_t buf[kMaxHostPacket];
  ASSERT_EQ(encode_host_packet(p, nullptr, buf), 112u);
  EXPECT_EQ(buf[5], 4);
  double fx = 0, r = 0;
  std::memcpy(&fx, buf + 32, 8);
  std::memcpy(&r, buf + 32 + 40, 8);
  EXPECT_EQ(fx, -2.5);
  EXPECT_EQ(r, 0.3);
  HostPacket q;
  ASSERT_EQ(decode_host_packet(std::span<const std::uint8_t>(buf, 112), q), Reject::kNone);
  EXPECT_TRUE(q.has_cue());
  EXPECT_FALSE(q.has_pose());
  EXPECT_EQ(q.cue, p.cue);
  EXPECT_EQ(q.pose, (std::array<double, 6>{}));
  EXPECT_EQ(host_packet_length(kFlagCue), 112u);
  EXPECT_EQ(host_packet_length(kFlagCue | kFlagPose), 0u);
  EXPECT_EQ(host_packet_length(kFlagCue | kFlagPose | kFlagVelocity), 0u);
  buf[5] = kFlagCue | kFlagPose;
  EXPECT_EQ(decode_host_packet(std::span<const std::uint8_t>(buf, 112), q), Reject::kBadFlags);
}

TEST(HostPacket, DecodeIsDefinedForArbitraryBytes) {
  std::mt19937_64 rng(7);
  std::vector<std::uint8_t> b;
  HostPacket q;
  int accepted = 0;
  for (int k = 0; k < 200000; ++k) {
    b.resize(rng() % 400);
    for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    if (k % 3 == 0 && b.size() >= 8) std::memcpy(b.data(), "STWH\x01", 5);  // get past the magic
    accepted += decode_host_packet(b, q) == Reject::kNone ? 1 : 0;
  }
  EXPECT_LT(accepted, 200000);
}

// Little-endian fields at the offsets docs/host-protocol.md gives.
std::uint64_t le(const std::uint8_t* b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(b[at + static_cast<std::size_t>(i)]) << (8 * i);
  return v;
}

Telemetry sample_telemetry() {
  Telemetry t;
  t.state = 3;
  t.fault = 12;
  t.fault_leg = 4;
  t.flags = kTelemetryInhibited;
  t.sequence = 99;
  t.time_ns = 5'000'000'000;
  t.overruns = 7;
  t.pose = {1, 2, 3, 4, 5, 6};
  t.eps = {-1, -2, -3, -4, -5, -6};
  t.max_abs_dq_engaged = 0.001;
  t.accepted_setpoints = 600;
  t.rejected[0] = 10;
  t.rejected[static_cast<std::size_t>(Reject::kBadTag)] = 10;
  t.cycle_us = 3.25;
  t.worst_cycle_us = 41.5;
  t.refusals = 0x01020304;
  t.refusal = 4;          // drives-not-ready
  t.refused_command = 1;  // engage
  t.refusal_leg = -1;
  t.refusal_code = 0x00050011;
  t.safety_open = 0x0000000A;
  t.safety_unknown = 0x00000008;
  t.safety_outputs = 0x5;
  t.safety_inputs = 5;
  t.safety_output_count = 3;
  return t;
}

TEST(Telemetry, RoundTripAndLayout) {
  const Telemetry t = sample_telemetry();
  std::uint8_t buf[kTelemetryBytes];
  ToyMac mac;
  ASSERT_EQ(encode_telemetry(t, &mac, buf), 560u);
  EXPECT_EQ(std::memcmp(buf, "STWT", 4), 0);
  EXPECT_EQ(buf[4], 3) << "version 3: the safety lines (2: the loop's timing and the refusals)";
  EXPECT_EQ(buf[29], kRejectSlots);
  // The fields version 2 added, after the rejection counters; the tag last.
  EXPECT_EQ(le(buf, 480, 8), std::bit_cast<std::uint64_t>(3.25));
  EXPECT_EQ(le(buf, 488, 8), std::bit_cast<std::uint64_t>(41.5));
  EXPECT_EQ(le(buf, 496, 4), 0x01020304u);
  EXPECT_EQ(buf[500], 4);
  EXPECT_EQ(buf[501], 1);
  EXPECT_EQ(buf[502], 0xff) << "leg -1";
  EXPECT_EQ(buf[503], 0);
  EXPECT_EQ(le(buf, 504, 4), 0x00050011u);
  // Version 3's: the safety lines.
  EXPECT_EQ(le(buf, 508, 4), 0x0Au);
  EXPECT_EQ(le(buf, 512, 4), 0x08u);
  EXPECT_EQ(le(buf, 516, 4), 0x05u);
  EXPECT_EQ(buf[520], 5);
  EXPECT_EQ(buf[521], 3);
  for (int i = 522; i < 528; ++i) EXPECT_EQ(buf[i], 0) << "reserved byte " << i;
  std::array<std::uint8_t, kTagBytes> want{};
  ASSERT_TRUE(mac.compute(std::span<const std::uint8_t>(buf, 528), want));
  EXPECT_EQ(std::memcmp(buf + 528, want.data(), kTagBytes), 0) << "the tag covers bytes 0..527";
  Telemetry u;
  std::array<std::uint8_t, kTagBytes> tag{};
  ASSERT_TRUE(decode_telemetry(buf, u, tag));
  EXPECT_EQ(u.state, 3);
  EXPECT_EQ(u.fault_leg, 4);
  EXPECT_EQ(u.time_ns, t.time_ns);
  EXPECT_EQ(u.overruns, 7u);
  EXPECT_EQ(u.pose, t.pose);
  EXPECT_EQ(u.eps, t.eps);
  EXPECT_EQ(u.rejected, t.rejected);
  EXPECT_EQ(u.cycle_us, 3.25);
  EXPECT_EQ(u.worst_cycle_us, 41.5);
  EXPECT_EQ(u.refusals, t.refusals);
  EXPECT_EQ(u.refusal, 4);
  EXPECT_EQ(u.refused_command, 1);
  EXPECT_EQ(u.refusal_leg, -1);
  EXPECT_EQ(u.refusal_code, t.refusal_code);
  EXPECT_EQ(u.safety_open, 0x0Au);
  EXPECT_EQ(u.safety_unknown, 0x08u);
  EXPECT_EQ(u.safety_outputs, 0x05u);
  EXPECT_EQ(u.safety_inputs, 5);
  EXPECT_EQ(u.safety_output_count, 3);
  EXPECT_EQ(std::memcmp(tag.data(), want.data(), kTagBytes), 0);
  buf[524] = 1;  // a reserved byte set: not a version-3 packet
  EXPECT_FALSE(decode_telemetry(buf, u, tag));
}

// Strict: only the whole version 2 packet, reserved bytes zero.
TEST(Telemetry, DecodeRefusesAnyOtherLengthVersionOrReservedBytes) {
  std::uint8_t buf[kTelemetryBytes + 1] = {};
  ASSERT_EQ(encode_telemetry(sample_telemetry(), nullptr, std::span<std::uint8_t>(buf, kTelemetryBytes)), kTelemetryBytes);
  Telemetry u;
  std::array<std::uint8_t, kTagBytes> tag{};
  ASSERT_TRUE(decode_telemetry(std::span<const std::uint8_t>(buf, kTelemetryBytes), u, tag));
  EXPECT_FALSE(decode_telemetry(std::span<const std::uint8_t>(buf, kTelemetryBytes - 1), u, tag));
  EXPECT_FALSE(decode_telemetry(std::span<const std::uint8_t>(buf, kTelemetryBytes + 1), u, tag));
  EXPECT_FALSE(decode_telemetry(std::span<const std::uint8_t>(buf, 512), u, tag)) << "version 1's length";
  EXPECT_FALSE(decode_telemetry(std::span<const std::uint8_t>(buf, 544), u, tag)) << "version 2's length";
  for (const std::size_t at : {std::size_t{4}, std::size_t{29}, std::size_t{30}, std::size_t{31}, std::size_t{503},
                               std::size_t{522}, std::size_t{527}}) {
    std::uint8_t bad[kTelemetryBytes];
    std::memcpy(bad, buf, kTelemetryBytes);
    bad[at] = static_cast<std::uint8_t>(at == 4 ? 1 : bad[at] + 1);  // version 1, or a byte that must be what it is
    EXPECT_FALSE(decode_telemetry(bad, u, tag)) << "byte " << at;
  }
}

TEST(Tags, CompareEveryByte) {
  std::array<std::uint8_t, kTagBytes> a{}, b{};
  EXPECT_TRUE(tags_equal(a, b));
  b[31] = 1;
  EXPECT_FALSE(tags_equal(a, b));
}

}  // namespace
}  // namespace stewart::host
