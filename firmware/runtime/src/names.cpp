// Names of the runtime's enums, for logs and messages.
#include "stewart/hal/actuators.hpp"
#include "stewart/runtime/commands.hpp"
#include "stewart/runtime/faults.hpp"
#include "stewart/runtime/log_record.hpp"

namespace stewart::runtime {

const char* to_string(Fault f) noexcept {
  switch (f) {
    case Fault::kNone: return "none";
    case Fault::kDriveFault: return "drive-fault";
    case Fault::kDriveDisabled: return "drive-disabled";
    case Fault::kFeedbackStale: return "feedback-stale";
    case Fault::kFeedbackNonFinite: return "feedback-non-finite";
    case Fault::kFeedbackJump: return "feedback-jump";
    case Fault::kLegOutOfRange: return "leg-out-of-range";
    case Fault::kLoopOverrun: return "loop-overrun";
    case Fault::kControllerFault: return "controller-fault";
    case Fault::kForwardKinematics: return "forward-kinematics";
    case Fault::kBusFault: return "bus-fault";
    case Fault::kHeartbeatLost: return "heartbeat-lost";
    case Fault::kReferenceTimeout: return "reference-timeout";
    case Fault::kOperatorStop: return "operator-stop";
    case Fault::kOscillation: return "oscillation";
    case Fault::kFollowingError: return "following-error";
    case Fault::kEmergencyStop: return "emergency-stop";
    case Fault::kLimitSwitch: return "limit-switch";
    case Fault::kPowerLost: return "power-lost";
    case Fault::kCount: break;
  }
  return "unknown";
}

const char* to_string(State s) noexcept {
  switch (s) {
    case State::kBoot: return "BOOT";
    case State::kParked: return "PARKED";
    case State::kEngaging: return "ENGAGING";
    case State::kEngaged: return "ENGAGED";
    case State::kParking: return "PARKING";
    case State::kSafeStop: return "SAFE_STOP";
    case State::kFaultHold: return "FAULT_HOLD";
    case State::kBrakeTest: return "BRAKE_TEST";
  }
  return "UNKNOWN";
}


const char* to_string(OperatorCommand c) noexcept {
  switch (c) {
    case OperatorCommand::kNone: return "none";
    case OperatorCommand::kEngage: return "engage";
    case OperatorCommand::kPark: return "park";
    case OperatorCommand::kReset: return "reset";
    case OperatorCommand::kStop: return "stop";
    case OperatorCommand::kRescue: return "rescue";
  }
  return "unknown";
}

const char* to_string(CommandRefusal r) noexcept {
  switch (r) {
    case CommandRefusal::kNone: return "none";
    case CommandRefusal::kFaultLatched: return "fault-latched";
    case CommandRefusal::kNotParked: return "not-parked";
    case CommandRefusal::kSuperseded: return "superseded";
    case CommandRefusal::kDrivesNotReady: return "drives-not-ready";
    case CommandRefusal::kNoFault: return "no-fault";
    case CommandRefusal::kStopRunning: return "stop-running";
    case CommandRefusal::kFaultPersists: return "fault-persists";
    case CommandRefusal::kCauseRemains: return "cause-remains";
    case CommandRefusal::kEstopOpen: return "estop-open";
    case CommandRefusal::kInterlockOpen: return "interlock-open";
    case CommandRefusal::kPowerLost: return "power-lost";
    case CommandRefusal::kNotHeld: return "not-held";
    case CommandRefusal::kRescueUnsafe: return "rescue-unsafe";
    case CommandRefusal::kFeedbackUntrusted: return "feedback-untrusted";
    case CommandRefusal::kBrakeTestFailed: return "brake-test-failed";
    case CommandRefusal::kBrakeTestDue: return "brake-test-due";
    case CommandRefusal::kCount: break;
  }
  return "unknown";
}

std::string describe_refusal(OperatorCommand c, CommandRefusal r, int leg, std::uint32_t code) {
  std::string s = std::string(to_string(c)) + " refused: ";
  const hal::RequestResult drive{static_cast<hal::Refusal>(code >> 16), static_cast<std::int8_t>(leg),
                                 static_cast<std::uint16_t>(code & 0xFFFFu)};
  switch (r) {
    case CommandRefusal::kNone: return std::string(to_string(c)) + " taken";
    case CommandRefusal::kFaultLatched: return s + "a fault is latched: reset it once its cause is gone";
    case CommandRefusal::kNotParked: return s + "the platform is not PARKED";
    case CommandRefusal::kSuperseded: return s + "a stop or a park came in the same cycle, and wins";
    case CommandRefusal::kDrivesNotReady: return s + "the drives are not ready: " + hal::describe(drive);
    case CommandRefusal::kNoFault: return s + "no fault is latched";
    case CommandRefusal::kStopRunning: return s + "a safe stop is still running; it finishes at park first";
    case CommandRefusal::kFaultPersists: return s + "a drive's fault persists: " + hal::describe(drive);
    case CommandRefusal::kCauseRemains: return s + "the fault's cause is still there";
    case CommandRefusal::kEstopOpen: return s + "the emergency-stop chain is open (safety input " + std::to_string(code + 1) + "): close it first";
    case CommandRefusal::kInterlockOpen: return s + "an interlock or the enable key is open (safety input " + std::to_string(code + 1) + ")";
    case CommandRefusal::kPowerLost: return s + "mains power is lost (safety input " + std::to_string(code + 1) + ")";
    case CommandRefusal::kNotHeld: return s + "the platform is not held after a fault (FAULT_HOLD)";
    case CommandRefusal::kRescueUnsafe:
      return s + "the fault latched (" + to_string(static_cast<Fault>(code)) +
             ") says a leg's sensor, mechanics or drive cannot be trusted: lower it by hand (docs/safety.md)";
    case CommandRefusal::kFeedbackUntrusted:
      return s + "leg " + std::to_string(leg + 1) + "'s feedback is not trusted now (" + to_string(static_cast<Fault>(code)) + ")";
    case CommandRefusal::kBrakeTestFailed:
      return s + "the last holding-brake test failed (stewartd --brake-test; [safety] brake_test_record)";
    case CommandRefusal::kBrakeTestDue:
      return s + "a holding-brake test is due (" +
             (code == kNoBrakeTest     ? std::string("none recorded in [safety] brake_test_record")
              : code == kParkCountLost ? std::string("a park could not be counted in [safety] brake_test_record")
                                       : std::to_string(code) + " parks since the last; [safety] brake_test_every_parks") +
             "): run stewartd --brake-test";
    case CommandRefusal::kCount: break;
  }
  return s + "unknown reason";
}

}  // namespace stewart::runtime
