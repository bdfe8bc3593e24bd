// Internals of CanActuators shared by its cyclic part and its boot sequence.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "stewart/can/transport.hpp"
#include "stewart/canopen/canopen.hpp"
#include "stewart/canopen/cia402.hpp"
#include "stewart/drives/can_actuators.hpp"
#include "stewart/estimation/velocity_observer.hpp"

namespace stewart::drives {

struct CanActuators::Drive {
  int bus = 0;
  std::uint8_t node = 0;
  canopen::PowerSequencer seq;
  canopen::DriveRequest request = canopen::DriveRequest::kDisabled;
  canopen::PowerState power = canopen::PowerState::kUnknown;
  std::uint16_t statusword = 0;
  std::int32_t counts = 0;
  std::int16_t torque_permille = 0;
  double position = 0.0, velocity = 0.0;
  bool have_sample = false;
  std::int64_t stamp_ns = 0;
  // Velocity from positions (velocity_pdo = false), in counts and counts/s,
  // fed with each TPDO1 and the stamp of the SYNC it answers.
  estimation::VelocityObserver observer;
  std::uint32_t sequence = 0;
  std::uint32_t answered1 = 0, answered2 = 0;  // sync_count_ when TPDO1 / TPDO2 last arrived
  std::uint16_t emcy_code = 0;
  // An EMCY with an error code latched a fault, whatever the statusword says
  // (a drive may report an error without leaving operation enabled, and a
  // frame on its EMCY id must not be ignored on a platform with riders).
  // Cleared by EMCY 0x0000 (error reset) or an operator reset.
  bool emcy_error = false;
  canopen::NmtState nmt = canopen::NmtState::kBootUp;
  std::int64_t last_hb_ns = 0;  // loop clock
  bool heartbeat_lost = false;
  std::uint16_t last_controlword = 0;
  std::int16_t last_torque = 0;
  DriveIdentity identity;
  // The last EMCY of the DC-link group 0x32xx, until an EMCY 0x0000: a
  // power warning, not a fault (hal::LegFeedback::power_warning); 0 = none.
  std::uint16_t power_code = 0;
  // Digital inputs 0x60FD from TPDO3 (mapped when a drive line is configured).
  std::uint32_t inputs = 0;
  bool have_inputs = false;
  std::int64_t inputs_ns = 0;  // loop clock, when the newest TPDO3 came
  // The DC-link voltage 0x6079 [mV] from TPDO4 (MasterOptions::dc_link_min >
  // 0: read at boot, then every dc_link_every() SYNCs); dc_low: below the
  // minimum, until back above 1.05 x it (a power warning).
  std::uint32_t dc_link_mv = 0;
  bool dc_link_known = false;
  bool dc_low = false;
};

// A CiA 401 I/O module the safety lines use.
struct CanActuators::Module {
  IoModuleSpec spec;
  canopen::PdoMap tpdo, rpdo;  // 0x6000 / 0x6200 sub 1..n, 8 bits each
  std::array<std::uint8_t, 8> in{}, out{};
  bool have_inputs = false;
  std::int64_t inputs_ns = 0;  // loop clock, when the newest TPDO1 came
  canopen::NmtState nmt = canopen::NmtState::kBootUp;
  std::int64_t last_hb_ns = 0;
  bool heartbeat_lost = false;
  bool boot_up_seen = true;
};

struct CanActuators::InLine {
  bool drive = true;  // else a module's
  int index = 0;      // the leg, or the module
  std::uint8_t group = 1;
  std::uint8_t bit = 0;
};

struct CanActuators::OutLine {
  int module = 0;
  std::uint8_t group = 1;
  std::uint8_t bit = 0;
};

struct CanActuators::Bus {
  std::unique_ptr<can::Transport> transport;
  std::vector<int> legs;     // legs on this bus
  std::vector<int> modules;  // I/O modules on this bus
  hal::LinkFault link = hal::LinkFault::kNone;
  BusCounters counters;
};

// The mapping of docs/can-backend.md, "PDOs".
inline canopen::PdoMap rpdo1_map() noexcept {
  canopen::PdoMap m;
  m.entry[0] = {canopen::od::kControlword, 0, 16, false};
  m.entry[1] = {canopen::od::kTargetTorque, 0, 16, true};
  m.count = 2;
  return m;
}
inline canopen::PdoMap tpdo1_map() noexcept {
  canopen::PdoMap m;
  m.entry[0] = {canopen::od::kStatusword, 0, 16, false};
  m.entry[1] = {canopen::od::kPositionActual, 0, 32, true};
  m.entry[2] = {canopen::od::kTorqueActual, 0, 16, true};
  m.count = 3;
  return m;
}
inline canopen::PdoMap tpdo2_map() noexcept {
  canopen::PdoMap m;
  m.entry[0] = {canopen::od::kVelocityActual, 0, 32, true};
  m.count = 1;
  return m;
}
inline canopen::PdoMap tpdo4_map() noexcept {
  canopen::PdoMap m;
  m.entry[0] = {canopen::od::kDcLinkVoltage, 0, 32, false};
  m.count = 1;
  return m;
}
inline canopen::PdoMap tpdo3_map() noexcept {
  canopen::PdoMap m;
  m.entry[0] = {canopen::od::kDigitalInputs, 0, 32, false};
  m.count = 1;
  return m;
}

// CiA 401 (generic I/O modules): what the master uses of it.
namespace cia401 {
inline constexpr std::uint32_t kProfile = 401;          // 0x1000, low word
inline constexpr std::uint16_t kInputs8 = 0x6000;       // sub 0: groups, sub 1..8: 8 lines each
inline constexpr std::uint16_t kOutputs8 = 0x6200;
inline constexpr int kMaxGroups = 8;
// 0x6000 / 0x6200 sub 1..groups, 8 bits each.
inline canopen::PdoMap groups_map(std::uint16_t index, int groups) noexcept {
  canopen::PdoMap m;
  for (int g = 0; g < groups && g < canopen::PdoMap::kMaxEntries; ++g)
    m.entry[static_cast<std::size_t>(g)] = {index, static_cast<std::uint8_t>(g + 1), 8, false};
  m.count = static_cast<std::uint8_t>(groups);
  return m;
}
}  // namespace cia401

inline const char* link_text(hal::LinkFault l) noexcept {
  switch (l) {
    case hal::LinkFault::kNone: return "up";
    case hal::LinkFault::kBusOff: return "bus-off";
    case hal::LinkFault::kErrorPassive: return "error passive";
    case hal::LinkFault::kController: return "controller overflow";
    case hal::LinkFault::kHeartbeatLost: return "heartbeat lost";
  }
  return "unknown";
}

}  // namespace stewart::drives
