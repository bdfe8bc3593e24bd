// The Moog 6DOF2000E Ethernet interface's wire format, as MCIS,
// PlatformCommander and other motion-cueing hosts speak it (facts:
// ../shared/docs/motion-base-practice.md; our mapping: docs/host-protocol.md,
// "Moog 6DOF2000E mode"). UDP, big-endian 32-bit words:
//   command (host -> base), 32 bytes: the Motion Command Word (unsigned),
//     six IEEE-754 singles (DOF mode: roll, pitch, heave, surge, yaw,
//     lateral [rad, m]; LENGTH mode: six actuator lengths; MDA mode: ours,
//     see below), a spare word (0);
//   status (base -> host), 40 bytes: the latched fault word, the discrete
//     I/O word, the machine state word, six singles (the DOF feedback in the
//     command's order), a spare word.
// The public facts do not give the MDA and LENGTH payloads; ours (marked so
// in docs/host-protocol.md): MDA words 1-6 = specific force x, y, z [m/s^2]
// (vehicle axes: x forward, y left, z up; at rest 0, 0, +g) and angular rate
// about x, y, z [rad/s]; LENGTH words 1-6 = legs 1..6 [m], absolute.
//
// decode_command() is the receive path's first stage and a fuzz target:
// pure, allocation-free, noexcept, defined for every input.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "stewart/model/types.hpp"
#include "stewart/runtime/faults.hpp"
#include "stewart/runtime/log_record.hpp"

namespace stewart::host::moog {

inline constexpr std::size_t kCommandBytes = 32;
inline constexpr std::size_t kStatusBytes = 40;
inline constexpr std::uint16_t kDefaultPort = 991;  // where MCIS sends

// Motion Command Words.
enum class Mcw : std::uint32_t {
  kDisable = 220,
  kPark = 210,
  kLowLimitEnable = 200,
  kLowLimitDisable = 190,
  kEngage = 180,
  kStart = 175,
  kLengthMode = 172,
  kDofMode = 170,
  kReset = 160,
  kInhibit = 150,
  kMdaMode = 140,
  kNewPosition = 130,
};
bool known(std::uint32_t mcw) noexcept;
const char* to_string(Mcw m) noexcept;  // "NEW_POSITION", ...; "unknown" for others

struct CommandFrame {
  std::uint32_t mcw = 0;
  std::array<float, 6> word{};  // words 1..6
};

// Why a command datagram was dropped (each is counted; kNone = accepted).
enum class Reject : std::uint8_t {
  kNone,
  kLength,            // not 32 bytes
  kUnknownWord,       // word 0 is no Motion Command Word
  kNonFinite,         // a NaN or infinite single
  kSpareNotZero,      // word 7 not 0
  kSourceNotAllowed,  // (MoogFilter) source outside [host] allow
  kNoPose,            // (MoogFilter) LENGTH mode lengths that make no pose
};
inline constexpr std::size_t kRejectSlots = 7;  // counters: [0] total, then each reason
const char* to_string(Reject r) noexcept;

Reject decode_command(std::span<const std::uint8_t> bytes, CommandFrame& out) noexcept;
void encode_command(const CommandFrame& in, std::array<std::uint8_t, kCommandBytes>& out) noexcept;

struct StatusFrame {
  std::uint32_t faults = 0;         // latched fault bits (kFault*)
  std::uint32_t io = 0;             // discrete I/O word
  std::uint32_t machine_state = 0;  // state (bits 0-3) | command mode (bits 5-6) | feedback type (bit 7)
  std::array<float, 6> dof{};       // roll, pitch, heave, surge, yaw, lateral
};
void encode_status(const StatusFrame& in, std::array<std::uint8_t, kStatusBytes>& out) noexcept;
// (For hosts and tests: false when the length is not kStatusBytes.)
bool decode_status(std::span<const std::uint8_t> bytes, StatusFrame& out) noexcept;

// Latched fault bits (1 = fault).
inline constexpr std::uint32_t kFaultEstop = 0x8000;
inline constexpr std::uint32_t kFaultSnubber = 0x4000;
inline constexpr std::uint32_t kFaultActuatorRunaway = 0x2000;
inline constexpr std::uint32_t kFaultBattery = 0x1000;
inline constexpr std::uint32_t kFaultLowIdleRate = 0x0800;
inline constexpr std::uint32_t kFaultMotorThermal = 0x0400;
inline constexpr std::uint32_t kFaultCommandRange = 0x0200;
inline constexpr std::uint32_t kFaultInvalidFrame = 0x0100;
inline constexpr std::uint32_t kFaultWatchdog = 0x0080;
inline constexpr std::uint32_t kFaultLimitSwitch = 0x0040;
inline constexpr std::uint32_t kFaultDriveBus = 0x0020;
inline constexpr std::uint32_t kFaultAmplifier = 0x0010;
inline constexpr std::uint32_t kFaultComms = 0x0008;
inline constexpr std::uint32_t kFaultHoming = 0x0004;
inline constexpr std::uint32_t kFaultEnvelope = 0x0002;
inline constexpr std::uint32_t kFaultTorqueMonitor = 0x0001;

// Machine states (bits 0-3) and command modes (bits 5-6).
enum class MachineState : std::uint32_t {
  kPowerUp = 0,
  kIdle = 1,
  kStandby = 2,
  kEngaged = 3,
  kParking = 7,
  kFault1 = 8,
  kFault2 = 9,
  kFault3 = 10,
  kDisabled = 11,
  kInhibited = 12,
};
enum class CommandMode : std::uint32_t { kLength = 0x00, kDof = 0x20, kMda = 0x40 };

// Our states and faults as that base reports them (the table in
// docs/host-protocol.md). `fault` is the latched one (kNone: none).
MachineState machine_state(runtime::State s, runtime::Fault fault, bool inhibited) noexcept;
std::uint32_t fault_bits(runtime::Fault fault) noexcept;
inline std::uint32_t machine_state_word(MachineState s, CommandMode m) noexcept {
  return static_cast<std::uint32_t>(s) | static_cast<std::uint32_t>(m);
}

// The DOF frame, relative to the neutral pose (our reading, stated in
// docs/host-protocol.md): surge along X (forward), lateral along Y, heave
// along Z (up, negative down), roll, pitch, yaw the pose angles alpha, beta,
// gamma about X, Y, Z (R = Rz(yaw) Ry(pitch) Rx(roll)).
Pose dof_to_pose(const std::array<float, 6>& dof, const Pose& neutral) noexcept;
std::array<float, 6> pose_to_dof(const Pose& pose, const Pose& neutral) noexcept;

}  // namespace stewart::host::moog
