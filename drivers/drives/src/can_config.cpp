// [can]: the CAN backend's table (see stewart/drives/can_config.hpp and
// docs/can-backend.md). Defaults of the drive's scaling come from the
// platform's [platform.actuator] and [platform.legs], so a file that names a
// platform needs no [can.drive] unless the drives differ from it. The bus-load
// check needs the frame timing of drivers/canopen and runs at start
// (stewartd's CAN backend), with its figures in the message.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <cstdint>
#include <string>
#include <vector>

#include "stewart/config/reader.hpp"
#include "stewart/config/section.hpp"
#include "stewart/config/toml_writer.hpp"
#include "stewart/drives/can_config.hpp"

namespace stewart::drives {

namespace {

using config::format_number;
using config::Key;
using config::Range;
using config::Table;

// [can]'s scalar keys, in the order of the file. buses, leg_bus and leg_node
// (lists, checked against each other) are read apart, between the first two
// and the rest; the checks between keys follow the reading.
const Key<CanConfig> kCanKeys[] = {
    {"bitrate", &CanConfig::bitrate, {}, 10000, 1000000, "[bit/s]", "of every bus, for the bus-load check"},
    {"load_limit", &CanConfig::load_limit, Range::left_open(0.0, 1.0), 0, 0, "", "worst-case bus load per cycle allowed"},
    {"master_node", &CanConfig::master_node, {}, 1, 127, "", "node id of the master's heartbeat"},
    {"heartbeat_ms", &CanConfig::heartbeat_ms, {}, 1, 65535, "[ms]", "the drives' heartbeat producer time (0x1017)"},
    {"heartbeat_timeout_ms", &CanConfig::heartbeat_timeout_ms, {}, 1, 65535, "[ms]", "the master's consumer timeout per drive"},
    {"master_heartbeat_ms", &CanConfig::master_heartbeat_ms, {}, 1, 21845, "[ms]", "the master's heartbeat"},
    {"sdo_timeout", &CanConfig::sdo_timeout, Range::left_open(0.0, 10.0), 0, 0, "[s]", "per SDO request at boot"},
    {"sdo_retries", &CanConfig::sdo_retries, {}, 0, 10, "", "a failed transfer (timeout, broken exchange) is tried this many times more"},
    {"boot_timeout", &CanConfig::boot_timeout, Range::left_open(0.0, 60.0), 0, 0, "[s]", "for a boot-up message"},
    {"lockstep", &CanConfig::lockstep, {}, 0, 0, "", "the loop's clock is the SYNC count (simulated drives)"},
    {"lockstep_timeout", &CanConfig::lockstep_timeout, Range::left_open(0.0, 60.0), 0, 0, "[s]", "wall-clock wait per cycle"},
    {"velocity_pdo", &CanConfig::velocity_pdo, {}, 0, 0, "", "TPDO2 = velocity actual; false: from positions"},
    // Any bandwidth > 0 is a stable filter (its double pole exp(-2 pi f T) is
    // inside the unit circle); 0 stands for the default, the loop rate / 4.
    {"velocity_bandwidth_hz", &CanConfig::velocity_bandwidth_hz, Range::non_negative(), 0, 0, "[Hz]",
     "the observer's when velocity_pdo = false; 0 = rate / 4"},
};
constexpr std::size_t kCanKeysBeforeLegs = 2;  // bitrate, load_limit

// [can.drive]'s identity checks (boot refuses a drive that reports another).
const Key<CanDriveConfig> kDriveIdentityKeys[] = {
    {"expect_vendor", &CanDriveConfig::expect_vendor, {}, 0, 0xFFFFFFFF, "", "0x1018 sub 1 of every drive; 0 = any"},
    {"expect_product", &CanDriveConfig::expect_product, {}, 0, 0xFFFFFFFF, "", "0x1018 sub 2 of every drive; 0 = any"},
    {"brake_engage_ms", &CanDriveConfig::brake_engage_ms, {}, 0, 2000, "[ms]",
     "from a disable to the brakes holding; PARKED waits for it"},
    {"dc_link_min", &CanDriveConfig::dc_link_min, Range::closed(0.0, 2000.0), 0, 0, "[V]",
     "0x6079 below this: a power warning, the platform parks; 0 = not read"},
    {"quick_stop_deceleration", &CanDriveConfig::quick_stop_deceleration, Range::closed(0.0, 1000.0), 0, 0, "[m/s^2]",
     "0x6085: a quick stop slows each leg at this rate; 0 = the drive's own"},
    {"homing_method", &CanDriveConfig::homing_method, {}, -128, 127, "", "0x6098 for stewartd --home; 0 = no homing"},
    {"homing_speed", &CanDriveConfig::homing_speed, Range::left_open(0.0, 0.1), 0, 0, "[m/s]", "0x6099 sub 1 and 2"},
    {"homing_acceleration", &CanDriveConfig::homing_acceleration, Range::left_open(0.0, 1.0), 0, 0, "[m/s^2]", "0x609A"},
    {"homing_force", &CanDriveConfig::homing_force, Range::non_negative(), 0, 0, "[N]",
     "0x6072 while homing; 0 = 1.5 x the largest static leg force at park"},
    {"homing_spread", &CanDriveConfig::homing_spread, Range::left_open(0.0, 0.1), 0, 0, "[m]",
     "the legs still homing may move apart this much"},
    {"homing_timeout", &CanDriveConfig::homing_timeout, Range::closed(0.0, 3600.0), 0, 0, "[s]",
     "0 = the stroke at homing_speed + 5 s"},
};

// [can.drive] but zero_offset (six, or one for all, read apart).
const Key<canopen::DriveScaling> kDriveKeys[] = {
    {"lead", &canopen::DriveScaling::lead, Range::positive(), 0, 0, "[m/rev]", "screw lead"},
    {"efficiency", &canopen::DriveScaling::efficiency, Range::left_open(0.0, 1.0), 0, 0, "", "screw efficiency"},
    {"rated_torque", &canopen::DriveScaling::rated_torque, Range::left_open(0.0, 4294967.0), 0, 0, "[N m]",
     "motor rated torque, checked against 0x6076"},
    {"max_torque_permille", &canopen::DriveScaling::max_torque_permille, {}, 1, 32767, "[0.1 % of rated]", "0x6072"},
    {"counts_per_metre", &canopen::DriveScaling::counts_per_metre, Range::positive(), 0, 0, "[counts/m]", ""},
};

constexpr std::size_t kMaxIfName = 15;  // IFNAMSIZ - 1

std::string quote(const std::string& s) { return "\"" + s + "\""; }

std::string trim(std::string s) {
  s.erase(0, s.find_first_not_of(" \t"));
  s.erase(s.find_last_not_of(" \t") + 1);
  return s;
}

// Empty when `spec` is a bus can::open_transport accepts in form, else why not.
std::string check_bus_spec(const std::string& spec) {
  const auto colon = spec.find(':');
  auto ifname_ok = [](const std::string& n) {
    if (n.empty() || n.size() > kMaxIfName) return false;
    for (const char ch : n)
      if (ch == '/' || ch == ' ' || ch == ':' || ch == ',') return false;
    return true;
  };
  if (colon == std::string::npos) {
    if (ifname_ok(spec)) return {};
    return "is not an interface name (1..15 characters, no '/', ' ' or ':')";
  }
  const std::string kind = spec.substr(0, colon), rest = spec.substr(colon + 1);
  if (kind == "socketcan") {
    if (ifname_ok(rest)) return {};
    return "needs an interface name of 1..15 characters after \"socketcan:\"";
  }
  if (kind == "udp") {
    if (!rest.empty()) return {};
    return "needs a directory after \"udp:\"";
  }
  return "has an unknown transport \"" + kind + "\"";
}

std::string ints(const std::array<int, kLegs>& v) {
  std::string s = "[";
  for (int i = 0; i < kLegs; ++i) s += (i ? ", " : "") + std::to_string(v[static_cast<std::size_t>(i)]);
  return s + "]";
}

// Six integers in [lo, hi]; false (after reporting) otherwise.
bool read_int6(const Table& t, const char* key, int lo, int hi, std::array<int, kLegs>& out) {
  if (!t.has(key)) {
    t.accept({key});
    return true;
  }
  const auto v = t.required_array(key, kLegs, Range::closed(lo, hi));
  if (!v) return false;
  std::array<int, kLegs> r{};
  for (int i = 0; i < kLegs; ++i) {
    const double x = (*v)[static_cast<std::size_t>(i)];
    if (x != std::floor(x)) {
      t.error(key, "entry " + std::to_string(i) + " must be an integer in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "], got " + format_number(x));
      return false;
    }
    r[static_cast<std::size_t>(i)] = static_cast<int>(x);
  }
  out = r;
  return true;
}

// [can.drive] dcf: the profile read, checked against what the master needs,
// its ParameterValues as boot writes. Errors at the dcf key, each naming the
// profile's own file:line.
void read_dcf(const Table& d, const std::string& base_dir, CanDriveConfig& dr) {
  dr.dcf = d.optional_string("dcf", "");
  if (dr.dcf.empty()) return;
  std::filesystem::path p(dr.dcf);
  if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
  const canopen::EdsLoad r = canopen::load_eds(p.lexically_normal().string());
  for (const std::string& e : r.errors) d.error("dcf", e);
  if (!r.ok()) return;
  bool heartbeat = false, guarding = false;
  for (const auto& w : dr.watches_master) {
    heartbeat = heartbeat || w == "heartbeat";
    guarding = guarding || w == "node-guarding";
  }
  for (const std::string& e : canopen::check_for_master(*r.file, heartbeat, guarding)) d.error("dcf", "the drive cannot run: " + e);
  std::vector<std::string> errors;
  dr.boot_writes = canopen::boot_writes(*r.file, dr.dcf_pdo_skipped, errors);
  for (const std::string& e : errors) d.error("dcf", e);
  dr.profile = r.file;
}

// [can.drive.sdo]: "0xINDEX:SUB" = "TYPE:VALUE" (or "VALUE", typed by the profile).
void read_sdo_table(const Table& d, CanDriveConfig& dr) {
  const Table s = d.optional_table("sdo");
  if (!s.present()) return;
  struct Type {
    const char* name;
    std::uint16_t code;
  };
  static constexpr Type kTypes[] = {{"u8", canopen::dtype::kUint8},   {"u16", canopen::dtype::kUint16}, {"u32", canopen::dtype::kUint32},
                                    {"u64", canopen::dtype::kUint64}, {"i8", canopen::dtype::kInt8},    {"i16", canopen::dtype::kInt16},
                                    {"i32", canopen::dtype::kInt32},  {"i64", canopen::dtype::kInt64},  {"bool", canopen::dtype::kBoolean},
                                    {"real32", canopen::dtype::kReal32}, {"str", canopen::dtype::kVisibleString}};
  const std::string accepted = "; accepted: \"TYPE:VALUE\" with TYPE one of u8, u16, u32, u64, i8, i16, i32, i64, bool, real32, str "
                               "(e.g. \"u32:$NODEID+0x100\"), or \"VALUE\" for an object of the dcf";
  for (const std::string& key : s.keys()) {
    // The key: 0xINDEX:SUB.
    unsigned index = 0, sub = 0;
    const auto colon = key.find(':');
    const std::string ix = colon == std::string::npos ? key : key.substr(0, colon);
    const std::string sx = colon == std::string::npos ? std::string() : key.substr(colon + 1);
    const auto num = [](const std::string& t, unsigned& v) {
      const bool hexa = t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X');
      const char* b = t.data() + (hexa ? 2 : 0);
      const auto r = std::from_chars(b, t.data() + t.size(), v, hexa ? 16 : 10);
      return !t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size();
    };
    const std::string value = s.optional_string(key, "");
    if (colon == std::string::npos || !num(ix, index) || !num(sx, sub) || index > 0xFFFF || sub > 0xFF) {
      s.error(key, "is not an object address; expected \"0xINDEX:SUB\", e.g. \"0x2000:1\"");
      continue;
    }
    if (index >= 0x1400 && index <= 0x1BFF) {
      s.error(key, "is a PDO object: the master maps the PDOs itself (docs/can-backend.md, Boot)");
      continue;
    }
    std::uint16_t type = 0;
    std::string text = value;
    if (const auto c = value.find(':'); c != std::string::npos) {
      const std::string t = value.substr(0, c);
      for (const Type& k : kTypes)
        if (t == k.name) type = k.code;
      if (type == 0) {
        s.error(key, "\"" + value + "\": unknown type \"" + t + "\"" + accepted);
        continue;
      }
      text = value.substr(c + 1);
    } else if (const canopen::EdsEntry* e = dr.profile ? dr.profile->find(static_cast<std::uint16_t>(index), static_cast<std::uint8_t>(sub)) : nullptr) {
      type = e->data_type;
    } else {
      s.error(key, "\"" + value + "\" has no type" + std::string(dr.profile ? " and the dcf has no such object" : " (no dcf gives it)") + accepted);
      continue;
    }
    std::string why;
    if (!canopen::encode_value(type, text, 1, why)) {
      s.error(key, "\"" + value + "\": " + why);
      continue;
    }
    dr.boot_writes.push_back(canopen::BootWrite{static_cast<std::uint16_t>(index), static_cast<std::uint8_t>(sub), type, text,
                                                "[can.drive.sdo] \"" + key + "\""});
    dr.sdo.emplace_back(key, value);
  }
}

}  // namespace

void read_can_config(const config::Document& doc, const config::BackendContext& context, CanConfig& k) {
  const PlatformDescription& platform = context.platform;
  // Defaults that follow the platform.
  const ActuatorProps& a = platform.actuator;
  canopen::DriveScaling& sc = k.drive.scaling;
  sc.lead = a.screw_lead;
  sc.efficiency = a.efficiency;
  sc.rated_torque = a.rated_torque;
  sc.max_torque_permille = static_cast<int>(std::lround(std::min(32767.0, 1000.0 * a.peak_torque_ratio)));
  sc.counts_per_metre = a.counts_per_metre;
  k.drive.zero_offset.fill(platform.limits.hard_min);

  const Table t = doc.root().optional_table("can");
  const std::size_t errors_before = doc.errors().size();

  if (t.has("buses")) {
    const std::size_t before = doc.errors().size();
    const std::string list = t.optional_string("buses", "");
    std::vector<std::string> buses;
    bool ok = doc.errors().size() == before;  // not a string: reported, nothing to split
    std::size_t pos = 0;
    while (ok) {
      const auto comma = list.find(',', pos);
      const std::string item = trim(list.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
      if (const std::string why = check_bus_spec(item); !why.empty()) {
        t.error("buses", "bus " + std::to_string(buses.size()) + " " + quote(item) + " " + why +
                             "; accepted: comma-separated \"IFNAME\", \"socketcan:IFNAME\" or \"udp:PATH\", e.g. \"vcan0, vcan1\"");
        ok = false;
      }
      buses.push_back(item);
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    for (std::size_t i = 0; ok && i < buses.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (buses[i] == buses[j]) {
          t.error("buses", "bus " + quote(buses[i]) + " is named twice (entries " + std::to_string(j) + " and " +
                               std::to_string(i) + "); put every leg of one bus on one entry");
          ok = false;
          break;
        }
    if (ok) k.buses = buses;
  } else {
    t.accept({"buses"});
  }
  const std::span<const Key<CanConfig>> keys(kCanKeys);
  config::read_keys(t, k, keys.first(kCanKeysBeforeLegs));
  const bool bus_ok = read_int6(t, "leg_bus", 0, 63, k.leg_bus);
  const bool node_ok = read_int6(t, "leg_node", 1, 127, k.leg_node);
  config::read_keys(t, k, keys.subspan(kCanKeysBeforeLegs));

  const Table d = t.optional_table("drive");
  CanDriveConfig& dr = k.drive;
  config::read_keys<canopen::DriveScaling>(d, sc, kDriveKeys);
  config::read_keys<CanDriveConfig>(d, k.drive, kDriveIdentityKeys);
  {
    static constexpr std::string_view kWatches[] = {"heartbeat", "node-guarding", "none"};
    if (const auto w = d.optional_string_or_array("drive_watches_master", kLegs, kWatches))
      for (int i = 0; i < kLegs; ++i) dr.watches_master[static_cast<std::size_t>(i)] = (*w)[static_cast<std::size_t>(i)];
  }
  read_dcf(d, context.base_dir, dr);
  read_sdo_table(d, dr);
  if (const auto z = d.optional_scalar_or_array("zero_offset", kLegs)) {
    for (int i = 0; i < kLegs; ++i) dr.zero_offset[static_cast<std::size_t>(i)] = (*z)[static_cast<std::size_t>(i)];
    dr.zero_offset_given = true;
  }
  if (const auto h = d.optional_scalar_or_array("home_length", kLegs,
                                                Range::closed(platform.limits.hard_min, platform.limits.hard_max))) {
    for (int i = 0; i < kLegs; ++i) dr.home_length[static_cast<std::size_t>(i)] = (*h)[static_cast<std::size_t>(i)];
    dr.home_length_given = true;
  }

  if (doc.errors().size() != errors_before) return;
  // Cross-checks, once every value above was read cleanly.
  const int nbus = static_cast<int>(k.buses.size());
  if (bus_ok) {
    for (int i = 0; i < kLegs; ++i) {
      if (k.leg_bus[static_cast<std::size_t>(i)] >= nbus) {
        t.error("leg_bus", "leg " + std::to_string(i) + " names bus " + std::to_string(k.leg_bus[static_cast<std::size_t>(i)]) +
                               " but buses has " + std::to_string(nbus) + " (" + quote(k.buses.empty() ? "" : k.buses[0]) +
                               (nbus > 1 ? ", ..." : "") + "): each entry must be in [0, " + std::to_string(nbus - 1) + "]");
        return;
      }
    }
  }
  if (bus_ok && node_ok) {
    for (int i = 0; i < kLegs; ++i)
      for (int j = 0; j < i; ++j) {
        const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
        if (k.leg_bus[ui] == k.leg_bus[uj] && k.leg_node[ui] == k.leg_node[uj]) {
          t.error("leg_node", "legs " + std::to_string(j) + " and " + std::to_string(i) + " are both node " +
                                  std::to_string(k.leg_node[ui]) + " on bus " + quote(k.buses[static_cast<std::size_t>(k.leg_bus[ui])]) +
                                  ": node ids must be unique per bus (leg_bus = " + ints(k.leg_bus) + ", leg_node = " +
                                  ints(k.leg_node) + ")");
          return;
        }
      }
    for (int i = 0; i < kLegs; ++i)
      if (k.leg_node[static_cast<std::size_t>(i)] == k.master_node) {
        t.error("master_node", "must differ from every drive's node id; leg " + std::to_string(i) + " is node " +
                                   std::to_string(k.master_node));
        return;
      }
  }
  for (int b = 0; b < nbus; ++b) {
    bool used = false;
    for (int i = 0; i < kLegs; ++i) used = used || k.leg_bus[static_cast<std::size_t>(i)] == b;
    if (!used) {
      t.error("buses", "bus " + std::to_string(b) + " " + quote(k.buses[static_cast<std::size_t>(b)]) +
                           " has no leg (leg_bus = " + ints(k.leg_bus) + "); remove it or move legs to it");
      return;
    }
  }
  if (dr.homing_method != 0 && !dr.home_length_given) {
    d.error("homing_method", std::to_string(dr.homing_method) +
                                 " needs home_length: each leg's length [m] at its home position (one number or six, in [hard_min, "
                                 "hard_max] of the platform)");
    return;
  }
  bool guarded = false;
  for (const auto& w : dr.watches_master) guarded = guarded || w == "node-guarding";
  if (guarded && k.heartbeat_timeout_ms <= k.master_heartbeat_ms) {
    t.error("heartbeat_timeout_ms", "must be > master_heartbeat_ms = " + std::to_string(k.master_heartbeat_ms) +
                                        " with node-guarded drives (the guard period; their answers stand for their heartbeat), got " +
                                        std::to_string(k.heartbeat_timeout_ms));
  }
  if (k.heartbeat_timeout_ms <= k.heartbeat_ms) {
    t.error("heartbeat_timeout_ms", "must be > heartbeat_ms = " + std::to_string(k.heartbeat_ms) +
                                        " (a timeout of 3x the producer time is usual), got " +
                                        std::to_string(k.heartbeat_timeout_ms));
  }
  // Position counts are i32 on the wire: every leg length must fit.
  const double span_max = (platform.limits.hard_max + 0.1) * dr.scaling.counts_per_metre;
  for (int i = 0; i < kLegs; ++i) {
    const double z = dr.zero_offset[static_cast<std::size_t>(i)];
    if (std::abs(span_max - z * dr.scaling.counts_per_metre) > 2147483647.0 ||
        std::abs((platform.limits.hard_min - 0.1 - z) * dr.scaling.counts_per_metre) > 2147483647.0) {
      d.error("zero_offset", "leg " + std::to_string(i) + ": leg lengths in [hard_min, hard_max] of the platform do not fit in "
                             "the drive's 32-bit position count with zero_offset = " + format_number(z) + " m and counts_per_metre = " +
                             format_number(dr.scaling.counts_per_metre));
      return;
    }
  }
  if (context.selected && k.lockstep && k.lockstep_timeout * context.rate_hz < 1.0) {
    t.error("lockstep_timeout", "must be >= one control period = " + format_number(1.0 / context.rate_hz) + " s");
  }
}

std::vector<config::KeyDoc> documented_can_keys() {
  std::vector<config::KeyDoc> out;
  config::add_docs<CanConfig>(out, "can", kCanKeys);
  config::add_docs<canopen::DriveScaling>(out, "can.drive", kDriveKeys);
  config::add_docs<CanDriveConfig>(out, "can.drive", kDriveIdentityKeys);
  return out;
}

std::string describe_can_config(const CanConfig& k, const PlatformDescription& platform) {
  config::TomlWriter o;
  std::string buses;
  for (const auto& b : k.buses) buses += (buses.empty() ? "" : ", ") + b;
  const std::span<const Key<CanConfig>> keys(kCanKeys);
  o.table("can");
  o.kv("buses", config::toml_string(buses));
  config::describe_keys(o, k, keys.first(kCanKeysBeforeLegs));
  o.kv("leg_bus", ints(k.leg_bus));
  o.kv("leg_node", ints(k.leg_node));
  config::describe_keys(o, k, keys.subspan(kCanKeysBeforeLegs));
  o.table("can.drive");
  config::describe_keys<canopen::DriveScaling>(o, k.drive.scaling, kDriveKeys);
  config::describe_keys<CanDriveConfig>(o, k.drive, kDriveIdentityKeys);
  {
    const auto& w = k.drive.watches_master;
    bool same = true;
    for (const auto& x : w) same = same && x == w[0];
    std::string v = same ? config::toml_string(w[0]) : "[";
    if (!same)
      for (int i = 0; i < kLegs; ++i) v += (i ? ", " : "") + config::toml_string(w[static_cast<std::size_t>(i)]) + (i == kLegs - 1 ? "]" : "");
    o.kv("drive_watches_master", v);
  }
  if (!k.drive.dcf.empty()) o.kv("dcf", config::toml_string(k.drive.dcf));
  if (k.drive.zero_offset_given) {
    std::string z = "[";
    for (int i = 0; i < kLegs; ++i) z += (i ? ", " : "") + config::toml_number(k.drive.zero_offset[static_cast<std::size_t>(i)]);
    o.kv("zero_offset", z + "]");
  } else {
    o.comment("zero_offset: the platform's legs.hard_min = " + config::toml_number(platform.limits.hard_min));
  }
  if (k.drive.home_length_given) {
    std::string h = "[";
    for (int i = 0; i < kLegs; ++i) h += (i ? ", " : "") + config::toml_number(k.drive.home_length[static_cast<std::size_t>(i)]);
    o.kv("home_length", h + "]");
  }
  if (!k.drive.sdo.empty()) {
    o.table("can.drive.sdo");
    for (const auto& [key, value] : k.drive.sdo) o.kv(config::toml_string(key), config::toml_string(value));
  }
  return "\n" + o.take();
}

namespace {

class CanSection final : public config::BackendSection {
 public:
  explicit CanSection(CanConfig& into) : into_(into) {}
  std::string_view type() const noexcept override { return "can"; }
  void read(const config::Document& doc, const config::BackendContext& context) override {
    read_can_config(doc, context, into_);
  }
  config::FeedbackTraits feedback() const override {
    return config::FeedbackTraits{.delay_cycles = 1,
                                  .velocity_estimated = !into_.velocity_pdo,
                                  .observer_bandwidth_hz = into_.velocity_bandwidth_hz,
                                  .velocity_noise = 0.0,
                                  .position_noise = 0.0};
  }
  std::string describe(const PlatformDescription& platform) const override {
    return describe_can_config(into_, platform);
  }

 private:
  CanConfig& into_;
};

}  // namespace

std::unique_ptr<config::BackendSection> config_section(CanConfig& into) { return std::make_unique<CanSection>(into); }

}  // namespace stewart::drives
