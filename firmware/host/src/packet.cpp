// The host protocol's wire format (see packet.hpp and docs/host-protocol.md).
#include "stewart/host/packet.hpp"

#include <bit>
#include <cstring>

namespace stewart::host {

namespace {

class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) noexcept : out_(out) {}
  void u8(std::uint8_t v) noexcept { out_[n_++] = v; }
  void u16(std::uint16_t v) noexcept { le(v, 2); }
  void u32(std::uint32_t v) noexcept { le(v, 4); }
  void u64(std::uint64_t v) noexcept { le(v, 8); }
  void f64(double v) noexcept { le(std::bit_cast<std::uint64_t>(v), 8); }
  void vec6(const std::array<double, 6>& v) noexcept {
    for (double x : v) f64(x);
  }
  void zeros(std::size_t k) noexcept {
    for (std::size_t i = 0; i < k; ++i) u8(0);
  }
  std::size_t size() const noexcept { return n_; }

 private:
  void le(std::uint64_t v, int bytes) noexcept {
    for (int i = 0; i < bytes; ++i) out_[n_++] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::span<std::uint8_t> out_;
  std::size_t n_ = 0;
};

// Reads from a span whose length the caller checked.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) noexcept : in_(in) {}
  std::uint8_t u8() noexcept { return in_[n_++]; }
  std::uint16_t u16() noexcept { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() noexcept { return le(8); }
  double f64() noexcept { return std::bit_cast<double>(le(8)); }
  void vec6(std::array<double, 6>& v) noexcept {
    for (double& x : v) x = f64();
  }
  std::size_t offset() const noexcept { return n_; }

 private:
  std::uint64_t le(int bytes) noexcept {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(in_[n_++]) << (8 * i);
    return v;
  }
  std::span<const std::uint8_t> in_;
  std::size_t n_ = 0;
};

}  // namespace

const char* to_string(Command c) noexcept {
  switch (c) {
    case Command::kNone: return "none";
    case Command::kEngage: return "engage";
    case Command::kPark: return "park";
    case Command::kReset: return "reset";
    case Command::kStop: return "stop";
    case Command::kInhibit: return "inhibit";
    case Command::kResume: return "resume";
    case Command::kRescue: return "rescue";
  }
  return "unknown";
}

const char* to_string(Reject r) noexcept {
  switch (r) {
    case Reject::kNone: return "accepted";
    case Reject::kTooShort: return "too-short";
    case Reject::kBadLength: return "bad-length";
    case Reject::kBadMagic: return "bad-magic";
    case Reject::kBadVersion: return "bad-version";
    case Reject::kBadFlags: return "bad-flags";
    case Reject::kBadCommand: return "bad-command";
    case Reject::kSourceNotAllowed: return "source-not-allowed";
    case Reject::kBadTag: return "bad-tag";
    case Reject::kReplayed: return "replayed";
    case Reject::kNonFinite: return "non-finite";
    case Reject::kVelocity: return "velocity";
    case Reject::kOutsidePoseBox: return "outside-pose-box";
    case Reject::kOutsideLegLimits: return "outside-leg-limits";
    case Reject::kStale: return "stale";
    case Reject::kQueueFull: return "queue-full";
  }
  return "unknown";
}

std::size_t host_packet_length(std::uint8_t flags) noexcept {
  if ((flags & ~kKnownFlags) != 0) return 0;
  if ((flags & kFlagVelocity) != 0 && (flags & kFlagPose) == 0) return 0;
  if ((flags & kFlagCue) != 0 && (flags & (kFlagPose | kFlagVelocity)) != 0) return 0;
  std::size_t n = kHeaderBytes + kTagBytes;
  if ((flags & (kFlagPose | kFlagCue)) != 0) n += kVec6Bytes;
  if ((flags & kFlagVelocity) != 0) n += kVec6Bytes;
  return n;
}

std::size_t encode_host_packet(const HostPacket& p, Mac* mac, std::span<std::uint8_t> out) noexcept {
  const std::size_t n = host_packet_length(p.flags);
  if (n == 0 || out.size() < n) return 0;
  Writer w(out);
  w.u32(kHostMagic);
  w.u8(p.version);
  w.u8(p.flags);
  w.u16(static_cast<std::uint16_t>(p.command));
  w.u32(p.sender);
  w.u32(0);
  w.u64(p.sequence);
  w.u64(static_cast<std::uint64_t>(p.host_time_ns));
  if (p.has_pose()) w.vec6(p.pose);
  if (p.has_velocity()) w.vec6(p.velocity);
  if (p.has_cue()) w.vec6(p.cue);
  const std::size_t body = w.size();
  auto tag = out.subspan(body).first<kTagBytes>();
  if (mac == nullptr)
    std::memset(tag.data(), 0, kTagBytes);
  else if (!mac->compute(out.first(body), tag))
    return 0;
  return n;
}

