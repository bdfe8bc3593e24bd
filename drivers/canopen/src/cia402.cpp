#include "stewart/canopen/cia402.hpp"

namespace stewart::canopen {

const char* to_string(PowerState s) noexcept {
  switch (s) {
    case PowerState::kNotReadyToSwitchOn: return "not ready to switch on";
    case PowerState::kSwitchOnDisabled: return "switch on disabled";
    case PowerState::kReadyToSwitchOn: return "ready to switch on";
    case PowerState::kSwitchedOn: return "switched on";
    case PowerState::kOperationEnabled: return "operation enabled";
    case PowerState::kQuickStopActive: return "quick stop active";
    case PowerState::kFaultReactionActive: return "fault reaction active";
    case PowerState::kFault: return "fault";
    case PowerState::kUnknown: break;
  }
  return "unknown";
}

PowerState decode_statusword(std::uint16_t sw) noexcept {
  // Order matters only in that each (mask, value) pair is exclusive.
  if ((sw & 0x4F) == 0x00) return PowerState::kNotReadyToSwitchOn;
  if ((sw & 0x4F) == 0x40) return PowerState::kSwitchOnDisabled;
  if ((sw & 0x6F) == 0x21) return PowerState::kReadyToSwitchOn;
  if ((sw & 0x6F) == 0x23) return PowerState::kSwitchedOn;
  if ((sw & 0x6F) == 0x27) return PowerState::kOperationEnabled;
  if ((sw & 0x6F) == 0x07) return PowerState::kQuickStopActive;
  if ((sw & 0x4F) == 0x0F) return PowerState::kFaultReactionActive;
  if ((sw & 0x4F) == 0x08) return PowerState::kFault;
  return PowerState::kUnknown;
}

std::uint16_t PowerSequencer::next(PowerState state, DriveRequest request) noexcept {
  using namespace controlword;
  if (state == PowerState::kFault) {
    if (reset_phase_ == 1) {
      reset_phase_ = 2;
      return kDisableVoltage;  // bit 7 clear first: the reset acts on the rising edge
    }
    if (reset_phase_ == 2) {
      reset_phase_ = 0;
      return kFaultReset;
    }
    return kDisableVoltage;
  }
  // A reset asked for while not in fault has nothing to do.
  reset_phase_ = 0;
  if (state == PowerState::kFaultReactionActive || state == PowerState::kNotReadyToSwitchOn ||
      state == PowerState::kUnknown)
    return kDisableVoltage;
  switch (request) {
    case DriveRequest::kDisabled: return kDisableVoltage;
    case DriveRequest::kQuickStop:
      return (state == PowerState::kOperationEnabled || state == PowerState::kQuickStopActive) ? kQuickStop : kDisableVoltage;
    case DriveRequest::kEnabled:
      switch (state) {
        case PowerState::kSwitchOnDisabled: return kShutdown;
        case PowerState::kReadyToSwitchOn: return kSwitchOn;
        case PowerState::kSwitchedOn:
        case PowerState::kOperationEnabled: return kEnableOperation;
        // Out of quick stop through "switch on disabled": a fresh, complete sequence.
        case PowerState::kQuickStopActive: return kDisableVoltage;
        default: return kDisableVoltage;
      }
  }
  return kDisableVoltage;
}

void DrivePowerMachine::update() noexcept {
  if (state_ == PowerState::kNotReadyToSwitchOn) state_ = PowerState::kSwitchOnDisabled;          // transition 1
  else if (state_ == PowerState::kFaultReactionActive) state_ = PowerState::kFault;                 // transition 14
}

void DrivePowerMachine::fault() noexcept {
  if (state_ != PowerState::kFault) state_ = PowerState::kFaultReactionActive;  // transition 13
}

void DrivePowerMachine::controlword(std::uint16_t cw) noexcept {
  const bool reset_edge = (cw & 0x80) != 0 && (last_cw_ & 0x80) == 0;
  last_cw_ = cw;
  const bool disable_voltage = (cw & 0x02) == 0;
  const bool quick_stop = (cw & 0x06) == 0x02;
  const bool shutdown = (cw & 0x87) == 0x06;
  const bool switch_on = (cw & 0x8F) == 0x07;  // also "disable operation"
  const bool enable_op = (cw & 0x8F) == 0x0F;
  switch (state_) {
    case PowerState::kFault:
      if (reset_edge) state_ = PowerState::kSwitchOnDisabled;  // transition 15
      break;
    case PowerState::kSwitchOnDisabled:
      if (shutdown) state_ = PowerState::kReadyToSwitchOn;  // 2
      break;
    case PowerState::kReadyToSwitchOn:
      if (disable_voltage || quick_stop) state_ = PowerState::kSwitchOnDisabled;  // 7
      else if (switch_on) state_ = PowerState::kSwitchedOn;                       // 3
      else if (enable_op) state_ = PowerState::kOperationEnabled;                 // 3 + 4
      break;
    case PowerState::kSwitchedOn:
      if (disable_voltage || quick_stop) state_ = PowerState::kSwitchOnDisabled;  // 10
      else if (shutdown) state_ = PowerState::kReadyToSwitchOn;                   // 6
      else if (enable_op) state_ = PowerState::kOperationEnabled;                 // 4
      break;
    case PowerState::kOperationEnabled:
      if (disable_voltage) state_ = PowerState::kSwitchOnDisabled;   // 9
      else if (quick_stop) state_ = PowerState::kQuickStopActive;    // 11
      else if (shutdown) state_ = PowerState::kReadyToSwitchOn;      // 8
      else if (switch_on) state_ = PowerState::kSwitchedOn;          // 5
      break;
    case PowerState::kQuickStopActive:
      if (disable_voltage) state_ = PowerState::kSwitchOnDisabled;   // 12
      else if (enable_op) state_ = PowerState::kOperationEnabled;    // 16
      break;
    case PowerState::kNotReadyToSwitchOn:
    case PowerState::kFaultReactionActive:
    case PowerState::kUnknown: break;
  }
}

std::uint16_t DrivePowerMachine::statusword() const noexcept {
  using namespace statusword;
  std::uint16_t sw = kRemote;
  switch (state_) {
    case PowerState::kNotReadyToSwitchOn: sw |= kQuickStop; break;
    case PowerState::kSwitchOnDisabled: sw |= kSwitchOnDisabled | kQuickStop; break;
    case PowerState::kReadyToSwitchOn: sw |= kReadyToSwitchOn | kQuickStop | kVoltageEnabled; break;
    case PowerState::kSwitchedOn: sw |= kReadyToSwitchOn | kSwitchedOn | kQuickStop | kVoltageEnabled; break;
    case PowerState::kOperationEnabled:
      sw |= kReadyToSwitchOn | kSwitchedOn | kOperationEnabled | kQuickStop | kVoltageEnabled | kTorqueFollowed;
      break;
    case PowerState::kQuickStopActive: sw |= kReadyToSwitchOn | kSwitchedOn | kOperationEnabled | kVoltageEnabled; break;
    case PowerState::kFaultReactionActive: sw |= kReadyToSwitchOn | kSwitchedOn | kOperationEnabled | kFault | kVoltageEnabled; break;
    case PowerState::kFault: sw |= kFault; break;
    case PowerState::kUnknown: break;
  }
  return sw;
}

}  // namespace stewart::canopen
