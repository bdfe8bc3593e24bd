// Names of the runtime's enums, for logs and messages.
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
  }
  return "UNKNOWN";
}

}  // namespace stewart::runtime
