// The output-string receive path (stewart/host/string_filter.hpp) on frames
// made byte by byte from the documented format: axis values about neutral
// and as leg lengths, mid scale at neutral, a frame outside the envelope
// scaled toward neutral, the first-frame engage, hostile datagrams and a
// noisy serial stream counted; the encoder stewartctl uses against the
// parser; one protocol driving at a time (HostReference), without
// allocating.
#include "support/alloc_counter.hpp"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stewart/daemon/daemon_config.hpp"
#include "stewart/host/host_interface.hpp"
#include "stewart/host/string_filter.hpp"
#include "stewart/model/kinematics.hpp"
#include "runtime/fixture.hpp"

namespace stewart::host {
namespace {

constexpr std::int64_t kMs = 1'000'000;
const std::string kSimTools = "<255><255><Axis1a><Axis2a><Axis3a><Axis4a><Axis5a><Axis6a><10><13>";

daemon::DaemonConfig config(const std::string& string_table) {
  const std::string text = std::string("platform_file = \"") + STEWART_CONFIG_DIR +
                           "/platforms/reference.toml\"\n[host]\nenable = true\ninsecure_ok = true\nprotocol = [\"string\", \"stewart\"]\n"
                           "[host.stewart]\nport = 7411\n[host.string]\n" + string_table;
  auto r = daemon::parse_daemon_config(text, "test.toml", STEWART_CONFIG_DIR);
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors.front());
  return r.ok() ? *r.value : daemon::DaemonConfig{};
}

// A SimTools frame: the header, six 16-bit big-endian axes, LF CR.
std::vector<std::uint8_t> sim_tools(const std::array<std::uint32_t, 6>& raw) {
  std::vector<std::uint8_t> b = {255, 255};
  for (const std::uint32_t v : raw) {
    b.push_back(static_cast<std::uint8_t>(v >> 8));
    b.push_back(static_cast<std::uint8_t>(v & 0xff));
  }
  b.push_back(10);
  b.push_back(13);
  return b;
}

TEST(StringFilter, MidScaleIsNeutralAndFullScaleTheAxisMax) {
  const daemon::DaemonConfig cfg = config("format = \"" + kSimTools + "\"\nmin = -0.2\nmax = 0.2\n");
  StringFilter f(cfg);
  Setpoint s;
  // 32767.5 is mid scale: 32768 is 0.2 / 65535 * 0.5 above neutral.
  ASSERT_TRUE(f.datagram(sim_tools({32768, 32768, 65535, 32768, 0, 32768}), 0x7f000001, 10 * kMs, s));
  ASSERT_TRUE(s.has_pose);
  EXPECT_FALSE(s.has_velocity);
  EXPECT_EQ(s.arrival_ns, 10 * kMs);
  EXPECT_EQ(s.host_time_ns, 10 * kMs) << "stamped with its arrival";
  EXPECT_TRUE(s.new_stream);
  EXPECT_EQ(s.command, Command::kNone) << "engage = \"operator\" (the default)";
  const double half_lsb = 0.2 / 65535.0;
  EXPECT_NEAR(s.pose[0] - cfg.platform.neutral.position.x(), half_lsb, 1e-12);  // surge
  EXPECT_NEAR(s.pose[2] - cfg.platform.neutral.position.z(), 0.2, 1e-12);       // heave at full scale
  EXPECT_NEAR(s.pose[4] - cfg.platform.neutral.angles.y(), -0.2, 1e-12);        // pitch at 0
  EXPECT_EQ(f.counters().accepted_setpoints.load(), 1u);
  EXPECT_EQ(f.counters().scaled.load(), 0u);
  ASSERT_TRUE(f.datagram(sim_tools({32768, 32768, 32768, 32768, 32768, 32768}), 0x7f000001, 26 * kMs, s));
  EXPECT_FALSE(s.new_stream);
}

TEST(StringFilter, LegLengthsBecomeTheirPoseByForwardKinematics) {
  const daemon::DaemonConfig cfg =
      config("format = \"" + kSimTools + "\"\naxes = [\"leg1\", \"leg2\", \"leg3\", \"leg4\", \"leg5\", \"leg6\"]\n");
  StringFilter f(cfg);
  Pose want = cfg.platform.neutral;
  want.position.z() += 0.05;
  want.angles.x() += 0.03;
  const LegVec l = leg_lengths(cfg.platform.geometry, want);
  std::array<std::uint32_t, 6> raw{};
  const double lo = cfg.platform.limits.soft_min, hi = cfg.platform.limits.soft_max;  // the default range
  for (int i = 0; i < 6; ++i) raw[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(std::lround((l[i] - lo) / (hi - lo) * 65535.0));
  Setpoint s;
  ASSERT_TRUE(f.datagram(sim_tools(raw), 0, 0, s));
  const double lsb = (hi - lo) / 65535.0;  // 32 um on the reference platform
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.pose[static_cast<std::size_t>(i)], want.position[i], 4 * lsb) << i;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.pose[static_cast<std::size_t>(i + 3)], want.angles[i], 4 * lsb) << i;
}