Reject decode_host_packet(std::span<const std::uint8_t> in, HostPacket& out) noexcept {
  if (in.size() < kMinHostPacket) return Reject::kTooShort;
  if (in.size() > kMaxHostPacket) return Reject::kBadLength;
  Reader r(in);
  if (r.u32() != kHostMagic) return Reject::kBadMagic;
  const std::uint8_t version = r.u8();
  if (version != kProtocolVersion) return Reject::kBadVersion;
  const std::uint8_t flags = r.u8();
  const std::size_t want = host_packet_length(flags);
  if (want == 0) return Reject::kBadFlags;
  if (in.size() != want) return Reject::kBadLength;
  const std::uint16_t command = r.u16();
  if (command > kMaxCommand) return Reject::kBadCommand;
  out.version = version;
  out.flags = flags;
  out.command = static_cast<Command>(command);
  out.sender = r.u32();
  if (r.u32() != 0) return Reject::kBadFlags;
  out.sequence = r.u64();
  out.host_time_ns = static_cast<std::int64_t>(r.u64());
  out.pose.fill(0.0);
  out.velocity.fill(0.0);
  out.cue.fill(0.0);
  if (out.has_pose()) r.vec6(out.pose);
  if (out.has_velocity()) r.vec6(out.velocity);
  if (out.has_cue()) r.vec6(out.cue);
  std::memcpy(out.tag.data(), in.data() + r.offset(), kTagBytes);
  return Reject::kNone;
}

bool tags_equal(std::span<const std::uint8_t, kTagBytes> a, std::span<const std::uint8_t, kTagBytes> b) noexcept {
  // Every byte is compared whatever the first difference: the time taken
  // says nothing about how much of a forged tag was right.
  unsigned diff = 0;
  for (std::size_t i = 0; i < kTagBytes; ++i) diff |= static_cast<unsigned>(a[i] ^ b[i]);
  return diff == 0;
}

std::size_t encode_telemetry(const Telemetry& t, Mac* mac, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kTelemetryBytes) return 0;
  Writer w(out);
  w.u32(kTelemetryMagic);
  w.u8(kTelemetryVersion);
  w.u8(t.state);
  w.u8(t.fault);
  w.u8(static_cast<std::uint8_t>(t.fault_leg));
  w.u64(t.sequence);
  w.u64(static_cast<std::uint64_t>(t.time_ns));
  w.u32(t.overruns);
  w.u8(t.flags);
  w.u8(static_cast<std::uint8_t>(kRejectSlots));
  w.u16(0);
  w.vec6(t.pose);
  w.vec6(t.pose_ref);
  w.vec6(t.q);
  w.vec6(t.tau);
  w.vec6(t.dq);
  w.vec6(t.eps);
  w.f64(t.max_abs_dq_engaged);
  w.u64(t.accepted_setpoints);
  w.u64(t.accepted_commands);
  w.u64(t.ignored_inhibited);
  for (std::uint64_t c : t.rejected) w.u64(c);
  w.f64(t.cycle_us);
  w.f64(t.worst_cycle_us);
  w.u32(t.refusals);
  w.u8(t.refusal);
  w.u8(t.refused_command);
  w.u8(static_cast<std::uint8_t>(t.refusal_leg));
  w.u8(0);
  w.u32(t.refusal_code);
  w.u32(t.safety_open);
  w.u32(t.safety_unknown);
  w.u32(t.safety_outputs);
  w.u8(t.safety_inputs);
  w.u8(t.safety_output_count);
  w.u16(0);
  w.u32(0);
  const std::size_t body = w.size();
  auto tag = out.subspan(body).first<kTagBytes>();
  if (mac == nullptr)
    std::memset(tag.data(), 0, kTagBytes);
  else if (!mac->compute(out.first(body), tag))
    return 0;
  return body + kTagBytes;
}

bool decode_telemetry(std::span<const std::uint8_t> in, Telemetry& t, std::span<std::uint8_t, kTagBytes> tag) noexcept {
  if (in.size() != kTelemetryBytes) return false;
  Reader r(in);
  if (r.u32() != kTelemetryMagic) return false;
  if (r.u8() != kTelemetryVersion) return false;
  t.state = r.u8();
  t.fault = r.u8();
  t.fault_leg = static_cast<std::int8_t>(r.u8());
  t.sequence = r.u64();
  t.time_ns = static_cast<std::int64_t>(r.u64());
  t.overruns = r.u32();
  t.flags = r.u8();
  if (r.u8() != kRejectSlots) return false;
  if (r.u16() != 0) return false;
  r.vec6(t.pose);
  r.vec6(t.pose_ref);
  r.vec6(t.q);
  r.vec6(t.tau);
  r.vec6(t.dq);
  r.vec6(t.eps);
  t.max_abs_dq_engaged = r.f64();
  t.accepted_setpoints = r.u64();
  t.accepted_commands = r.u64();
  t.ignored_inhibited = r.u64();
  for (std::uint64_t& c : t.rejected) c = r.u64();
  t.cycle_us = r.f64();
  t.worst_cycle_us = r.f64();
  t.refusals = r.u32();
  t.refusal = r.u8();
  t.refused_command = r.u8();
  t.refusal_leg = static_cast<std::int8_t>(r.u8());
  if (r.u8() != 0) return false;
  t.refusal_code = r.u32();
  t.safety_open = r.u32();
  t.safety_unknown = r.u32();
  t.safety_outputs = r.u32();
  t.safety_inputs = r.u8();
  t.safety_output_count = r.u8();
  if (r.u16() != 0 || r.u32() != 0) return false;
  std::memcpy(tag.data(), in.data() + r.offset(), kTagBytes);
  return true;
}

}  // namespace stewart::host
