// Operator commands and why one was refused. Commands are posted from any
// thread into the runtime's mailbox (Runtime::post: a set of bits, so none
// is lost however many arrive) and taken once per cycle, stop first, then
// park, reset, engage. A command that cannot act is refused with a reason,
// counted and recorded (LogRecord: refusals, refusal, refused_command,
// refusal_leg, refusal_code), so the log, the status line and the host's
// telemetry can say why.
#pragma once

#include <cstdint>
#include <string>

namespace stewart::runtime {

// kRescue: from FAULT_HOLD, lower the platform slowly to park on the loop's
// position hold (docs/safety.md, "Rescue lowering").
enum class OperatorCommand : std::uint8_t { kNone, kEngage, kPark, kReset, kStop, kRescue };
const char* to_string(OperatorCommand c) noexcept;

// Stable values: they go into the log and the telemetry.
enum class CommandRefusal : std::uint8_t {
  kNone = 0,
  kFaultLatched = 1,   // engage: a fault is latched (a reset, once its cause is gone, clears it)
  kNotParked = 2,      // engage: the platform is not PARKED (already engaging or engaged, stopping, holding)
  kSuperseded = 3,     // engage beside a stop or a park, or a reset beside a stop, in the same cycle
  kDrivesNotReady = 4, // engage: a drive refused (leg; code = hal::Refusal << 16 | its code)
  kNoFault = 5,        // reset: no fault is latched
  kStopRunning = 6,    // reset: a safe stop is still bringing the platform to park (it finishes first)
  kFaultPersists = 7,  // reset: a drive's fault persists after its reset (leg; code = hal::Refusal << 16 | its code)
  kCauseRemains = 8,   // reset: the fault's cause was still there when the reset window closed
  kEstopOpen = 9,      // engage, reset: the emergency-stop chain is open (code: the safety input)
  kInterlockOpen = 10, // engage: an interlock or the enable key is open (code: the safety input)
  kPowerLost = 11,     // engage: mains power is lost (code: the safety input)
  kNotHeld = 12,       // rescue: the platform is not held after a fault (FAULT_HOLD)
  kRescueUnsafe = 13,  // rescue: the fault latched says a leg's sensor, mechanics or drive cannot be trusted (code: the Fault)
  kFeedbackUntrusted = 14,  // rescue: a leg's feedback is not trusted now (leg; code: the Fault its check would latch)
  kBrakeTestFailed = 15,    // engage: the last holding-brake test failed ([safety] brake_test_record)
  kBrakeTestDue = 16,       // engage: brake_test_every_parks parks since the last test (code: the parks; kNoBrakeTest: none recorded)
  kCount
};
// kBrakeTestDue's code when no test is recorded at all.
inline constexpr std::uint32_t kNoBrakeTest = 0xFFFFFFFFu;
// ... and when a park could not be counted into the record.
inline constexpr std::uint32_t kParkCountLost = 0xFFFFFFFEu;
const char* to_string(CommandRefusal r) noexcept;

// "engage refused: a fault is latched (operator-stop): reset it first". Off the cyclic path.
std::string describe_refusal(OperatorCommand c, CommandRefusal r, int leg, std::uint32_t code);

}  // namespace stewart::runtime