TEST(StringFilter, AFrameOutsideTheEnvelopeIsScaledTowardNeutral) {
  const daemon::DaemonConfig cfg = config("format = \"" + kSimTools + "\"\nmin = -2.0\nmax = 2.0\n");
  StringFilter f(cfg);
  Setpoint s;
  ASSERT_TRUE(f.datagram(sim_tools({65535, 32768, 65535, 32768, 32768, 32768}), 0, 0, s)) << "scaled, never dropped";
  const double dx = s.pose[0] - cfg.platform.neutral.position.x(), dz = s.pose[2] - cfg.platform.neutral.position.z();
  EXPECT_GT(dz, 0.0);
  EXPECT_LT(dz, 2.0);
  EXPECT_NEAR(dx / dz, 1.0, 1e-3) << "along the frame's own direction";
  Vec6 x;
  for (int i = 0; i < 6; ++i) x(i) = s.pose[static_cast<std::size_t>(i)];
  EXPECT_LE(leg_lengths(cfg.platform.geometry, Pose::from_vec(x)).maxCoeff(), cfg.platform.limits.soft_max + 1e-9);
  for (int i = 0; i < 6; ++i) EXPECT_LE(x(i), cfg.limits.pose_max(i) + 1e-9);
  EXPECT_EQ(f.counters().scaled.load(), 1u);
}

TEST(StringFilter, FirstFrameEngageComesWithEachNewStreamOnly) {
  const daemon::DaemonConfig cfg = config("format = \"" + kSimTools + "\"\nengage = \"first-frame\"\n");
  StringFilter f(cfg);
  Setpoint s;
  const auto mid = sim_tools({32768, 32768, 32768, 32768, 32768, 32768});
  std::int64_t t = 0;
  ASSERT_TRUE(f.datagram(mid, 0, t, s));
  EXPECT_EQ(s.command, Command::kEngage);
  for (int k = 0; k < 10; ++k) {
    t += 16 * kMs;
    ASSERT_TRUE(f.datagram(mid, 0, t, s));
    EXPECT_EQ(s.command, Command::kNone) << k;
  }
  t += static_cast<std::int64_t>(cfg.watchdog.reference_timeout * 1e9) + kMs;  // a silence: the stream was lost
  ASSERT_TRUE(f.datagram(mid, 0, t, s));
  EXPECT_TRUE(s.new_stream);
  EXPECT_EQ(s.command, Command::kEngage);
  EXPECT_EQ(f.counters().engages.load(), 2u);
}

