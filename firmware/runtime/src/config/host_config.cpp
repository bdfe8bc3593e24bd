// [host]: the host interface's table (see stewart/runtime/host_config.hpp).
// The key file is read here, at configuration time, so a missing, unreadable
// or too short key is a configuration error (exit 2, nothing enabled); the
// key then lives only in memory.
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "stewart/config/reader.hpp"
#include "stewart/config/section.hpp"
#include "stewart/config/toml_writer.hpp"
#include "stewart/runtime/config_sections.hpp"
#include "stewart/runtime/output_format.hpp"

namespace stewart::runtime {

namespace {

using config::format_number;
using config::Range;
using config::Table;

constexpr std::size_t kMinKeyBytes = 32;  // HMAC-SHA256: at least the hash size (RFC 2104)
constexpr std::size_t kMaxKeyBytes = 4096;
constexpr std::int64_t kMaxReplayWindow = 1024;
constexpr std::size_t kMaxAllow = 32;  // the receive path's fixed table

std::string quote(const std::string& s) { return "\"" + s + "\""; }

using config::Key;

// [host], each key once, in the order of the file: the link, then (read
// apart, between the two lists) key_file (a path resolved against the file's
// folder), require_auth (its default follows bind_address) and allow (a list
// of addresses), then the stream and telemetry keys. Addresses are parsed
// and the keys checked against each other after reading.
const Key<HostConfig> kLink[] = {
    {"enable", &HostConfig::enable, {}, 0, 0, "", "listen for a host"},
    {"insecure_ok", &HostConfig::insecure_ok, {}, 0, 0, "", "protocol = \"moog\" without an allow list or on 0.0.0.0"},
    {"bind_address", &HostConfig::bind_address, {}, 0, 0, "", "IPv4 address a.b.c.d"},
    {"port", &HostConfig::port, {}, 0, 65535, "", "UDP port; 0 = an ephemeral one"},
};
const Key<HostConfig> kStream[] = {
    {"replay_window", &HostConfig::replay_window, {}, 1, kMaxReplayWindow, "", "sequence numbers remembered"},
    {"interpolation_delay", &HostConfig::interpolation_delay, Range::closed(0.0, 1.0), 0, 0, "[s]", "setpoints played this far behind"},
    {"max_extrapolation", &HostConfig::max_extrapolation, Range::closed(0.0, 1.0), 0, 0, "[s]", "then hold"},
    {"max_velocity_ratio", &HostConfig::max_velocity_ratio, Range::at_least(1.0), 0, 0, "", "x [limits] velocity"},
    {"telemetry_to", &HostConfig::telemetry_to, {}, 0, 0, "", "\"ADDR:PORT\"; \"\" = none"},
    {"telemetry_reply", &HostConfig::telemetry_reply, {}, 0, 0, "", "also to the newest packet's source"},
    {"telemetry_rate_hz", &HostConfig::telemetry_rate_hz, Range::left_open(0.0, 1000.0), 0, 0, "[Hz]", "<= loop.rate_hz"},
};

// [host.string]: the strings are read apart (each has its accepted values).
const Key<StringHostConfig> kString[] = {
    {"port", &StringHostConfig::port, {}, 0, 65535, "", "UDP port when \"string\" is not the first protocol"},
    {"baud", &StringHostConfig::baud, {}, 50, 4000000, "", "serial bit rate"},
};
constexpr std::string_view kAxisNames[] = {"surge", "sway", "heave", "roll", "pitch", "yaw", "leg1", "leg2",
                                           "leg3", "leg4", "leg5", "leg6", "none"};

// Index 0..5 of a DOF or leg name, -1 for "none".
int axis_target(const std::string& name) {
  for (int i = 0; i < 12; ++i)
    if (name == kAxisNames[i]) return i % 6;
  return -1;
}
bool is_leg_axis(const std::string& name) { return name.rfind("leg", 0) == 0; }

void read_string_host(const Table& host, const RuntimeConfig& c, StringHostConfig& s, bool listed, bool first) {
  const Table t = host.optional_table("string");
  if (!t.present()) {
    if (listed) host.error("protocol", "\"string\" needs a [host.string] table with at least its format");
    return;
  }
  config::read_keys<StringHostConfig>(t, s, kString);
  s.bits = static_cast<int>(t.optional_int("bits", s.bits, 1, 64));
  const auto format = t.required_string("format");
  if (format) s.format = *format;
  s.encoding = t.optional_string("encoding", s.encoding, {"binary", "decimal"});
  s.transport = t.optional_string("transport", s.transport, {"udp", "serial"});
  s.device = t.optional_string("device", s.device);
  s.engage = t.optional_string("engage", s.engage, {"operator", "first-frame"});
  if (const auto axes = t.optional_string_or_array("axes", 6, kAxisNames)) s.axes = *axes;
  const bool binary = s.encoding != "decimal";
  const bool bits_ok = binary ? (s.bits == 8 || s.bits == 16 || s.bits == 24) : (s.bits >= 1 && s.bits <= 24);
  if (!bits_ok)
    t.error("bits", std::string(binary ? "accepted 8, 16 or 24 (whole bytes) with encoding = \"binary\"" : "accepted 1 .. 24 with encoding = \"decimal\"") +
                        ", got " + std::to_string(s.bits));
  if (format && bits_ok) {
    OutputFormat f;
    std::string why;
    if (!parse_output_format(s.format, s.encoding == "decimal" ? OutputFormat::Encoding::kDecimal : OutputFormat::Encoding::kBinary,
                             s.bits, f, why))
      t.error("format", why);
  }
  // All DOFs or all legs; each target once.
  bool legs = false, dofs = false;
  unsigned seen = 0;
  for (std::size_t k = 0; k < s.axes.size(); ++k) {
    const int target = axis_target(s.axes[k]);
    if (target < 0) continue;
    (is_leg_axis(s.axes[k]) ? legs : dofs) = true;
    if ((seen & (1u << target)) != 0)
      t.error("axes", "\"" + s.axes[k] + "\" is driven by two axes (axis " + std::to_string(k + 1) + " and an earlier one)");
    seen |= 1u << target;
  }
  if (legs && dofs) t.error("axes", "mixes pose DOFs and leg lengths: the axes drive either DOFs (surge .. yaw) or legs (leg1 .. leg6)");
  if (legs && seen != 0x3f) t.error("axes", "leg lengths need all six legs (leg1 .. leg6), each on one axis");
  // The defaults: a DOF spans the pose box symmetrically about neutral (mid
  // scale is neutral, as the hosts centre their output); a leg its soft limits.
  s.min.assign(6, 0.0);
  s.max.assign(6, 0.0);
  for (std::size_t k = 0; k < 6; ++k) {
    const int target = axis_target(s.axes[k]);
    if (target < 0) continue;
    const auto i = static_cast<Eigen::Index>(target);
    if (is_leg_axis(s.axes[k])) {
      s.min[k] = c.platform.limits.soft_min;
      s.max[k] = c.platform.limits.soft_max;
    } else {
      const double n = c.platform.neutral.as_vec()[i];
      const double half = std::min(c.limits.pose_max[i] - n, n - c.limits.pose_min[i]);
      s.min[k] = -half;
      s.max[k] = half;
    }
  }
  if (const auto v = t.optional_scalar_or_array("min", 6)) s.min = *v;
  if (const auto v = t.optional_scalar_or_array("max", 6)) s.max = *v;
  for (std::size_t k = 0; k < 6; ++k)
    if (axis_target(s.axes[k]) >= 0 && !(s.max[k] != s.min[k]))
      t.error("max", "axis " + std::to_string(k + 1) + ": max must differ from min (both " + format_number(s.min[k]) + ")");
  if (s.transport == "serial") {
    if (s.device.empty()) t.error("transport", "\"serial\" needs device, the serial port's path (e.g. \"/dev/ttyUSB0\")");
    if (t.has("port")) t.error("port", "transport = \"serial\" listens on device, not on a UDP port");
  } else {
    if (t.has("device")) t.error("device", "transport = \"udp\" has no device (a serial port's is transport = \"serial\")");
    if (first && t.has("port"))
      t.error("port", "\"string\" is the first protocol listed: it listens on [host] port; give port only to the others");
    if (!first && listed && !t.has("port"))
      t.error("protocol", "\"string\" is not the first protocol listed: give it a UDP port of its own, [host.string] port");
  }
}

// [host.moog] / [host.stewart] port: the port of a protocol that is not the first listed.
std::uint16_t read_other_port(const Table& host, const std::string& name, bool listed, bool first, std::uint16_t first_port) {
  const Table t = host.optional_table(name);
  if (first || !listed) {
    if (t.present() && t.has("port"))
      t.error("port", first ? "\"" + name + "\" is the first protocol listed: it listens on [host] port"
                            : "\"" + name + "\" is not in [host] protocol");
    else if (t.present())
      t.accept({"port"});
    return first ? first_port : 0;
  }
  if (!t.present() || !t.has("port")) {
    host.error("protocol", "\"" + name + "\" is not the first protocol listed: give it a UDP port of its own, [host." + name +
                               "] port");
    return 0;
  }
  return static_cast<std::uint16_t>(t.optional_int("port", 0, 1, 65535));
}

// "ADDR:PORT" with a dotted-quad address and a port in [1, 65535].
bool parse_endpoint(const std::string& text, std::uint32_t& ip, std::uint16_t& port) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) return false;
  if (!parse_ipv4(text.substr(0, colon), ip)) return false;
  const std::string p = text.substr(colon + 1);
  if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos) return false;
  const long v = std::stol(p);
  if (v < 1 || v > 65535) return false;
  port = static_cast<std::uint16_t>(v);
  return true;
}

