// The boot sequence of the master (docs/can-backend.md, "Boot"): per drive
// NMT reset communication, its boot-up message, the identity and capability
// checks, the heartbeats, the PDO mappings and CST mode, all by expedited
// SDO; per CiA 401 I/O module of the safety lines the same, with its device
// type, its groups and its PDOs; then NMT start for every node and one
// priming cycle, so the loop's first read() has feedback. Blocking, off the
// real-time path; the first failure stops the boot, named, and no RPDO with
// enable bits has been sent (the priming RPDO carries controlword 0x0000).
#include <array>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <tuple>

#include "drives_internal.hpp"
#include "stewart/drives/can_actuators.hpp"
#include "stewart/drives/sdo_client.hpp"

namespace stewart::drives {

namespace {
// 0x605A option code 6: slow down on the quick stop ramp and stay in quick stop active.
constexpr std::int16_t kQuickStopHold = 6;
}  // namespace

namespace {
std::size_t u(int i) { return static_cast<std::size_t>(i); }
constexpr std::uint32_t kCobInvalid = 0x80000000u;
constexpr std::uint8_t kTransmissionSync = 1;  // every SYNC

bool send_retry(can::Transport& t, const can::Frame& f, std::int64_t deadline) {
  for (;;) {
    const can::SendStatus s = t.send(f);
    if (s == can::SendStatus::kSent) return true;
    if (s == can::SendStatus::kFailed || wall_ns() >= deadline) return false;
    timespec ts{0, 200'000};
    ::nanosleep(&ts, nullptr);
  }
}

std::string hex(std::uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

bool absent(const SdoResult& r) {
  return r.abort_code == canopen::abort::kNoObject || r.abort_code == canopen::abort::kNoSubindex;
}

std::string sdo_write(SdoClient& sdo, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
  const SdoResult r = sdo.write(index, sub, value, size);
  return r.ok ? std::string() : r.error;
}

// CiA 301 re-mapping: invalid, count 0, entries, count, transmission type,
// (event-driven: inhibit time 0 where the node has one, the event timer),
// valid.
std::string map_pdo(SdoClient& sdo, std::uint16_t comm, std::uint16_t map, std::uint32_t cob, const canopen::PdoMap& m,
                    std::uint8_t type = kTransmissionSync, std::uint16_t event_timer_ms = 0) {
  if (auto e = sdo_write(sdo, comm, 1, kCobInvalid | cob, 4); !e.empty()) return e;
  if (auto e = sdo_write(sdo, map, 0, 0, 1); !e.empty()) return e;
  for (int i = 0; i < m.count; ++i)
    if (auto e = sdo_write(sdo, map, static_cast<std::uint8_t>(i + 1), m.entry[u(i)].mapping(), 4); !e.empty()) return e;
  if (auto e = sdo_write(sdo, map, 0, m.count, 1); !e.empty()) return e;
  if (auto e = sdo_write(sdo, comm, 2, type, 1); !e.empty()) return e;
  if (event_timer_ms != 0) {
    // Inhibit time 0: a change goes out at once (a node without one does that anyway).
    if (const SdoResult r = sdo.write(comm, 3, 0, 2); !r.ok && !absent(r)) return r.error;
    // The event timer repeats an unchanged value: its age is what tells a silent node.
    if (const SdoResult r = sdo.write(comm, 5, event_timer_ms, 2); !r.ok)
      return r.error + (absent(r) ? " (without an event timer an unchanged input is never repeated, and a silent node "
                                    "cannot be told from a quiet one)"
                                  : "");
  }
  return sdo_write(sdo, comm, 1, cob, 4);
}

// A PDO the node does not have needs no disabling.
std::string disable_pdo(SdoClient& sdo, std::uint16_t comm, std::uint32_t cob) {
  const SdoResult r = sdo.write(comm, 1, kCobInvalid | cob, 4);
  return r.ok || absent(r) ? std::string() : r.error;
}

constexpr std::uint8_t kTransmissionEvent = 254;  // event-driven (manufacturer-specific event: a change), repeated by the event timer
}  // namespace

hal::Result CanActuators::boot() {
  booted_ = true;
  for (int b = 0; b < bus_count(); ++b) {
    if (hal::Result r = boot_bus(b); !r.ok) return r;
  }
  return prime();
}

hal::Result CanActuators::boot_bus(int bus) {
  for (const int leg : buses_[u(bus)].legs) {
    if (hal::Result r = boot_drive(leg); !r.ok) return r;
  }
  for (const int m : buses_[u(bus)].modules) {
    if (hal::Result r = boot_module(m); !r.ok) return r;
  }
  return hal::Result::success();
}

std::string CanActuators::who_module(int m) const {
  const IoModuleSpec& s = modules_[u(m)].spec;
  return "I/O module node " + std::to_string(s.node) + " on bus " + bus_name(s.bus);
}

// 1. of a node's boot: NMT reset communication, then the boot-up message.
// Without one (missed, or the node does not send it after a reset
// communication), an SDO read of 0x1000 is the probe, as a CiA 302 master's:
// a node that answers it is there and boots.
hal::Result CanActuators::reset_and_find(can::Transport& t, std::uint8_t node, const std::string& name, canopen::NmtState* nmt,
                                         bool& boot_up_seen) {
  const auto sdo_ns = static_cast<std::int64_t>(opt_.sdo_timeout * 1e9);
  const auto boot_ns = static_cast<std::int64_t>(opt_.boot_timeout * 1e9);
  bool booted = false;
  auto other = [&](const can::Frame& f) {
    std::uint8_t from = 0;
    canopen::NmtState s{};
    if (!f.is_error() && canopen::decode_heartbeat(f, from, s) && from == node) {
      *nmt = s;
      if (s == canopen::NmtState::kBootUp) booted = true;
    }
  };
  if (!send_retry(t, canopen::nmt(canopen::NmtCommand::kResetCommunication, node), wall_ns() + sdo_ns))
    return hal::Result::failure(name + ": cannot send NMT reset communication on " + t.name());
  const std::int64_t deadline = wall_ns() + boot_ns;
  can::Frame f;
  SdoClient probe(t, node, sdo_ns, other, opt_.sdo_retries);
  // The probe goes out every probe_every while no boot-up came (a node
  // still starting does not answer it either), and a last time at the end.
  const std::int64_t probe_every = std::max<std::int64_t>(100'000'000, 4 * sdo_ns);
  std::int64_t next_probe = wall_ns() + probe_every;
  while (!booted) {
    while (!booted && t.receive(f)) other(f);
    if (booted) break;
    const std::int64_t now = wall_ns();
    if (now >= next_probe || now >= deadline) {
      next_probe = now + probe_every;
      const SdoResult answer = probe.read(canopen::od::kDeviceType, 0);
      if (booted || answer.ok || answer.abort_code != 0) break;  // (an abort is an answer too)
    }
    if (now >= deadline) {  // (probed above, at this same instant)
      char buf[160];
      std::snprintf(buf, sizeof buf, ": no boot-up message within %g s of NMT reset communication, and no answer to an SDO "
                    "read of 0x1000", opt_.boot_timeout);
      return hal::Result::failure(name + buf + " (not powered, wrong node id or bus, or not connected)");
    }
    const std::int64_t w = wall_ns();
    t.wait(std::max<std::int64_t>(0, std::min(next_probe, deadline) - w));
  }
  boot_up_seen = booted;
  return hal::Result::success();
}

hal::Result CanActuators::boot_module(int mi) {
  Module& m = modules_[u(mi)];
  can::Transport& t = *buses_[u(m.spec.bus)].transport;
  const std::string name = who_module(mi);
  const auto sdo_ns = static_cast<std::int64_t>(opt_.sdo_timeout * 1e9);
  auto fail = [&](const std::string& why) { return hal::Result::failure(name + ": " + why + "; nothing was enabled"); };
  if (hal::Result r = reset_and_find(t, m.spec.node, name, &m.nmt, m.boot_up_seen); !r.ok)
    return hal::Result::failure(r.message + "; nothing was enabled");
  auto other = [&](const can::Frame& f) {
    std::uint8_t node = 0;
    canopen::NmtState s{};
    if (!f.is_error() && canopen::decode_heartbeat(f, node, s) && node == m.spec.node) m.nmt = s;
  };
  SdoClient sdo(t, m.spec.node, sdo_ns, other, opt_.sdo_retries);

  // What it is, and whether it has the groups the lines need.
  const SdoResult type = sdo.read(canopen::od::kDeviceType, 0);
  if (!type.ok) return fail(type.error);
  if ((type.value & 0xFFFF) != cia401::kProfile)
    return fail("device type (0x1000) " + hex(type.value, 8) + " is not a CiA 401 I/O module (profile " +
                std::to_string(type.value & 0xFFFF) + ", expected 401)");
  for (const auto& [index, need, what] : {std::tuple{cia401::kInputs8, m.spec.groups_in, "input"},
                                          std::tuple{cia401::kOutputs8, m.spec.groups_out, "output"}}) {
    if (need == 0) continue;
    const SdoResult r = sdo.read(index, 0);
    if (!r.ok) return fail(r.error + " (the number of " + what + " groups)");
    const auto has = static_cast<int>(r.value & 0xFF);
    if (has < need)
      return fail(hex(index, 4) + " sub 0 says " + std::to_string(has) + " " + what + (has == 1 ? " group" : " groups") +
                  "; a configured line needs group " + std::to_string(need) + " (" + hex(index, 4) + " sub " +
                  std::to_string(need) + ")");
  }

  // Heartbeats: its own, and its watch on the master's (on loss it sets its
  // outputs to 0, as a drive stops when the master does).
  if (auto e = sdo_write(sdo, canopen::od::kProducerHeartbeat, 0, opt_.heartbeat_ms, 2); !e.empty()) return fail(e);
  {
    const std::uint32_t consumer = (static_cast<std::uint32_t>(opt_.master_node) << 16) | (3u * opt_.master_heartbeat_ms);
    if (const SdoResult r = sdo.write(canopen::od::kConsumerHeartbeat, 1, consumer, 4); !r.ok)
      return fail(r.error + (absent(r) ? " (the module cannot watch the master's heartbeat: its outputs would stay as they "
                                         "are when stewartd stops)"
                                       : ""));
  }

  // PDOs: TPDO1 = its input groups, event-driven; RPDO1 = its output groups,
  // applied at the SYNC; the rest off.
  if (m.spec.groups_in > 0) {
    if (auto e = map_pdo(sdo, canopen::od::kTpdoComm, canopen::od::kTpdoMap, canopen::tpdo_id(1, m.spec.node), m.tpdo,
                         kTransmissionEvent, kInputEventTimerMs);
        !e.empty())
      return fail(e);
  } else if (auto e = disable_pdo(sdo, canopen::od::kTpdoComm, canopen::tpdo_id(1, m.spec.node)); !e.empty()) {
    return fail(e);
  }
  if (m.spec.groups_out > 0) {
    if (auto e = map_pdo(sdo, canopen::od::kRpdoComm, canopen::od::kRpdoMap, canopen::rpdo_id(1, m.spec.node), m.rpdo);
        !e.empty())
      return fail(e);
  } else if (auto e = disable_pdo(sdo, canopen::od::kRpdoComm, canopen::rpdo_id(1, m.spec.node)); !e.empty()) {
    return fail(e);
  }
  for (int n = 2; n <= 4; ++n) {
    const auto k = static_cast<std::uint16_t>(n - 1);
    if (auto e = disable_pdo(sdo, static_cast<std::uint16_t>(canopen::od::kTpdoComm + k), canopen::tpdo_id(n, m.spec.node));
        !e.empty())
      return fail(e);
    if (auto e = disable_pdo(sdo, static_cast<std::uint16_t>(canopen::od::kRpdoComm + k), canopen::rpdo_id(n, m.spec.node));
        !e.empty())
      return fail(e);
  }
  return hal::Result::success();
}

hal::Result CanActuators::boot_drive(int leg) {
  Drive& d = (*drive_)[u(leg)];
  can::Transport& t = *buses_[u(d.bus)].transport;
  const std::string name = who(leg);
  const auto sdo_ns = static_cast<std::int64_t>(opt_.sdo_timeout * 1e9);

  // Heartbeats of this drive seen meanwhile.
  auto other = [&](const can::Frame& f) {
    std::uint8_t node = 0;
    canopen::NmtState s{};
    if (!f.is_error() && canopen::decode_heartbeat(f, node, s) && node == d.node) d.nmt = s;
  };

  // 1. NMT reset communication, then its boot-up message (or an answer to the SDO probe).
  d.identity = DriveIdentity{};
  if (hal::Result r = reset_and_find(t, d.node, name, &d.nmt, d.identity.boot_up_seen); !r.ok) return r;

  // The transfers from here on; those it tried again are noted in the
  // identity whichever way the boot ends (stewartd prints them).
  SdoClient sdo(t, d.node, sdo_ns, other, opt_.sdo_retries);
  struct NoteRetries {
    const SdoClient& sdo;
    DriveIdentity& id;
    ~NoteRetries() {
      id.sdo_retries = sdo.retried();
      id.sdo_retry = sdo.last_retry();
    }
  } note{sdo, d.identity};

  auto rd = [&](std::uint16_t index, std::uint8_t sub, std::uint32_t& value) -> std::string {
    const SdoResult r = sdo.read(index, sub);
    if (!r.ok) return r.error;
    value = r.value;
    return {};
  };
  auto wr = [&](std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) -> std::string {
    const SdoResult r = sdo.write(index, sub, value, size);
    return r.ok ? std::string() : r.error;
  };
  auto fail = [&](const std::string& why) { return hal::Result::failure(name + ": " + why + "; nothing was enabled"); };

  // 2. What it is.
  std::uint32_t device_type = 0, modes = 0, rated = 0;
  if (auto e = rd(canopen::od::kDeviceType, 0, device_type); !e.empty()) return fail(e);
  if ((device_type & 0xFFFF) != canopen::kProfileCia402)
    return fail("device type (0x1000) " + hex(device_type, 8) + " is not a CiA 402 drive (profile " +
                std::to_string(device_type & 0xFFFF) + ", expected 402)");
  if (auto e = rd(canopen::od::kSupportedModes, 0, modes); !e.empty()) return fail(e);
  if ((modes & canopen::supported_mode_bit(canopen::kModeCst)) == 0)
    return fail("supported drive modes (0x6502) " + hex(modes, 8) + " lack cyclic synchronous torque (mode 10, bit 9)");
  if (opt_.homing.run && (modes & canopen::supported_mode_bit(canopen::kModeHoming)) == 0)
    return fail("supported drive modes (0x6502) " + hex(modes, 8) + " lack homing (mode 6, bit 5): [can.drive] homing_method " +
                "needs a drive that homes itself");
  if (auto e = rd(canopen::od::kRatedTorque, 0, rated); !e.empty()) return fail(e);
  const auto want_rated = static_cast<std::uint32_t>(std::lround(spec_[u(leg)].scaling.rated_torque * 1000.0));
  if (rated != want_rated)
    return fail("motor rated torque (0x6076) is " + std::to_string(rated) + " mN m, the configuration says " +
                std::to_string(want_rated) + " mN m ([can.drive] rated_torque)");

  // Who it is: 0x1018 sub 1 is mandatory, the rest is optional (an abort
  // for an object or sub-index the drive lacks leaves it out).
  DriveIdentity& id = d.identity;
  if (auto e = rd(canopen::od::kIdentity, 1, id.vendor); !e.empty()) return fail(e);
  auto optional = [&](std::uint16_t index, std::uint8_t sub, std::uint32_t& value, bool& has) -> std::string {
    const SdoResult r = sdo.read(index, sub);
    has = r.ok;
    if (r.ok) value = r.value;
    const bool absent = r.abort_code == canopen::abort::kNoObject || r.abort_code == canopen::abort::kNoSubindex;
    return r.ok || absent ? std::string() : r.error;
  };
  if (auto e = optional(canopen::od::kIdentity, 2, id.product, id.has_product); !e.empty()) return fail(e);
  if (auto e = optional(canopen::od::kIdentity, 3, id.revision, id.has_revision); !e.empty()) return fail(e);
  if (auto e = optional(canopen::od::kIdentity, 4, id.serial, id.has_serial); !e.empty()) return fail(e);
  if (opt_.expect_vendor != 0 && id.vendor != opt_.expect_vendor)
    return fail("vendor id (0x1018 sub 1) " + hex(id.vendor, 8) + " is not [can.drive] expect_vendor = " + hex(opt_.expect_vendor, 8) +
                " (another make of drive on this node?)");
  if (opt_.expect_product != 0 && (!id.has_product || id.product != opt_.expect_product))
    return fail("product code (0x1018 sub 2) " + (id.has_product ? hex(id.product, 8) : std::string("absent")) +
                " is not [can.drive] expect_product = " + hex(opt_.expect_product, 8));
  {
    const SdoResult r = sdo.read_bytes(canopen::od::kDeviceName, 0);
    if (r.ok) {
      for (const std::uint8_t ch : r.data)
        if (ch != 0) id.name += (ch >= 0x20 && ch < 0x7F) ? static_cast<char>(ch) : '?';
    } else if (r.abort_code != canopen::abort::kNoObject && r.abort_code != canopen::abort::kNoSubindex) {
      return fail(r.error);
    }
  }

  // 3. The drive profile's values and [can.drive.sdo], as a CiA 302
  // configuration manager writes a DCF: before the PDO mapping, each read
  // back where the object can be read (the master's own writes below win).
  for (const canopen::BootWrite& w : opt_.boot_writes) {
    std::string why;
    const auto bytes = canopen::encode_value(w.data_type, w.text, d.node, why);
    if (!bytes) return fail(w.origin + ": " + why);
    const bool expedited = bytes->size() <= 4;
    std::uint32_t v = 0;
    for (std::size_t k = 0; expedited && k < bytes->size(); ++k) v |= static_cast<std::uint32_t>((*bytes)[k]) << (8 * k);
    const SdoResult r = expedited ? sdo.write(w.index, w.sub, v, static_cast<std::uint8_t>(bytes->size()))
                                  : sdo.write_bytes(w.index, w.sub, *bytes);
    if (!r.ok) return fail(r.error + " (" + w.origin + ")");
    const SdoResult back = expedited ? sdo.read(w.index, w.sub) : sdo.read_bytes(w.index, w.sub);
    if (!back.ok) {
      if (back.abort_code != 0) continue;  // write-only, or not readable: written is all there is
      return fail(back.error + " (reading back " + w.origin + ")");
    }
    const std::uint32_t mask = bytes->size() >= 4 ? 0xFFFFFFFFu : (1u << (8 * bytes->size())) - 1u;
    if (expedited ? (back.value & mask) != v : back.data != *bytes)
      return fail("object " + hex(w.index, 4) + " sub " + std::to_string(w.sub) + " reads back " +
                  (expedited ? hex(back.value & mask, 2 * static_cast<int>(bytes->size())) : std::string("other bytes")) +
                  " after writing " + w.text + " (" + w.origin + "): the drive did not keep the value");
  }

  // 4. Heartbeats: the drive's own, and its watch on the master's (none:
  // nothing written, whatever the drive has in 0x1016 stays).
  const MasterWatch watch = spec_[u(leg)].watch;
  // Node guarding: the drive's heartbeat off (a node uses one of the two),
  // the guard time and life time factor; the master's guard requests then
  // go out with its heartbeat and the drive's answers stand for its heartbeat.
  if (auto e = wr(canopen::od::kProducerHeartbeat, 0, watch == MasterWatch::kNodeGuarding ? 0u : opt_.heartbeat_ms, 2); !e.empty())
    return fail(e);
  if (watch == MasterWatch::kNodeGuarding) {
    for (const auto& [index, value, size] : {std::tuple{canopen::od::kGuardTime, opt_.master_heartbeat_ms, std::uint8_t{2}},
                                             std::tuple{canopen::od::kLifeTimeFactor, 3u, std::uint8_t{1}}})
      if (const SdoResult r = sdo.write(index, 0, value, size); !r.ok) {
        const bool absent = r.abort_code == canopen::abort::kNoObject || r.abort_code == canopen::abort::kNoSubindex;
        return fail(r.error + (absent ? " (the drive has no node guarding: [can.drive] drive_watches_master = \"heartbeat\")" : ""));
      }
  }
  if (watch == MasterWatch::kHeartbeat) {
    const std::uint32_t consumer = (static_cast<std::uint32_t>(opt_.master_node) << 16) | (3u * opt_.master_heartbeat_ms);
    if (const SdoResult r = sdo.write(canopen::od::kConsumerHeartbeat, 1, consumer, 4); !r.ok) {
      const bool absent = r.abort_code == canopen::abort::kNoObject || r.abort_code == canopen::abort::kNoSubindex;
      return fail(r.error + (absent ? " (the drive cannot watch the master's heartbeat: [can.drive] drive_watches_master = "
                                      "\"none\" runs it without, see docs/can-backend.md)"
                                    : ""));
    }
  }

  // 5. PDOs (CiA 301 re-mapping: invalid, count 0, entries, count, type, valid).
  // TPDO3 = the digital inputs 0x60FD when a safety line reads them (on
  // every drive: one mapping for all), event-driven with the event timer.
  const std::uint8_t node = d.node;
  if (auto e = map_pdo(sdo, canopen::od::kRpdoComm, canopen::od::kRpdoMap, canopen::rpdo_id(1, node), rpdo1_); !e.empty())
    return fail(e);
  for (int n = 2; n <= 4; ++n)
    if (auto e = disable_pdo(sdo, static_cast<std::uint16_t>(canopen::od::kRpdoComm + n - 1), canopen::rpdo_id(n, node));
        !e.empty())
      return fail(e);
  if (auto e = map_pdo(sdo, canopen::od::kTpdoComm, canopen::od::kTpdoMap, canopen::tpdo_id(1, node), tpdo1_); !e.empty())
    return fail(e);
  if (opt_.velocity_pdo) {
    if (auto e = map_pdo(sdo, canopen::od::kTpdoComm + 1, canopen::od::kTpdoMap + 1, canopen::tpdo_id(2, node), tpdo2_);
        !e.empty())
      return fail(e);
  } else if (auto e = disable_pdo(sdo, canopen::od::kTpdoComm + 1, canopen::tpdo_id(2, node)); !e.empty()) {
    return fail(e);
  }
  if (plan_.drive_inputs) {
    if (auto e = map_pdo(sdo, canopen::od::kTpdoComm + 2, canopen::od::kTpdoMap + 2, canopen::tpdo_id(3, node), tpdo3_,
                         kTransmissionEvent, kInputEventTimerMs);
        !e.empty())
      return fail(e + " (TPDO3: the digital inputs 0x60FD a safety line reads)");
  } else if (auto e = disable_pdo(sdo, canopen::od::kTpdoComm + 2, canopen::tpdo_id(3, node)); !e.empty()) {
    return fail(e);
  }
  if (opt_.dc_link_min > 0.0) {
    // TPDO4 = the DC-link voltage 0x6079 ([can.drive] dc_link_min), read
    // once here first: a drive without it is refused, and a DC link that is
    // low already is a power warning from the first cycle.
    const SdoResult r = sdo.read(canopen::od::kDcLinkVoltage, 0);
    if (!r.ok)
      return fail(r.error + (absent(r) ? " (the DC-link voltage 0x6079: [can.drive] dc_link_min = 0 runs without it, the "
                                         "drive's EMCY 0x3220 alone telling a low DC link)"
                                       : ""));
    d.dc_link_mv = r.value;
    d.dc_link_known = true;
    if (auto e = map_pdo(sdo, canopen::od::kTpdoComm + 3, canopen::od::kTpdoMap + 3, canopen::tpdo_id(4, node), tpdo4_,
                         static_cast<std::uint8_t>(dc_link_every(opt_.rate_hz)));
        !e.empty())
      return fail(e + " (TPDO4: the DC-link voltage 0x6079 [can.drive] dc_link_min watches)");
  } else if (auto e = disable_pdo(sdo, canopen::od::kTpdoComm + 3, canopen::tpdo_id(4, node)); !e.empty()) {
    return fail(e);
  }

  // 6. The SYNC period (for the drive's own SYNC watch; optional), the
  // quick stop option (6: quick stop ramp, then stay in "quick stop active",
  // holding: what FAULT_HOLD relies on; a drive without 0x605A keeps its own
  // and stewartd says so), the torque limit and the mode.
  const auto period_us = static_cast<std::uint32_t>(std::lround(1e6 / opt_.rate_hz));
  if (const SdoResult r = sdo.write(canopen::od::kSyncPeriod, 0, period_us, 4);
      !r.ok && r.abort_code != canopen::abort::kNoObject)
    return fail(r.error);
  {
    const SdoResult r = sdo.write(canopen::od::kQuickStopOption, 0, static_cast<std::uint32_t>(kQuickStopHold), 2);
    id.quick_stop_option = r.ok;
    if (!r.ok && r.abort_code != canopen::abort::kNoObject) return fail(r.error);
  }
  if (opt_.quick_stop_deceleration > 0.0) {
    // How fast that quick stop slows the leg (position units per s^2).
    const double counts = opt_.quick_stop_deceleration * spec_[u(leg)].scaling.counts_per_metre;
    const auto value = static_cast<std::uint32_t>(std::clamp(std::llround(counts), 1LL, 4294967295LL));
    const SdoResult r = sdo.write(canopen::od::kQuickStopDeceleration, 0, value, 4);
    id.quick_stop_deceleration = r.ok;
    if (!r.ok && r.abort_code != canopen::abort::kNoObject) return fail(r.error);
  }
  {
    // The reaction to a lost master (heartbeat, life guarding): quick stop,
    // what the platform needs (0x6007 = 3); a drive without 0x6007 has its own.
    const SdoResult r = sdo.write(canopen::od::kAbortConnectionOption, 0, 3u, 2);
    id.abort_connection_option = r.ok;
    if (!r.ok && r.abort_code != canopen::abort::kNoObject) return fail(r.error);
  }
  // A brake test's hold left set (a stewartd killed in the middle of
  // --brake-test: a reset of communication keeps 0x60FE): "set brake" (sub
  // 1 bit 0) and then its mask (sub 2 bit 0) cleared, the drive's other
  // outputs as they are. A drive without 0x60FE has none.
  for (const std::uint8_t sub : {std::uint8_t{1}, std::uint8_t{2}}) {
    const SdoResult r = sdo.read(canopen::od::kDigitalOutputs, sub);
    const bool absent = r.abort_code == canopen::abort::kNoObject || r.abort_code == canopen::abort::kNoSubindex;
    if (!r.ok && !absent) return fail(r.error);
    if (!r.ok) break;
    if ((r.value & 1u) != 0)
      if (auto e = wr(canopen::od::kDigitalOutputs, sub, r.value & ~1u, 4); !e.empty())
        return fail(e + " (releasing a brake test's hold)");
  }
  // Homing (stewartd --home): the method, speeds, acceleration and home
  // offset, the low force limit, and mode 6 instead of CST.
  const HomingOptions& h = opt_.homing;
  if (h.run) {
    if (auto e = wr(canopen::od::kHomingMethod, 0, static_cast<std::uint8_t>(h.method), 1); !e.empty()) return fail(e);
    for (std::uint8_t sub = 1; sub <= 2; ++sub)
      if (auto e = wr(canopen::od::kHomingSpeeds, sub, h.speed, 4); !e.empty()) return fail(e);
    if (auto e = wr(canopen::od::kHomingAcceleration, 0, h.acceleration, 4); !e.empty()) return fail(e);
    if (auto e = wr(canopen::od::kHomeOffset, 0, static_cast<std::uint32_t>(h.home_offset[u(leg)]), 4); !e.empty())
      return fail(e);
  }
  const std::uint32_t torque_limit = h.run ? h.torque_permille : static_cast<std::uint32_t>(spec_[u(leg)].scaling.max_torque_permille);
  if (auto e = wr(canopen::od::kMaxTorque, 0, torque_limit, 2); !e.empty()) return fail(e);
  const std::int8_t mode = h.run ? canopen::kModeHoming : canopen::kModeCst;
  if (auto e = wr(canopen::od::kModesOfOperation, 0, static_cast<std::uint8_t>(mode), 1); !e.empty()) return fail(e);
  std::uint32_t display = 0;
  if (auto e = rd(canopen::od::kModesDisplay, 0, display); !e.empty()) return fail(e);
  if (static_cast<std::int8_t>(display & 0xFF) != mode)
    return fail("modes of operation display (0x6061) reads " + std::to_string(static_cast<std::int8_t>(display & 0xFF)) +
                " after writing " + std::to_string(mode) + (h.run ? " (homing)" : " (cyclic synchronous torque)") + " to 0x6060");
  return hal::Result::success();
}

hal::Result CanActuators::prime() {
  const auto sdo_ns = static_cast<std::int64_t>(opt_.sdo_timeout * 1e9);
  // NMT start, every drive; then one RPDO (disabled, no torque) and a SYNC per bus.
  for (int i = 0; i < hal::kLegs; ++i) {
    Drive& d = (*drive_)[u(i)];
    can::Transport& t = *buses_[u(d.bus)].transport;
    if (!send_retry(t, canopen::nmt(canopen::NmtCommand::kStart, d.node), wall_ns() + sdo_ns))
      return hal::Result::failure(who(i) + ": cannot send NMT start on " + t.name() + "; nothing was enabled");
  }
  for (int m = 0; m < static_cast<int>(modules_.size()); ++m) {
    can::Transport& t = *buses_[u(modules_[u(m)].spec.bus)].transport;
    if (!send_retry(t, canopen::nmt(canopen::NmtCommand::kStart, modules_[u(m)].spec.node), wall_ns() + sdo_ns))
      return hal::Result::failure(who_module(m) + ": cannot send NMT start on " + t.name() + "; nothing was enabled");
  }
  // RPDO1 to leg i: controlword "disable voltage", no torque.
  auto send_disabled = [&](int i) {
    const Drive& d = (*drive_)[u(i)];
    const std::array<std::int64_t, 2> v{canopen::controlword::kDisableVoltage, 0};
    can::Frame f;
    f.id = canopen::rpdo_id(1, d.node);
    canopen::pdo_pack(rpdo1_, v, f);
    return send_retry(*buses_[u(d.bus)].transport, f, wall_ns() + sdo_ns);
  };
  for (int i = 0; i < hal::kLegs; ++i)
    if (!send_disabled(i))
      return hal::Result::failure(who(i) + ": cannot send RPDO1 on " + bus_name((*drive_)[u(i)].bus) + "; nothing was enabled");
  // The priming SYNC, again every kPrimeRetry until every drive answered
  // one: a drive may still be entering operational when the first comes
  // right after its NMT start (or, on a loaded machine, a frame is late).
  constexpr std::int64_t kPrimeRetry = 250'000'000;  // [ns]
  const std::int64_t give_up = wall_ns() + static_cast<std::int64_t>(opt_.boot_timeout * 1e9);
  bool all = false;
  for (bool first = true; !all; first = false) {
    if (!first)
      for (int i = 0; i < hal::kLegs; ++i) (void)send_disabled(i);  // (a drive that still does not answer is named below)
    ++sync_count_;
    for (auto& b : buses_)
      if (!send_retry(*b.transport, canopen::sync_frame(), wall_ns() + sdo_ns))
        return hal::Result::failure("bus " + b.transport->name() + ": cannot send SYNC; nothing was enabled");
    const std::int64_t left = give_up - wall_ns();
    if (left <= 0) break;
    all = wait_for_answers(std::min(left, kPrimeRetry));
    if (wall_ns() >= give_up) break;
  }
  const std::int64_t now = clock_ != nullptr ? clock_->now_ns() : 0;
  for (int i = 0; i < hal::kLegs; ++i) {
    Drive& d = (*drive_)[u(i)];
    if (!all && (d.answered1 != sync_count_ || (opt_.velocity_pdo && d.answered2 != sync_count_))) {
      char buf[128];
      std::snprintf(buf, sizeof buf, ": no TPDO%s within %g s of NMT start and the first SYNC", opt_.velocity_pdo ? "1/2" : "1",
                    opt_.boot_timeout);
      return hal::Result::failure(who(i) + buf + " (is it operational?); nothing was enabled");
    }
    // The heartbeat watch starts now, on the loop's clock.
    d.last_hb_ns = now;
    d.heartbeat_lost = false;
  }
  // The modules' too. Their lines are unknown until their first TPDO1 comes
  // (sent on entering operational, or by the event timer within 100 ms): the
  // boot does not wait for it.
  for (Module& m : modules_) {
    m.last_hb_ns = now;
    m.heartbeat_lost = false;
  }
  return hal::Result::success();
}

bool CanActuators::hold_brakes(bool closed) {
  hold_brakes_error_.clear();
  const auto sdo_ns = static_cast<std::int64_t>(opt_.sdo_timeout * 1e9);
  auto set = [&](int leg, bool on) -> std::string {
    Drive& d = (*drive_)[u(leg)];
    const int bus = d.bus;
    SdoClient sdo(*buses_[u(bus)].transport, d.node, sdo_ns,
                  [&](const can::Frame& f) { process(bus, f, clock_ != nullptr ? clock_->now_ns() : 0); }, opt_.sdo_retries);
    // Bit 0 of each sub-index only (the drive's other outputs as they are):
    // the mask first when closing, last when opening, so the bit is never
    // set unmasked.
    auto bit0 = [&](std::uint8_t sub) -> std::string {
      const SdoResult r = sdo.read(canopen::od::kDigitalOutputs, sub);
      if (!r.ok) return r.error;
      const std::uint32_t v = on ? (r.value | 1u) : (r.value & ~1u);
      if (v == r.value) return {};
      const SdoResult w = sdo.write(canopen::od::kDigitalOutputs, sub, v, 4);
      return w.ok ? std::string() : w.error;
    };
    for (const std::uint8_t sub : on ? std::array<std::uint8_t, 2>{2, 1} : std::array<std::uint8_t, 2>{1, 2})
      if (std::string e = bit0(sub); !e.empty()) return e;
    return {};
  };
  // Every drive is tried; a refusal is reported for the first that refused.
  // Closing: when one refuses, every drive (that one too: its write may have
  // taken effect with only the answer lost) is released again.
  bool ok = true;
  for (int leg = 0; leg < hal::kLegs; ++leg) {
    if (const std::string e = set(leg, closed); !e.empty() && ok) {
      hold_brakes_error_ = who(leg) + ": " + (closed ? "set brake" : "release the brake test's hold") + " (0x60FE): " + e;
      ok = false;
      if (closed) break;
    }
  }
  if (!ok && closed)
    for (int k = 0; k < hal::kLegs; ++k) (void)set(k, false);
  return ok;
}

}  // namespace stewart::drives