TEST(StringFilter, HostileDatagramsAreRejectedAndCounted) {
  daemon::DaemonConfig cfg = config("format = \"" + kSimTools + "\"\n");
  cfg.host.allow_parsed = {runtime::HostAllow{0x7f000001, 32}};
  StringFilter f(cfg);
  Setpoint s;
  auto frame = sim_tools({1, 2, 3, 4, 5, 6});
  EXPECT_FALSE(f.datagram(frame, 0x0a000005, 0, s)) << "a source outside the allow list";
  EXPECT_FALSE(f.datagram(std::vector<std::uint8_t>(frame.begin(), frame.end() - 1), 0x7f000001, 0, s)) << "cut short";
  EXPECT_FALSE(f.datagram({}, 0x7f000001, 0, s)) << "empty";
  auto bad = frame;
  bad[14] = 'x';  // the terminator
  EXPECT_FALSE(f.datagram(bad, 0x7f000001, 0, s));
  EXPECT_FALSE(f.datagram(std::vector<std::uint8_t>(3000, 0xff), 0x7f000001, 0, s)) << "oversized garbage";
  EXPECT_EQ(f.counters().not_allowed.load(), 1u);
  EXPECT_EQ(f.counters().no_frame.load(), 4u);
  EXPECT_EQ(f.counters().accepted_setpoints.load(), 0u);
  EXPECT_GE(f.rejected(), 5u);
  EXPECT_TRUE(f.datagram(frame, 0x7f000001, 0, s)) << "and the next good one is taken";
}

TEST(StringFilter, ASerialStreamResynchronisesAfterGarbageAndCutFrames) {
  const daemon::DaemonConfig cfg = config(
      "format = \"X<Axis1a>,Z<Axis3a><10>\"\nencoding = \"decimal\"\nbits = 10\ntransport = \"serial\"\ndevice = \"/dev/null\"\n"
      "axes = [\"surge\", \"none\", \"heave\", \"none\", \"none\", \"none\"]\nmin = [-0.1, 0, -0.2, 0, 0, 0]\n"
      "max = [0.1, 0, 0.2, 0, 0, 0]\nengage = \"first-frame\"\n");
  StringFilter f(cfg);
  const std::string stream = "Z12\nX1023,Z0\nX9999,Z1\ngarbage\nX512,Z1023\n";
  std::vector<Setpoint> got;
  for (const char c : stream) {
    Setpoint s;
    if (f.byte(static_cast<std::uint8_t>(c), 0, s)) got.push_back(s);
  }
  ASSERT_EQ(got.size(), 2u) << "the whole frames only";
  EXPECT_NEAR(got[0].pose[0] - cfg.platform.neutral.position.x(), 0.1, 1e-12);
  EXPECT_NEAR(got[0].pose[2] - cfg.platform.neutral.position.z(), -0.2, 1e-12);
  EXPECT_NEAR(got[1].pose[2] - cfg.platform.neutral.position.z(), 0.2, 1e-12);
  EXPECT_NEAR(got[1].pose[1], cfg.platform.neutral.position.y(), 1e-12) << "an axis of \"none\" leaves its DOF at neutral";
  // A cut frame without its header and bytes between frames are skipped
  // unseen (nothing was collected); X9999 (over 10 bits) is a frame given up.
  EXPECT_EQ(f.dropped(), 1u);
}

TEST(StringFilter, TheEncoderStewartctlUsesMakesWhatTheParserReads) {
  for (const char* enc : {"binary", "decimal"}) {
    for (const int bits : {8, 16, 24}) {
      const std::string format = std::string(enc) == "binary" ? kSimTools : "<65><Axis1a>;<Axis2a>;<Axis3a>;<Axis4a>;<Axis5a>;<Axis6a><10>";
      OutputFormat f;
      std::string why;
      ASSERT_TRUE(parse_output_format(format, std::string(enc) == "binary" ? OutputFormat::Encoding::kBinary
                                                                           : OutputFormat::Encoding::kDecimal,
                                      bits, f, why))
          << why;
      const std::uint32_t full = (1u << bits) - 1u;
      const std::array<std::uint32_t, 6> raw = {0, 1, full / 2, full - 1, full, full + 7};
      std::array<std::uint8_t, 128> buf{};
      const std::size_t n = encode_output_string(f, raw, buf);
      ASSERT_GT(n, 0u);
      if (std::string(enc) == "binary") {
        EXPECT_EQ(n, 4u + 6u * static_cast<std::size_t>(bits / 8));
      }
      OutputStringParser p(f);
      std::array<std::uint32_t, 6> back{};
      int frames = 0;
      for (std::size_t i = 0; i < n; ++i) frames += p.feed(buf[i], back) ? 1 : 0;
      ASSERT_EQ(frames, 1) << enc << " " << bits;
      for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(back[k], raw[k]) << enc << " " << bits << " axis " << k;
      EXPECT_EQ(back[5], full) << "clamped to full scale";
      EXPECT_EQ(encode_output_string(f, raw, std::span<std::uint8_t>(buf.data(), n - 1)), 0u) << "too small a buffer";
    }
  }
}

