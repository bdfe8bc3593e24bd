// The CiA 402 drive profile: the power state machine from both ends. The
// master side decodes the statusword and chooses each cycle's controlword
// (PowerSequencer: Shutdown -> Switch on -> Enable operation, one step per
// reply, the fault-reset edge, quick stop); the drive side (DrivePowerMachine)
// applies controlwords the way a drive does, for the simulated drives.
// Pure, allocation-free, noexcept.
#pragma once

#include <cstdint>

namespace stewart::canopen {

// Object indices used by the motion base.
namespace od {
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kDeviceName = 0x1008;        // visible string
inline constexpr std::uint16_t kHardwareVersion = 0x1009;   // visible string
inline constexpr std::uint16_t kSoftwareVersion = 0x100A;   // visible string
inline constexpr std::uint16_t kSyncCobId = 0x1005;
inline constexpr std::uint16_t kSyncPeriod = 0x1006;        // [us]
inline constexpr std::uint16_t kGuardTime = 0x100C;         // [ms] node guarding period
inline constexpr std::uint16_t kLifeTimeFactor = 0x100D;    // life time = guard time x this
inline constexpr std::uint16_t kConsumerHeartbeat = 0x1016; // sub 1..n: (node << 16) | ms
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017; // [ms]
inline constexpr std::uint16_t kIdentity = 0x1018;
inline constexpr std::uint16_t kRpdoComm = 0x1400;          // + n - 1
inline constexpr std::uint16_t kRpdoMap = 0x1600;
inline constexpr std::uint16_t kTpdoComm = 0x1800;
inline constexpr std::uint16_t kTpdoMap = 0x1A00;
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kQuickStopOption = 0x605A;
inline constexpr std::uint16_t kQuickStopDeceleration = 0x6085;  // [counts/s^2]
inline constexpr std::uint16_t kAbortConnectionOption = 0x6007;  // the reaction to a lost master: 3 = quick stop
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kVelocityActual = 0x606C;
inline constexpr std::uint16_t kTargetTorque = 0x6071;
inline constexpr std::uint16_t kMaxTorque = 0x6072;
inline constexpr std::uint16_t kRatedTorque = 0x6076;       // [mN m]
inline constexpr std::uint16_t kTorqueActual = 0x6077;
inline constexpr std::uint16_t kSupportedModes = 0x6502;
// Homing mode (6).
inline constexpr std::uint16_t kHomeOffset = 0x607C;       // [counts] the position actual at the home position
inline constexpr std::uint16_t kHomingMethod = 0x6098;     // i8
inline constexpr std::uint16_t kHomingSpeeds = 0x6099;     // sub 1 search for switch, sub 2 search for zero [counts/s]
inline constexpr std::uint16_t kHomingAcceleration = 0x609A;  // [counts/s^2]
inline constexpr std::uint16_t kDcLinkVoltage = 0x6079;   // u32 [mV]: the DC-link circuit voltage
inline constexpr std::uint16_t kDigitalInputs = 0x60FD;    // bit 2: home switch
inline constexpr std::uint16_t kDigitalOutputs = 0x60FE;   // sub 1 physical outputs (bit 0: set brake), sub 2 bit mask
}  // namespace od

// Device type 0x1000, low word: the profile number.
inline constexpr std::uint32_t kProfileCia402 = 402;
// Modes of operation (0x6060).
inline constexpr std::int8_t kModeCst = 10;  // cyclic synchronous torque
inline constexpr std::int8_t kModeHoming = 6;
// Homing methods (0x6098) the motion base uses: the home switch's edge,
// found moving away from the side where it is active first (19: the switch
// is active above the home position, 21: below it), and 37: the position
// where the axis is now (no motion).
inline constexpr std::int8_t kHomingSwitchAbove = 19;
inline constexpr std::int8_t kHomingSwitchBelow = 21;
inline constexpr std::int8_t kHomingHere = 37;
inline constexpr std::uint32_t kDigitalInputHomeSwitch = 1u << 2;
inline constexpr std::uint32_t supported_mode_bit(int mode) noexcept { return 1u << (mode - 1); }

enum class PowerState : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  // a statusword no state matches
};
const char* to_string(PowerState s) noexcept;
PowerState decode_statusword(std::uint16_t sw) noexcept;

namespace statusword {
inline constexpr std::uint16_t kReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kFault = 1u << 3;
inline constexpr std::uint16_t kVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kQuickStop = 1u << 5;  // 0 = quick stop active
inline constexpr std::uint16_t kSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kWarning = 1u << 7;
inline constexpr std::uint16_t kRemote = 1u << 9;
inline constexpr std::uint16_t kTargetReached = 1u << 10;
inline constexpr std::uint16_t kInternalLimit = 1u << 11;
inline constexpr std::uint16_t kTorqueFollowed = 1u << 12;  // CST: target torque is being followed
inline constexpr std::uint16_t kHomingAttained = 1u << 12;  // homing mode: the home position was found
inline constexpr std::uint16_t kHomingError = 1u << 13;     // homing mode: homing failed
}  // namespace statusword

namespace controlword {
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kFaultReset = 0x0080;
inline constexpr std::uint16_t kHalt = 0x0100;
inline constexpr std::uint16_t kHomingStart = 0x0010;  // homing mode: its rising edge starts homing, 0 stops it
}  // namespace controlword

// What the master wants a drive to be.
enum class DriveRequest : std::uint8_t { kDisabled, kEnabled, kQuickStop };

// Master side, one per drive: the controlword to send this cycle.
class PowerSequencer {
 public:
  // `state` from the drive's latest statusword. A pending fault reset is sent
  // as an edge: bit 7 clear for one cycle, then set for one cycle.
  std::uint16_t next(PowerState state, DriveRequest request) noexcept;
  // Ask for one fault-reset edge (the drive must be in kFault for it to act).
  void request_fault_reset() noexcept { reset_phase_ = 1; }
  bool fault_reset_pending() const noexcept { return reset_phase_ != 0; }

 private:
  int reset_phase_ = 0;  // 0 none, 1 send bit 7 clear, 2 send bit 7 set
};

// Drive side: the power state machine as a drive runs it (CiA 402 figure of
// the state machine, transitions 0..16; quick stop option: stop, then stay in
// quick stop active until a disable voltage or an enable operation).
class DrivePowerMachine {
 public:
  // Powered up: "not ready to switch on", then on its own "switch on disabled" at the first update().
  void update() noexcept;
  void controlword(std::uint16_t cw) noexcept;
  // An internal fault: "fault reaction active", then "fault" at the next update().
  void fault() noexcept;
  PowerState state() const noexcept { return state_; }
  // The statusword for the current state (plus remote, voltage-enabled bits).
  std::uint16_t statusword() const noexcept;
  // Torque follows the target only in "operation enabled".
  bool torque_enabled() const noexcept { return state_ == PowerState::kOperationEnabled; }
  std::uint16_t last_controlword() const noexcept { return last_cw_; }

 private:
  PowerState state_ = PowerState::kNotReadyToSwitchOn;
  std::uint16_t last_cw_ = 0;
};

}  // namespace stewart::canopen
