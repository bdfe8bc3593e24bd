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
  h.protocol = t.optional_string("protocol", h.protocol, {"stewart", "moog"});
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
  const bool moog = h.protocol == "moog";
  h.require_auth = t.optional_bool("require_auth", !loopback && !moog);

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
  if (moog && h.enable) {
    // The Moog interface has no authentication: anyone who can reach the
    // port can move the platform.
    if (h.require_auth)
      t.error("require_auth", "protocol = \"moog\" has no authentication (its datagrams carry no tag); remove require_auth, "
                              "and restrict who may send with allow");
    if (!h.insecure_ok && h.allow_parsed.empty())
      t.error("protocol", "\"moog\" has no authentication: give [host] allow (the host's address, e.g. \"10.0.0.5\"), or "
                          "insecure_ok = true to accept any source (anyone on the network can then move the platform)");
    if (!h.insecure_ok && bind_ok && bind_ip == 0)
      t.error("bind_address", "\"0.0.0.0\" with protocol = \"moog\" (no authentication) listens on every interface: bind "
                              "the interface the host is on, or insecure_ok = true");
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
  o.kv("protocol", config::toml_string(h.protocol));
  o.kv("key_file", config::toml_string(h.key_file));
  o.kv("require_auth", config::toml_bool(h.require_auth));
  o.kv("allow", config::toml_string(allow));
  config::describe_keys<HostConfig>(o, h, kStream);
  return "\n" + o.take();
}

std::vector<config::KeyDoc> documented_host_keys() {
  std::vector<config::KeyDoc> out;
  config::add_docs<HostConfig>(out, "host", kLink);
  config::add_docs<HostConfig>(out, "host", kStream);
  return out;
}

}  // namespace stewart::runtime