bool parse_allow(const std::string& text, HostAllow& out) {
  const auto slash = text.find('/');
  std::uint32_t a = 0;
  if (!parse_ipv4(text.substr(0, slash), a)) return false;
  int prefix = 32;
  if (slash != std::string::npos) {
    const std::string p = text.substr(slash + 1);
    if (p.empty() || p.size() > 2 || p.find_first_not_of("0123456789") != std::string::npos) return false;
    prefix = std::stoi(p);
    if (prefix > 32) return false;
  }
  out.address = a;
  out.prefix = prefix;
  return true;
}

// Reads the key; an empty string on success, else why not.
std::string read_key(const std::string& path, std::vector<std::uint8_t>& key) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "cannot read key file \"" + path + "\": " + std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return "key file \"" + path + "\" is not a regular file";
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%03o", static_cast<unsigned>(st.st_mode & 0777));
    return "key file \"" + path + "\" is readable by group or others (mode " + mode + "); chmod 600 it";
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) return "cannot read key file \"" + path + "\": " + std::strerror(errno);
  std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) return "cannot read key file \"" + path + "\": read error";
  if (bytes.size() < kMinKeyBytes || bytes.size() > kMaxKeyBytes) {
    return "key file \"" + path + "\" holds " + std::to_string(bytes.size()) + " bytes; a key must be " +
           std::to_string(kMinKeyBytes) + ".." + std::to_string(kMaxKeyBytes) +
           " bytes (make one with: head -c 32 /dev/urandom > FILE; chmod 600 FILE)";
  }
  key.assign(bytes.begin(), bytes.end());
  std::fill(bytes.begin(), bytes.end(), '\0');
  return {};
}

}  // namespace

