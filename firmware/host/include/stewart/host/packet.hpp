// The host protocol's wire format (docs/host-protocol.md): setpoint/command
// packets from the host, status (telemetry) packets to it. Little-endian,
// fixed layouts, an HMAC-SHA256 tag over every byte before it.
//
// decode_host_packet() is the first stage of the receive path and the target
// of the fuzzer: pure, allocation-free, noexcept, defined for every input
// (any length, any bytes); it checks the structure only -- authentication,
// replay and the values are the PacketFilter's job (filter.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace stewart::host {

inline constexpr std::uint32_t kHostMagic = 0x48575453;       // "STWH" as bytes on the wire
inline constexpr std::uint32_t kTelemetryMagic = 0x54575453;  // "STWT"
inline constexpr std::uint8_t kProtocolVersion = 1;   // setpoint/command packets
inline constexpr std::uint8_t kTelemetryVersion = 3;  // status packets: 2 added the loop's timing and the refusals, 3 the safety lines
inline constexpr std::size_t kTagBytes = 32;                  // HMAC-SHA256, not truncated
inline constexpr std::size_t kHeaderBytes = 32;
inline constexpr std::size_t kVec6Bytes = 48;
inline constexpr std::size_t kMinHostPacket = kHeaderBytes + kTagBytes;                     // command only: 64
inline constexpr std::size_t kMaxHostPacket = kHeaderBytes + 2 * kVec6Bytes + kTagBytes;    // pose + velocity: 160

// Header flags.
inline constexpr std::uint8_t kFlagPose = 0x01;
inline constexpr std::uint8_t kFlagVelocity = 0x02;  // needs kFlagPose
// A motion cue instead of a pose (MDA): specific force x, y, z [m/s^2] and
// angular rate x, y, z [rad/s] in the vehicle's axes, for the on-board
// washout. Not with kFlagPose or kFlagVelocity.
inline constexpr std::uint8_t kFlagCue = 0x04;
inline constexpr std::uint8_t kKnownFlags = kFlagPose | kFlagVelocity | kFlagCue;
// A cue beyond these is rejected (as outside-pose-box: beyond what it may be).
inline constexpr double kMaxCueForce = 50.0;  // [m/s^2], about 5 g
inline constexpr double kMaxCueRate = 10.0;   // [rad/s]

enum class Command : std::uint16_t {
  kNone = 0,     // a setpoint only
  kEngage = 1,   // PARKED -> ENGAGING
  kPark = 2,     // ENGAGING/ENGAGED -> PARKING
  kReset = 3,    // clear a latched fault once its cause is gone
  kStop = 4,     // operator stop: SAFE_STOP (a latched fault)
  kInhibit = 5,  // ignore setpoints: the reference holds where it is until kResume
  kResume = 6,   // follow setpoints again
  kRescue = 7,   // FAULT_HOLD: lower the platform slowly to park (docs/safety.md, "Rescue lowering")
};
inline constexpr std::uint16_t kMaxCommand = 7;
const char* to_string(Command c) noexcept;

// Why a packet was dropped; every one is counted (Reject::kNone = accepted).
// The values are the telemetry's counter slots: keep them stable.
enum class Reject : std::uint8_t {
  kNone = 0,
  kTooShort = 1,         // shorter than header + tag
  kBadLength = 2,        // length does not match the flags (or longer than the largest packet)
  kBadMagic = 3,
  kBadVersion = 4,
  kBadFlags = 5,         // unknown flag bits, a velocity without a pose, or reserved bytes not zero
  kBadCommand = 6,       // unknown command code
  kSourceNotAllowed = 7, // source address outside [host] allow
  kBadTag = 8,           // HMAC tag does not verify
  kReplayed = 9,         // sequence number seen before, or older than the replay window
  kNonFinite = 10,       // NaN or infinity in the pose or velocity, or a negative host time
  kVelocity = 11,        // setpoint velocity above max_velocity_ratio x [limits] velocity
  kOutsidePoseBox = 12,  // pose outside [limits] pose_min..pose_max, or a cue beyond kMaxCueForce / kMaxCueRate
  kOutsideLegLimits = 13,// a leg of the pose (IK) outside the platform's soft limits
  kStale = 14,           // host time not after the newest setpoint's (reordered or duplicated)
  kQueueFull = 15,       // the loop had not taken the previous packets yet
};
inline constexpr std::size_t kRejectSlots = 16;  // slot 0 of the telemetry counters is the total
const char* to_string(Reject r) noexcept;