std::int64_t g_now = 0;
std::int64_t fake_now() noexcept { return g_now; }

Setpoint pose_from(Origin o, double x, const daemon::DaemonConfig& cfg) {
  Setpoint s;
  s.has_pose = true;
  s.origin = static_cast<std::uint8_t>(o);
  s.pose = {x, 0, cfg.platform.neutral.position.z(), 0, 0, 0};
  s.arrival_ns = g_now;
  s.host_time_ns = g_now;
  return s;
}

// One protocol drives at a time: while one streams, another's setpoints are
// counted and dropped (and a first-frame engage of it too); its commands
// still go through, to the runtime's mailbox; once the driver fell silent
// for the reference timeout the other takes over. Neither side allocates
// doing so.
TEST(HostReference, OneProtocolDrivesAtATimeAndTheOthersAreCounted) {
  const daemon::DaemonConfig cfg = config("format = \"" + kSimTools + "\"\n");
  HostReference ref(cfg, &fake_now);
  runtime::test::SimRig rig(cfg, &ref);
  rig.run(1);
  ASSERT_EQ(rig.runtime->state(), runtime::State::kParked);
  const long long before = stewart::test::allocations();
  g_now = 1000 * kMs;
  for (int k = 0; k < 50; ++k) {
    g_now += 16 * kMs;
    ASSERT_TRUE(ref.deliver(pose_from(Origin::kString, 0.01, cfg), *rig.runtime).setpoint);
    Setpoint other = pose_from(Origin::kStewart, 0.2, cfg);
    if (k == 10) other.command = Command::kPark;
    const HostReference::Delivery d = ref.deliver(other, *rig.runtime);
    EXPECT_TRUE(d.not_driving);
    EXPECT_FALSE(d.setpoint);
    EXPECT_EQ(d.command, k == 10) << "the other protocol's command goes through";
    ref.drain();
  }
  EXPECT_EQ(ref.not_driving(Origin::kStewart), 50u);
  EXPECT_EQ(ref.not_driving(Origin::kString), 0u);
  EXPECT_EQ(ref.commands_posted(Origin::kStewart), 1u);
  Setpoint engage = pose_from(Origin::kMoog, 0.2, cfg);
  engage.command = Command::kEngage;
  const HostReference::Delivery d = ref.deliver(engage, *rig.runtime);
  EXPECT_FALSE(d.command) << "a first-frame engage of a protocol not driving is dropped with its frame";
  EXPECT_EQ(ref.not_driving(Origin::kMoog), 1u);
  EXPECT_EQ(ref.commands_posted(Origin::kMoog), 0u);
  rig.run(2);
  EXPECT_EQ(rig.runtime->counters().commands, 1u) << "the park, and no engage";
  // The string falls silent: after the reference timeout the stewart
  // protocol drives.
  g_now += static_cast<std::int64_t>(cfg.watchdog.reference_timeout * 1e9) + kMs;
  for (int k = 0; k < 10; ++k) {
    g_now += 16 * kMs;
    ASSERT_TRUE(ref.deliver(pose_from(Origin::kStewart, 0.05, cfg), *rig.runtime).setpoint);
    ref.drain();
  }
  EXPECT_EQ(ref.not_driving(Origin::kStewart), 50u) << "taken now";
  EXPECT_EQ(stewart::test::allocations() - before, 0);
  g_now += 45 * kMs;  // past the interpolation delay (40 ms), inside the timeout
  trajectory::PoseSample out;
  ASSERT_TRUE(ref.sample(0, out));
  EXPECT_NEAR(out.pose.position.x(), 0.05, 1e-9) << "the string's setpoints are gone: the interpolator started afresh";
}

}  // namespace
}  // namespace stewart::host
