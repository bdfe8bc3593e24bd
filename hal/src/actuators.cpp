#include "stewart/hal/actuators.hpp"

#include <cstdio>

namespace stewart::hal {

const char* to_string(DriveState s) noexcept {
  switch (s) {
    case DriveState::kOffline: return "offline";
    case DriveState::kDisabled: return "disabled";
    case DriveState::kEnabled: return "enabled";
    case DriveState::kQuickStop: return "quick-stop";
    case DriveState::kFault: return "fault";
  }
  return "unknown";
}

const char* to_string(Refusal r) noexcept {
  switch (r) {
    case Refusal::kNone: return "accepted";
    case Refusal::kBusDown: return "its bus is down";
    case Refusal::kHeartbeatLost: return "its heartbeat stopped";
    case Refusal::kNoFeedback: return "no feedback from the drive";
    case Refusal::kDriveFault: return "in fault";
    case Refusal::kFaultPersists: return "still in fault";
  }
  return "unknown";
}

std::string describe(const RequestResult& r) {
  if (r.ok()) return "accepted";
  std::string s = "leg " + std::to_string(r.leg + 1) + ": " + to_string(r.refusal);
  char buf[32];
  if (r.refusal == Refusal::kDriveFault || r.refusal == Refusal::kFaultPersists) {
    std::snprintf(buf, sizeof buf, " (code 0x%04X)", static_cast<unsigned>(r.code));
    s += buf;
  } else if (r.refusal == Refusal::kBusDown) {
    std::snprintf(buf, sizeof buf, " (link fault %u)", static_cast<unsigned>(r.code));
    s += buf;
  }
  return s;
}

}  // namespace stewart::hal