bool parse_ipv4(const std::string& text, std::uint32_t& out) noexcept {
  std::uint32_t a = 0;
  int parts = 0;
  std::size_t i = 0;
  while (parts < 4) {
    if (i >= text.size() || text[i] < '0' || text[i] > '9') return false;
    std::uint32_t v = 0;
    std::size_t digits = 0;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
      v = v * 10 + static_cast<std::uint32_t>(text[i] - '0');
      ++i;
      if (++digits > 3) return false;
    }
    if (v > 255) return false;
    a = (a << 8) | v;
    ++parts;
    if (parts < 4) {
      if (i >= text.size() || text[i] != '.') return false;
      ++i;
    }
  }
  if (i != text.size()) return false;
  out = a;
  return true;
}

void read_host_config(const config::Document& doc, RuntimeConfig& c) {
  HostConfig& h = c.host;
  const Table t = doc.root().optional_table("host");
  const std::size_t errors_before = doc.errors().size();
  config::read_keys<HostConfig>(t, h, kLink);
  static constexpr std::string_view kProtocols[] = {"stewart", "moog", "string"};
  if (const auto list = t.optional_string_list("protocol", 3, kProtocols)) h.protocols = *list;
  h.protocol = h.protocols.front();
  auto listed = [&](const char* p) { return std::find(h.protocols.begin(), h.protocols.end(), p) != h.protocols.end(); };
  h.stewart_port = read_other_port(t, "stewart", listed("stewart"), h.protocol == "stewart", h.port);
  h.moog_port = read_other_port(t, "moog", listed("moog"), h.protocol == "moog", h.port);
  read_string_host(t, c, h.string, listed("string"), h.protocol == "string");
  if (h.protocol == "string") h.string.port = h.port;
  std::uint32_t bind_ip = 0;
  const bool bind_ok = parse_ipv4(h.bind_address, bind_ip);
  if (!bind_ok) {
    t.error("bind_address", "must be an IPv4 address a.b.c.d (e.g. \"127.0.0.1\", \"0.0.0.0\" for every interface), got " +
                                quote(h.bind_address));
  }

  h.key_file = t.optional_string("key_file", h.key_file);
  h.key.clear();
  if (!h.key_file.empty()) {
    std::filesystem::path p(h.key_file);
    const std::string base = std::filesystem::path(doc.source()).parent_path().string();
    if (p.is_relative() && !base.empty()) p = std::filesystem::path(base) / p;
    if (p.is_relative()) p = std::filesystem::absolute(p);
    h.key_file = p.lexically_normal().string();
    if (const std::string why = read_key(h.key_file, h.key); !why.empty()) t.error("key_file", why);
  }

  const bool loopback = bind_ok && is_loopback_ipv4(bind_ip);
  // Only the stewart protocol carries tags; moog and string over UDP carry
  // none, and need an allow list and an interface unless insecure_ok.
  const bool native = listed("stewart");
  const bool moog = listed("moog");
  const bool open_udp = moog || (listed("string") && h.string.transport == "udp");
  h.require_auth = t.optional_bool("require_auth", !loopback && native);

  h.allow.clear();
  h.allow_parsed.clear();
  if (t.has("allow")) {
    // The shared reader has no string-array getter: a comma-separated string.
    const std::string list = t.optional_string("allow", "");
    std::size_t pos = 0;
    while (pos <= list.size() && !list.empty()) {
      const auto comma = list.find(',', pos);
      std::string item = list.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      item.erase(0, item.find_first_not_of(' '));
      item.erase(item.find_last_not_of(' ') + 1);
      HostAllow a;
      if (!parse_allow(item, a)) {
        t.error("allow", "each entry must be an IPv4 address or address/prefix (e.g. \"10.0.0.5, 10.1.0.0/16\"), got " +
                             quote(item));
      } else {
        h.allow.push_back(item);
        h.allow_parsed.push_back(a);
      }
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    if (h.allow_parsed.size() > kMaxAllow) {
      t.error("allow", "at most " + std::to_string(kMaxAllow) + " entries (use address/prefix ranges), got " +
                           std::to_string(h.allow_parsed.size()));
    }
  } else {
    t.accept({"allow"});
  }

  config::read_keys<HostConfig>(t, h, kStream);
  h.latency = t.optional_string("latency", h.latency, {"auto", "smooth", "low"});
  h.telemetry_ip = 0;
  h.telemetry_port = 0;
  if (!h.telemetry_to.empty() && !parse_endpoint(h.telemetry_to, h.telemetry_ip, h.telemetry_port)) {
    t.error("telemetry_to", "must be \"ADDR:PORT\" with an IPv4 address and a port in [1, 65535] (or \"\" for none), got " +
                                quote(h.telemetry_to));
  }

  if (doc.errors().size() != errors_before) return;
  // Cross-checks, once every value above was read cleanly.
  // Only an enabled link needs its key: describe() writes require_auth out
  // for a disabled one too, and that must load back.
  if (open_udp && h.enable) {
    // The Moog interface and the output strings have no authentication:
    // anyone who can reach the port can move the platform.
    const std::string which = moog ? "\"moog\"" : "\"string\" over UDP";
    if (h.require_auth && !native)
      t.error("require_auth", "protocol = " + which + " has no authentication (its datagrams carry no tag); remove require_auth, "
                              "and restrict who may send with allow");
    if (!h.insecure_ok && h.allow_parsed.empty())
      t.error("protocol", which + " has no authentication: give [host] allow (the host's address, e.g. \"10.0.0.5\"), or "
                          "insecure_ok = true to accept any source (anyone on the network can then move the platform)");
    if (!h.insecure_ok && bind_ok && bind_ip == 0)
      t.error("bind_address", "\"0.0.0.0\" with protocol = " + which + " (no authentication) listens on every interface: bind "
                              "the interface the host is on, or insecure_ok = true");
  }
  if (listed("string") && h.enable && h.string.engage == "operator" && h.protocols.size() == 1)
    t.error("protocol", "\"string\" alone with [host.string] engage = \"operator\": an output string carries no engage, so "
                        "nothing could engage the base; list a protocol the operator engages with too (protocol = [\"string\", "
                        "\"stewart\"], stewartctl command engage), or engage = \"first-frame\"");
  {
    // Distinct UDP ports (0, an ephemeral one, may repeat).
    std::vector<std::pair<std::string, std::uint16_t>> ports;
    if (native) ports.emplace_back("stewart", h.stewart_port);
    if (moog) ports.emplace_back("moog", h.moog_port);
    if (listed("string") && h.string.transport == "udp") ports.emplace_back("string", h.string.port);
    for (std::size_t i = 0; i < ports.size(); ++i)
      for (std::size_t j = i + 1; j < ports.size(); ++j)
        if (ports[i].second != 0 && ports[i].second == ports[j].second)
          t.error("protocol", "\"" + ports[i].first + "\" and \"" + ports[j].first + "\" both listen on UDP port " +
                                  std::to_string(ports[i].second) + ": each protocol needs a port of its own");
  }
  if (h.require_auth && h.key_file.empty() && h.enable) {
    const bool explicit_auth = t.has("require_auth");
    const std::string why = explicit_auth ? "require_auth = true"
                                          : "authentication is required by default when bind_address " +
                                                quote(h.bind_address) + " is not a loopback address";
    t.error(explicit_auth ? "require_auth" : "key_file",
            why + ": set key_file to a file holding a pre-shared key of >= 32 bytes");
  }
  if (h.telemetry_rate_hz > c.loop.rate_hz) {
    t.error("telemetry_rate_hz", "must be <= loop.rate_hz = " + format_number(c.loop.rate_hz) + ", got " +
                                     format_number(h.telemetry_rate_hz));
  }
}

std::string describe_host_config(const RuntimeConfig& c) {
  const HostConfig& h = c.host;
  std::string allow;
  for (const auto& a : h.allow) allow += (allow.empty() ? "" : ", ") + a;
  config::TomlWriter o;
  o.table("host");
  config::describe_keys<HostConfig>(o, h, kLink);
  if (h.protocols.size() == 1) {
    o.kv("protocol", config::toml_string(h.protocol));
  } else {
    std::string list;
    for (const auto& p : h.protocols) list += (list.empty() ? "" : ", ") + config::toml_string(p);
    o.kv("protocol", "[" + list + "]");
  }
  o.kv("key_file", config::toml_string(h.key_file));
  o.kv("require_auth", config::toml_bool(h.require_auth));
  o.kv("allow", config::toml_string(allow));
  config::describe_keys<HostConfig>(o, h, kStream);
  o.kv("latency", config::toml_string(h.latency));
  auto listed = [&](const char* p) { return std::find(h.protocols.begin(), h.protocols.end(), p) != h.protocols.end(); };
  for (const char* p : {"stewart", "moog"}) {
    if (!listed(p) || h.protocol == p) continue;
    o.table(std::string("host.") + p);
    o.kv("port", std::to_string(std::string(p) == "moog" ? h.moog_port : h.stewart_port));
  }
  if (listed("string")) {
    const StringHostConfig& s = h.string;
    o.table("host.string");
    o.kv("format", config::toml_string(s.format));
    o.kv("encoding", config::toml_string(s.encoding));
    o.kv("bits", std::to_string(s.bits));
    o.kv("transport", config::toml_string(s.transport));
    if (s.transport == "serial") o.kv("device", config::toml_string(s.device));
    o.kv("engage", config::toml_string(s.engage));
    std::string axes;
    for (const auto& a : s.axes) axes += (axes.empty() ? "" : ", ") + config::toml_string(a);
    o.kv("axes", "[" + axes + "]");
    auto numbers = [](const std::vector<double>& v) {
      std::string out;
      for (double x : v) out += (out.empty() ? "" : ", ") + config::toml_number(x);
      return "[" + out + "]";
    };
    o.kv("min", numbers(s.min));
    o.kv("max", numbers(s.max));
    StringHostConfig shown = s;
    if (h.protocol == "string" || s.transport == "serial") shown.port = 0;
    for (const Key<StringHostConfig>& k : kString) {
      const std::string name = k.name;
      if (name == "port" && (h.protocol == "string" || s.transport == "serial")) continue;
      if (name == "baud" && s.transport != "serial") continue;
      config::describe_keys<StringHostConfig>(o, shown, std::span<const Key<StringHostConfig>>(&k, 1));
    }
  }
  return "\n" + o.take();
}

std::vector<config::KeyDoc> documented_host_keys() {
  std::vector<config::KeyDoc> out;
  config::add_docs<HostConfig>(out, "host", kLink);
  config::add_docs<HostConfig>(out, "host", kStream);
  config::add_docs<StringHostConfig>(out, "host.string", kString);
  return out;
}

}  // namespace stewart::runtime
