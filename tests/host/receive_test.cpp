// The authenticated receive path (PacketFilter with HMAC-SHA256) and the
// loop side: every rejection reason through process(), 10 000 hostile
// packets all rejected and counted by reason while valid setpoints still get
// through, the allow-list, per-sender replay windows; commands straight to
// the runtime's mailbox (a stop with the ring full), inhibit and resume in
// their order among the setpoints, and zero allocations on either side.
#include "support/alloc_counter.hpp"

#include <cmath>
#include <numbers>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "stewart/host/hmac.hpp"
#include "stewart/host/host_interface.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/config_loader.hpp"
#include "runtime/fixture.hpp"

namespace stewart::host {
namespace {

constexpr std::int64_t kMs = 1'000'000;

daemon::DaemonConfig config() {
  auto r = daemon::load_daemon_config(STEWART_CONFIG_DIR "/stewartd.toml");
  EXPECT_TRUE(r.ok());
  daemon::DaemonConfig c = *r.value;
  c.host.enable = true;
  c.host.require_auth = true;
  return c;
}

const std::vector<std::uint8_t> kKey(32, 0x5a);

// A pose inside the pose box that the legs cannot reach (grid search).
Vec6 unreachable_in_box(const daemon::DaemonConfig& c) {
  const Vec6 lo = c.limits.pose_min, hi = c.limits.pose_max;
  for (int k = 0; k < 15625; ++k) {
    Vec6 x;
    int n = k;
    for (int i = 0; i < 6; ++i, n /= 5) x(i) = lo(i) + (hi(i) - lo(i)) * (n % 5) / 4.0;
    const LegVec q = leg_lengths(c.platform.geometry, Pose::from_vec(x));
    if (q.minCoeff() < c.platform.limits.soft_min || q.maxCoeff() > c.platform.limits.soft_max) return x;
  }
  ADD_FAILURE() << "every pose of the grid is reachable";
  return c.platform.neutral.as_vec();
}

struct Sender {
  explicit Sender(const std::vector<std::uint8_t>& key = kKey) : mac(key) {}
  HmacSha256 mac;
  std::uint32_t id = 77;
  std::uint64_t seq = 1000;
  std::int64_t time = 0;
  // A motion cue (MDA on our protocol): specific force, angular rate.
  std::vector<std::uint8_t> cue(const std::array<double, 6>& c) {
    HostPacket p;
    p.flags = kFlagCue;
    p.sender = id;
    p.sequence = ++seq;
    time += 10 * kMs;
    p.host_time_ns = time;
    p.cue = c;
    std::vector<std::uint8_t> b(kMaxHostPacket);
    b.resize(encode_host_packet(p, &mac, b));
    return b;
  }
  std::vector<std::uint8_t> packet(const Vec6& x, Command c = Command::kNone, bool pose = true, const Vec6& v = Vec6::Zero()) {
    HostPacket p;
    p.flags = pose ? (kFlagPose | kFlagVelocity) : 0;
    p.command = c;
    p.sender = id;
    p.sequence = ++seq;
    time += 10 * kMs;
    p.host_time_ns = time;
    for (int i = 0; i < 6; ++i) {
      p.pose[static_cast<std::size_t>(i)] = x(i);
      p.velocity[static_cast<std::size_t>(i)] = v(i);
    }
    std::vector<std::uint8_t> b(kMaxHostPacket);
    b.resize(encode_host_packet(p, &mac, b));
    return b;
  }
};

class Receive : public ::testing::Test {
 protected:
  daemon::DaemonConfig cfg = config();
  HmacSha256 mac{kKey};
  Vec6 neutral = cfg.platform.neutral.as_vec();
  Sender host;
  std::int64_t now = 1'000'000 * kMs;
  Reject feed(PacketFilter& f, const std::vector<std::uint8_t>& b, std::uint32_t src = 0x7f000001) {
    Setpoint s;
    now += kMs;
    return f.process(b, src, now, s);
  }
};

TEST_F(Receive, ValidSetpointIsAccepted) {
  PacketFilter f(cfg, &mac);
  Setpoint s;
  ASSERT_EQ(f.process(host.packet(neutral), 0x7f000001, now, s), Reject::kNone);
  EXPECT_TRUE(s.has_pose);
  EXPECT_TRUE(s.new_stream);
  EXPECT_EQ(s.pose[2], neutral(2));
  EXPECT_EQ(f.counters().accepted_setpoints.load(), 1u);
}

// Cues: taken as a cue for the washout (not a pose; any values within
// their range, unlike a pose's box); NaN and beyond range rejected.
TEST_F(Receive, ACueIsACueSetpointWithinItsRange) {
  PacketFilter f(cfg, &mac);
  Setpoint s;
  ASSERT_EQ(f.process(host.cue({-3.0, 0.5, 9.81, 0.1, -0.2, 0.3}), 0x7f000001, now, s), Reject::kNone);
  EXPECT_TRUE(s.has_cue);
  EXPECT_FALSE(s.has_pose);
  EXPECT_TRUE(s.new_stream);
  EXPECT_EQ(s.cue[0], -3.0);
  EXPECT_EQ(s.cue[5], 0.3);
  EXPECT_EQ(f.counters().accepted_setpoints.load(), 1u);
  EXPECT_EQ(feed(f, host.cue({std::nan(""), 0, 9.81, 0, 0, 0})), Reject::kNonFinite);
  EXPECT_EQ(feed(f, host.cue({0, 0, kMaxCueForce + 1.0, 0, 0, 0})), Reject::kOutsidePoseBox);
  EXPECT_EQ(feed(f, host.cue({0, 0, 9.81, 0, -(kMaxCueRate + 0.1), 0})), Reject::kOutsidePoseBox);
  EXPECT_EQ(feed(f, host.cue({0, 0, 9.81, 0, 0, 0})), Reject::kNone);
}

TEST_F(Receive, EveryValueRejection) {
  PacketFilter f(cfg, &mac);
  ASSERT_EQ(feed(f, host.packet(neutral)), Reject::kNone);
  Vec6 x = neutral;
  x(3) = std::nan("");
  EXPECT_EQ(feed(f, host.packet(x)), Reject::kNonFinite);
  Vec6 v = Vec6::Zero();
  v(0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(feed(f, host.packet(neutral, Command::kNone, true, v)), Reject::kNonFinite);
  v(0) = 2.01 * cfg.limits.velocity(0);
  EXPECT_EQ(feed(f, host.packet(neutral, Command::kNone, true, v)), Reject::kVelocity);
  x = neutral;
  x(0) = cfg.limits.pose_max(0) + 1e-6;
  EXPECT_EQ(feed(f, host.packet(x)), Reject::kOutsidePoseBox);
  x = neutral;
  x(2) = 1e300;
  EXPECT_EQ(feed(f, host.packet(x)), Reject::kOutsidePoseBox);
  // Inside the box, but the legs cannot reach.
  x = unreachable_in_box(cfg);
  EXPECT_EQ(feed(f, host.packet(x)), Reject::kOutsideLegLimits);
  // Not after the newest setpoint's host time.
  host.time = 0;  // the next packet is stamped 10 ms: the newest accepted setpoint's time
  EXPECT_EQ(feed(f, host.packet(neutral)), Reject::kStale);
  // Tag, replay.
  auto b = host.packet(neutral);
  auto forged = b;
  forged.back() = static_cast<std::uint8_t>(forged.back() ^ 1u);
  EXPECT_EQ(feed(f, forged), Reject::kBadTag);
  EXPECT_EQ(feed(f, b), Reject::kNone);  // the forged copy did not consume its sequence number
  EXPECT_EQ(feed(f, b), Reject::kReplayed);
  EXPECT_EQ(f.rejected(Reject::kNonFinite), 2u);
  EXPECT_EQ(f.rejected_total(), 9u);
}

TEST_F(Receive, AllowListDropsOtherSourcesFirst) {
  cfg.host.allow_parsed = {runtime::HostAllow{0x0a000000, 8}, runtime::HostAllow{0xc0a80105, 32}};
  PacketFilter f(cfg, &mac);
  EXPECT_EQ(feed(f, host.packet(neutral), 0x0a010203), Reject::kNone);
  EXPECT_EQ(feed(f, host.packet(neutral), 0xc0a80105), Reject::kNone);
  EXPECT_EQ(feed(f, host.packet(neutral), 0xc0a80106), Reject::kSourceNotAllowed);
  EXPECT_EQ(feed(f, {1, 2, 3}, 0x7f000001), Reject::kSourceNotAllowed);
}

TEST_F(Receive, EachSenderHasItsOwnReplayWindow) {
  PacketFilter f(cfg, &mac);
  Sender ctl;
  ctl.id = 5;
  ctl.seq = 1'000'000'000;  // far ahead of the streaming host's numbers
  EXPECT_EQ(feed(f, host.packet(neutral)), Reject::kNone);
  EXPECT_EQ(feed(f, ctl.packet(neutral, Command::kPark, false)), Reject::kNone);
  EXPECT_EQ(feed(f, host.packet(neutral)), Reject::kNone);
  auto replay = ctl.packet(neutral, Command::kEngage, false);
  EXPECT_EQ(feed(f, replay), Reject::kNone);
  EXPECT_EQ(feed(f, replay), Reject::kReplayed);
}

TEST_F(Receive, WithoutAuthTagsAreNotChecked) {
  cfg.host.require_auth = false;
  PacketFilter f(cfg, nullptr);
  auto b = host.packet(neutral);
  b.back() ^= 0xff;
  EXPECT_EQ(feed(f, b), Reject::kNone);
  EXPECT_EQ(feed(f, b), Reject::kReplayed);  // replay protection stays
}

// 10 000 hostile packets of every kind, interleaved with a valid 100 Hz
// stream: every hostile one rejected, counted under its reason, every valid
// one accepted.
TEST_F(Receive, TenThousandHostilePacketsAreAllRejectedAndCounted) {
  PacketFilter f(cfg, &mac);
  std::mt19937_64 rng(2024);
  Sender attacker;  // knows the key (a buggy host): its bad values must be caught on content
  attacker.id = 9;
  Sender outsider(std::vector<std::uint8_t>(32, 0x11));  // the wrong key
  std::vector<std::uint8_t> seen = host.packet(neutral);
  ASSERT_EQ(feed(f, seen), Reject::kNone);
  std::map<Reject, std::uint64_t> expected;
  std::uint64_t valid = 1;
  const Vec6 box_hi = cfg.limits.pose_max, box_lo = cfg.limits.pose_min, unreachable = unreachable_in_box(cfg);
  for (int k = 0; k < 10000; ++k) {
    if (k % 20 == 0) {
      ASSERT_EQ(feed(f, host.packet(neutral)), Reject::kNone) << k;
      ++valid;
    }
    std::vector<std::uint8_t> b = attacker.packet(neutral);
    Reject want = Reject::kNone;
    const int i = static_cast<int>(rng() % 6);
    Vec6 x = neutral, v = Vec6::Zero();
    switch (rng() % 16) {
      case 0: b.resize(rng() % kMinHostPacket); for (auto& c : b) c = static_cast<std::uint8_t>(rng()); want = Reject::kTooShort; break;
      case 1:
        b.resize(kMinHostPacket + rng() % 200);
        for (auto& c : b) c = static_cast<std::uint8_t>(rng());
        b[0] = 'X';
        want = b.size() > kMaxHostPacket ? Reject::kBadLength : Reject::kBadMagic;
        break;
      case 2: b.resize(b.size() - 1 - rng() % 40); want = Reject::kBadLength; break;
      case 3: b[4] = static_cast<std::uint8_t>(2 + rng() % 250); want = Reject::kBadVersion; break;
      case 4: b[5] = 0x10; want = Reject::kBadFlags; break;
      case 5: b[6] = 9; want = Reject::kBadCommand; break;
      case 6: b[40] = static_cast<std::uint8_t>(b[40] ^ 0x40u); want = Reject::kBadTag; break;  // a pose bit flipped in transit
      case 7: b = outsider.packet(neutral); want = Reject::kBadTag; break;
      case 8: b = seen; want = Reject::kReplayed; break;
      case 9: x(i) = std::nan(""); b = attacker.packet(x); want = Reject::kNonFinite; break;
      case 10: v(i) = -std::numeric_limits<double>::infinity(); b = attacker.packet(neutral, Command::kNone, true, v); want = Reject::kNonFinite; break;
      case 11: x(i) = 1e308; b = attacker.packet(x); want = Reject::kOutsidePoseBox; break;
      case 12: x(i) = (rng() % 2) ? box_hi(i) + 1e-3 : box_lo(i) - 1e-3; b = attacker.packet(x); want = Reject::kOutsidePoseBox; break;
      case 13: b = attacker.packet(unreachable); want = Reject::kOutsideLegLimits; break;
      case 14: v(i) = 1e3; b = attacker.packet(neutral, Command::kEngage, true, v); want = Reject::kVelocity; break;
      case 15: b.resize(kMaxHostPacket + 1 + rng() % 1000, 0); want = Reject::kBadLength; break;
    }
    ASSERT_EQ(feed(f, b), want) << "packet " << k;
    ++expected[want];
  }
  EXPECT_EQ(f.rejected_total(), 10000u);
  for (const auto& [r, n] : expected) EXPECT_EQ(f.rejected(r), n) << to_string(r);
  EXPECT_EQ(f.counters().accepted_setpoints.load(), valid);
  EXPECT_EQ(f.counters().accepted_commands.load(), 0u);
}

std::int64_t g_now = 0;
std::int64_t fake_now() noexcept { return g_now; }

// A runtime on the simulated plant, PARKED: the mailbox deliver() posts to,
// and the cycles that take what was posted.
struct Parked {
  Parked(const daemon::DaemonConfig& cfg, runtime::ReferenceSource& ref) : rig(cfg, &ref) { step(); }
  void step() { rig.run(rig.loop->stats().cycles + 1); }
  runtime::Runtime& rt() { return *rig.runtime; }
  runtime::test::SimRig rig;
};

Setpoint pose_at(const daemon::DaemonConfig& cfg, double x, std::int64_t host_ns) {
  Setpoint s;
  s.has_pose = true;
  s.pose = {x, 0, cfg.platform.neutral.position.z(), 0, 0, 0};
  s.host_time_ns = host_ns;
  s.arrival_ns = g_now;
  return s;
}

// Commands never wait behind setpoints: with the ring full (the loop has
// not drained it), the setpoints that find no room are dropped and counted,
// and a stop, alone or riding on such a setpoint, still reaches the
// runtime's mailbox and is taken by the next cycle.
TEST(HostReference, AStopIsTakenByTheNextCycleWithTheRingFull) {
  daemon::DaemonConfig cfg = config();
  HostReference ref(cfg, &fake_now);
  Parked p(cfg, ref);
  ASSERT_EQ(p.rt().state(), runtime::State::kParked);
  g_now = 1000 * kMs;
  for (int k = 0; k < 300; ++k) {
    const HostReference::Delivery d = ref.deliver(pose_at(cfg, 0.0, k * kMs), p.rt());
    EXPECT_EQ(d.setpoint, k < 256) << k;
    EXPECT_EQ(d.queue_full, k >= 256) << k;
  }
  EXPECT_EQ(ref.queue_full(Origin::kStewart), 44u);
  Setpoint stop = pose_at(cfg, 0.0, 300 * kMs);
  stop.command = Command::kStop;
  const HostReference::Delivery d = ref.deliver(stop, p.rt());
  EXPECT_TRUE(d.queue_full);
  EXPECT_TRUE(d.command);
  EXPECT_EQ(ref.commands_posted(Origin::kStewart), 1u);
  p.step();
  EXPECT_EQ(p.rt().fault().fault, runtime::Fault::kOperatorStop) << "taken by the next cycle";
  EXPECT_EQ(p.rt().state(), runtime::State::kParked) << "a stop when parked latches the fault";
}

TEST(HostReference, CommandsGoToTheRuntimeAndInhibitHolds) {
  daemon::DaemonConfig cfg = config();
  HostReference ref(cfg, &fake_now);
  Parked p(cfg, ref);
  g_now = 1000 * kMs;
  Setpoint s = pose_at(cfg, 0.1, 0);
  s.new_stream = true;
  ASSERT_TRUE(ref.deliver(s, p.rt()).setpoint);
  Setpoint c;
  c.command = Command::kEngage;
  EXPECT_TRUE(ref.deliver(c, p.rt()).command);
  c.command = Command::kPark;
  EXPECT_TRUE(ref.deliver(c, p.rt()).command);
  p.step();
  EXPECT_EQ(p.rt().counters().commands, 2u) << "both taken by the same cycle";
  EXPECT_EQ(p.rt().counters().commands_superseded, 1u) << "the engage, beside a park";
  EXPECT_EQ(p.rt().state(), runtime::State::kParked);
  ref.drain();
  trajectory::PoseSample out;
  ASSERT_TRUE(ref.sample(0, out));
  EXPECT_EQ(out.pose.position.x(), 0.1);
  // Inhibit: setpoints are ignored (counted), the pose holds, no timeout.
  c.command = Command::kInhibit;
  EXPECT_TRUE(ref.deliver(c, p.rt()).command);
  EXPECT_TRUE(ref.inhibit_requested());
  EXPECT_FALSE(ref.inhibited()) << "the loop side until its next drain";
  EXPECT_TRUE(ref.deliver(pose_at(cfg, 0.2, 10 * kMs), p.rt()).ignored);
  ref.drain();
  EXPECT_TRUE(ref.inhibited());
  EXPECT_EQ(ref.ignored_inhibited(), 1u);
  g_now += 5000 * kMs;
  ASSERT_TRUE(ref.sample(0, out));
  EXPECT_EQ(out.pose.position.x(), 0.1);
  c.command = Command::kResume;
  EXPECT_TRUE(ref.deliver(c, p.rt()).command);
  ref.drain();
  EXPECT_FALSE(ref.inhibited());
  EXPECT_FALSE(ref.sample(0, out));  // nothing since resume: the runtime's timeout applies
  EXPECT_EQ(ref.commands_posted(Origin::kStewart), 4u);
  EXPECT_EQ(p.rt().counters().commands, 2u) << "inhibit and resume are the reference's, not the runtime's";
}

// inhibit and resume keep their place among the setpoints however many
// arrive between two drains: a setpoint before the inhibit is cleared by the
// resume (as if drained between them), one between them is ignored, one
// after the resume is played from afresh. Also when the resume comes with
// no setpoint after it: what came before it is cleared.
TEST(HostReference, InhibitAndResumeKeepTheirOrderAmongTheSetpoints) {
  daemon::DaemonConfig cfg = config();
  HostReference ref(cfg, &fake_now);
  Parked p(cfg, ref);
  g_now = 1000 * kMs;
  Setpoint inhibit, resume;
  inhibit.command = Command::kInhibit;
  resume.command = Command::kResume;
  ASSERT_TRUE(ref.deliver(pose_at(cfg, 0.1, 0), p.rt()).setpoint);
  ref.deliver(inhibit, p.rt());
  EXPECT_TRUE(ref.deliver(pose_at(cfg, 0.2, 20 * kMs), p.rt()).ignored);
  ref.deliver(resume, p.rt());
  ASSERT_TRUE(ref.deliver(pose_at(cfg, 0.3, 40 * kMs), p.rt()).setpoint);
  ref.drain();
  EXPECT_FALSE(ref.inhibited());
  trajectory::PoseSample out;
  ASSERT_TRUE(ref.sample(0, out));
  EXPECT_EQ(out.pose.position.x(), 0.3) << "only the setpoint after the resume is left";
  // A setpoint, inhibit and resume between two drains, nothing after them.
  ASSERT_TRUE(ref.deliver(pose_at(cfg, 0.15, 60 * kMs), p.rt()).setpoint);
  ref.deliver(inhibit, p.rt());
  ref.deliver(resume, p.rt());
  ref.drain();
  EXPECT_FALSE(ref.sample(0, out)) << "the resume cleared what came before it";
  EXPECT_EQ(ref.ignored_inhibited(), 1u);
}

// The loop side (drain, sample, publish) and the receiver side (deliver)
// allocate nothing, over 100 000 cycles with a 1 kHz stream and inhibit and
// resume flowing in.
TEST(HostReference, LoopSideAllocatesNothing) {
  daemon::DaemonConfig cfg = config();
  HostReference ref(cfg, &fake_now);
  Parked p(cfg, ref);
  Seqlock<LoopSnapshot> snap;
  g_now = 0;
  Setpoint s;
  s.has_pose = true;
  s.has_velocity = true;
  s.pose = {0, 0, cfg.platform.neutral.position.z(), 0, 0, 0};
  trajectory::PoseSample out;
  const long long before = stewart::test::allocations();
  std::uint64_t sampled = 0;
  for (int k = 0; k < 100000; ++k) {
    g_now += kMs;
    s.host_time_ns = g_now - 3 * kMs;
    s.arrival_ns = g_now;
    s.pose[0] = 0.05 * std::sin(static_cast<double>(k) * 1e-3);
    s.command = (k % 1000 == 0) ? Command::kInhibit : (k % 1000 == 500 ? Command::kResume : Command::kNone);
    ref.deliver(s, p.rt());
    ref.drain();
    sampled += ref.sample(0, out) ? 1 : 0;
    LoopSnapshot ls;
    ls.pose[0] = out.pose.position.x();
    snap.store(ls);
  }
  EXPECT_EQ(stewart::test::allocations() - before, 0);
  EXPECT_GT(sampled, 90000u);
}

// What the loop publishes reaches the telemetry: the cycle's work time (and
// the longest so far), the overruns, and the runtime's refusals of operator
// commands, from the log record of each cycle, through the wire format.
TEST(HostInterface, OnCycleCarriesTheLoopsTimingAndRefusalsIntoTelemetry) {
  daemon::DaemonConfig cfg = config();
  cfg.host.key = kKey;
  cfg.host.port = 0;  // ephemeral ports: other tests may run beside this one
  cfg.host.stewart_port = 0;
  HostInterface host(cfg, &fake_now);
  ASSERT_EQ(host.error(), "");
  Parked p(cfg, host.source());
  runtime::LogRecord rec;
  rec.t = 1.5;
  rec.state = runtime::State::kEngaged;
  rec.overruns = 3;
  rec.cycle_us = 12.5;
  rec.refusals = 1;
  rec.refusal = static_cast<std::uint8_t>(runtime::CommandRefusal::kFaultLatched);
  rec.refused_command = static_cast<std::uint8_t>(runtime::OperatorCommand::kEngage);
  host.on_cycle(p.rt(), rec);
  rec.t = 1.501;
  rec.cycle_us = 4.25;
  rec.refusals = 2;
  rec.refusal = static_cast<std::uint8_t>(runtime::CommandRefusal::kFaultPersists);
  rec.refused_command = static_cast<std::uint8_t>(runtime::OperatorCommand::kReset);
  rec.refusal_leg = 3;
  rec.refusal_code = 0x00020005;
  rec.safety_open = 0x3;
  rec.safety_unknown = 0x2;
  rec.safety_outputs = 0x4;
  host.on_cycle(p.rt(), rec);
  const Telemetry t = host.telemetry();
  EXPECT_EQ(t.state, static_cast<std::uint8_t>(runtime::State::kEngaged));
  EXPECT_EQ(t.time_ns, 1'501'000'000);
  EXPECT_EQ(t.overruns, 3u);
  EXPECT_EQ(t.cycle_us, 4.25) << "the newest cycle's";
  EXPECT_EQ(t.worst_cycle_us, 12.5) << "the longest so far";
  EXPECT_EQ(t.refusals, 2u);
  EXPECT_EQ(t.refusal, static_cast<std::uint8_t>(runtime::CommandRefusal::kFaultPersists));
  EXPECT_EQ(t.refused_command, static_cast<std::uint8_t>(runtime::OperatorCommand::kReset));
  EXPECT_EQ(t.refusal_leg, 3);
  EXPECT_EQ(t.refusal_code, 0x00020005u);
  // As the host reads it.
  std::uint8_t buf[kTelemetryBytes];
  HmacSha256 mac(kKey);
  ASSERT_EQ(encode_telemetry(t, &mac, buf), kTelemetryBytes);
  Telemetry u;
  std::array<std::uint8_t, kTagBytes> tag{};
  ASSERT_TRUE(decode_telemetry(buf, u, tag));
  EXPECT_EQ(u.worst_cycle_us, 12.5);
  EXPECT_EQ(u.refusal_leg, 3);
  EXPECT_EQ(u.refusal_code, 0x00020005u);
  EXPECT_EQ(u.safety_open, 0x3u) << "the record's safety masks, as sent";
  EXPECT_EQ(u.safety_unknown, 0x2u);
  EXPECT_EQ(u.safety_outputs, 0x4u);
  EXPECT_EQ(u.safety_inputs, 0) << "this runtime has no [safety] lines";
}

// MDA cues (the Moog protocol's MDA mode): the loop side runs the on-board
// washout on the newest cue, held, once per sample(); a sustained forward
// specific force pitches the reference nose up (beta < 0) and surges it; no
// cue for the reference timeout: no reference (the runtime holds, then
// parks); a pose setpoint afterwards goes back to the interpolator. 60 Hz
// cues, 1 kHz samples, and not one allocation on the way.
TEST(HostReference, CuesGoThroughTheWashoutWithoutAllocating) {
  daemon::DaemonConfig cfg = config();
  HostReference ref(cfg, &fake_now);
  Parked p(cfg, ref);
  g_now = 0;
  Setpoint cue;
  cue.has_cue = true;
  cue.cue = {2.0, 0.0, 9.81, 0.0, 0.0, 0.0};
  trajectory::PoseSample out;
  double max_x = 0.0;
  const long long before = stewart::test::allocations();
  for (int k = 0; k < 3000; ++k) {
    g_now += kMs;
    if (k % 17 == 0) {
      cue.arrival_ns = g_now;
      cue.host_time_ns = g_now;
      ASSERT_TRUE(ref.deliver(cue, p.rt()).setpoint);
    }
    ref.drain();
    ASSERT_TRUE(ref.sample(0, out)) << k;
    max_x = std::max(max_x, out.pose.position.x() - cfg.platform.neutral.position.x());
  }
  EXPECT_EQ(stewart::test::allocations() - before, 0);
  EXPECT_GT(max_x, 0.05) << "the onset surges the platform forward";
  EXPECT_LT(out.pose.angles.y(), -3.0 * std::numbers::pi / 180.0) << "nose up after 3 s at 3 deg/s";
  // The cues stop: no reference once reference_timeout has passed.
  g_now += static_cast<std::int64_t>(cfg.watchdog.reference_timeout * 1e9) + kMs;
  EXPECT_FALSE(ref.sample(0, out));
}

}  // namespace
}  // namespace stewart::host