struct HostPacket {
  std::uint8_t version = kProtocolVersion;
  std::uint8_t flags = 0;
  Command command = Command::kNone;
  std::uint32_t sender = 0;          // the sender's id: its own replay window (random per sender process)
  std::uint64_t sequence = 0;
  std::int64_t host_time_ns = 0;
  std::array<double, 6> pose{};      // X, Y, Z [m], alpha, beta, gamma [rad] (kFlagPose)
  std::array<double, 6> velocity{};  // their time derivatives (kFlagVelocity)
  std::array<double, 6> cue{};       // specific force [m/s^2], angular rate [rad/s] (kFlagCue)
  std::array<std::uint8_t, kTagBytes> tag{};
  bool has_cue() const noexcept { return (flags & kFlagCue) != 0; }
  bool has_pose() const noexcept { return (flags & kFlagPose) != 0; }
  bool has_velocity() const noexcept { return (flags & kFlagVelocity) != 0; }
};

// Length of a packet with these flags (0 for invalid flags).
std::size_t host_packet_length(std::uint8_t flags) noexcept;

// Message authentication: the tag of `data` (HMAC-SHA256 with OpenSSL in
// hmac.hpp). False when it could not be computed (then nothing verifies).
class Mac {
 public:
  virtual ~Mac() = default;
  virtual bool compute(std::span<const std::uint8_t> data, std::span<std::uint8_t, kTagBytes> out) noexcept = 0;
};

// Writes `p` (tag computed with `mac`, zeros when null) into `out`; returns
// the length, or 0 when out is too small, the flags are invalid or the tag
// could not be computed.
std::size_t encode_host_packet(const HostPacket& p, Mac* mac, std::span<std::uint8_t> out) noexcept;

// Structure only: length, magic, version, flags, command. On kNone, `out`
// holds the fields (values unchecked) and the tag.
Reject decode_host_packet(std::span<const std::uint8_t> in, HostPacket& out) noexcept;

// Constant-time comparison of two tags.
bool tags_equal(std::span<const std::uint8_t, kTagBytes> a, std::span<const std::uint8_t, kTagBytes> b) noexcept;

// ------------------------------------------------------------------ telemetry

inline constexpr std::uint8_t kTelemetryInhibited = 0x01;
inline constexpr std::uint8_t kTelemetryAuthRequired = 0x02;
inline constexpr std::uint8_t kTelemetryStreaming = 0x04;  // setpoints are arriving (within reference_timeout)

struct Telemetry {
  std::uint8_t state = 0;        // stewart::runtime::State
  std::uint8_t fault = 0;        // stewart::runtime::Fault
  std::int8_t fault_leg = -1;
  std::uint8_t flags = 0;
  std::uint64_t sequence = 0;
  std::int64_t time_ns = 0;      // loop time since start
  std::uint32_t overruns = 0;
  std::array<double, 6> pose{}, pose_ref{}, q{}, tau{}, dq{}, eps{};
  double max_abs_dq_engaged = 0.0;
  std::uint64_t accepted_setpoints = 0;
  std::uint64_t accepted_commands = 0;
  std::uint64_t ignored_inhibited = 0;
  std::array<std::uint64_t, kRejectSlots> rejected{};  // [0] total, [r] by Reject r
  double cycle_us = 0.0;         // the newest cycle's work [µs]
  double worst_cycle_us = 0.0;   // the longest cycle's work since start [µs]
  std::uint32_t refusals = 0;    // operator commands the runtime refused, since start
  // The newest refusal: stewart::runtime::CommandRefusal (0 none), the
  // OperatorCommand refused, the leg (-1 none), the code (a drive's:
  // hal::Refusal << 16 | its code).
  std::uint8_t refusal = 0;
  std::uint8_t refused_command = 0;
  std::int8_t refusal_leg = -1;
  std::uint32_t refusal_code = 0;
  // The [safety] lines (runtime/safety.hpp), bit 0 = input or output 1 as
  // stewartd --check-config numbers them, and so on: inputs open
  // (debounced), inputs their source has not confirmed, outputs on; and how
  // many of each are configured.
  std::uint32_t safety_open = 0;
  std::uint32_t safety_unknown = 0;
  std::uint32_t safety_outputs = 0;
  std::uint8_t safety_inputs = 0;
  std::uint8_t safety_output_count = 0;
};

inline constexpr std::size_t kTelemetryBytes = 352 + 8 * kRejectSlots + 48 + kTagBytes;  // 560

std::size_t encode_telemetry(const Telemetry& t, Mac* mac, std::span<std::uint8_t> out) noexcept;
// Structure only (magic, version, length, the counter count, reserved bytes
// zero); the tag is copied out for the caller to verify.
bool decode_telemetry(std::span<const std::uint8_t> in, Telemetry& out,
                      std::span<std::uint8_t, kTagBytes> tag) noexcept;

}  // namespace stewart::host
