// Faults of the runtime: one enum, with the leg concerned, latched until an
// operator reset clears it and its cause is gone (after moteus' fw/error.h:
// hard faults apart from "a limit is active" events).
#pragma once

#include <cstdint>

namespace stewart::runtime {

enum class Fault : std::uint8_t {
  kNone = 0,
  // Hard faults: the platform goes to SAFE_STOP (or FAULT_HOLD).
  kDriveFault = 1,          // a drive reported a fault (code: its EMCY/error code)
  kDriveDisabled = 2,       // a drive left "operation enabled" unexpectedly, or did not reach it within
                            // [watchdog] enable_timeout (code: drive_disabled_code())
  kFeedbackStale = 3,       // a leg's feedback is older than the watchdog allows
  kFeedbackNonFinite = 4,   // NaN/inf position or velocity from a drive
  kFeedbackJump = 5,        // a position step no leg can make in one cycle (glitch)
  kLegOutOfRange = 6,       // measured leg length beyond the hard limits margin
  kLoopOverrun = 7,         // N consecutive overruns, or one longer than the allowed multiple
  kControllerFault = 8,     // the control law returned a fault (non-finite input/output)
  kForwardKinematics = 9,   // the pose could not be computed from the leg lengths
  kBusFault = 10,           // CAN bus-off, error-passive, controller problem
  kHeartbeatLost = 11,      // a drive's heartbeat stopped
  kReferenceTimeout = 12,   // the setpoint stream stopped (hold, then park)
  kOperatorStop = 13,       // an operator "stop"
  // The loop's own behaviour (monitors.hpp); both go to FAULT_HOLD: a loop
  // that cannot be trusted cannot bring the platform to rest itself.
  kOscillation = 14,        // a leg's force in a sustained limit cycle (code: amplitude [N] | frequency [Hz] << 16)
  kFollowingError = 15,     // a leg does not follow: |dq| too large for too long (code: |dq| [um])
  // The base's safety chain ([safety], safety.hpp).
  kEmergencyStop = 16,      // the emergency-stop chain opened: the drives are disabled (code: the input)
  kLimitSwitch = 17,        // a leg reached its overtravel switch (leg; code: the input << 8 | 0 lower, 1 upper)
  kPowerLost = 18,          // mains lost (a power input, or a drive's DC-link undervoltage): a park at once (code: the input, or 0x100 + leg)
  kCount
};

const char* to_string(Fault f) noexcept;

// The code of a drive-disabled fault: the state the HAL reported (bits
// 0..7), the drive's own status word (bits 8..23: CiA 402 0x6041 on the CAN
// backend, 0 on the sim backend), and bit 31 when the drive did not reach
// "operation enabled" within enable_timeout (rather than leaving it).
inline constexpr std::uint32_t kEnableTimedOut = 1u << 31;
inline constexpr std::uint32_t drive_disabled_code(std::uint8_t state, std::uint16_t status, bool timed_out) noexcept {
  return std::uint32_t{state} | (std::uint32_t{status} << 8) | (timed_out ? kEnableTimedOut : 0u);
}

// A latched fault: what, which leg (-1 = not a single leg), a code (drive
// error code, overrun size in µs, a following error in µm, an oscillation's
// amplitude and frequency), and when it was latched.
struct FaultRecord {
  Fault fault = Fault::kNone;
  std::int8_t leg = -1;
  std::uint32_t code = 0;
  std::int64_t stamp_ns = 0;
};

}  // namespace stewart::runtime
