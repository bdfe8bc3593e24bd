// The host interface's configuration ([host] in stewartd.toml): the UDP
// setpoint/command socket, authentication, replay window, allow-list,
// interpolation and telemetry. Plain values; read and checked by
// src/config/host_config.cpp, used by firmware/host. The wire format is
// docs/host-protocol.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace stewart::runtime {

// An IPv4 source the host link accepts: address/prefix (prefix 32 = one host).
struct HostAllow {
  std::uint32_t address = 0;  // host byte order
  int prefix = 32;            // 0..32
  bool matches(std::uint32_t a) const noexcept {
    const std::uint32_t mask = prefix == 0 ? 0u : ~std::uint32_t{0} << (32 - prefix);
    return (a & mask) == (address & mask);
  }
};

struct HostConfig {
  bool enable = false;                  // listen for a host; the reference comes from its setpoints
  // What the host speaks: "stewart" (docs/host-protocol.md: HMAC-SHA256,
  // replay window, telemetry) or "moog" (the Moog 6DOF2000E interface, which
  // has no authentication: only with a non-empty allow list and a bind
  // address other than 0.0.0.0, unless insecure_ok).
  std::string protocol = "stewart";
  bool insecure_ok = false;
  std::string bind_address = "127.0.0.1";  // IPv4 address the setpoint socket binds to
  std::uint16_t port = 7410;            // its UDP port (0: an ephemeral port, printed at start)
  // Pre-shared HMAC-SHA256 key: the file's raw bytes (>= 32). Relative to the
  // config file's directory; resolved to an absolute path by the loader.
  std::string key_file;
  // Packets must carry a valid tag. The loader's default: true unless
  // bind_address is a loopback address. Needs key_file.
  bool require_auth = false;
  std::vector<std::string> allow;       // as written in the file ("10.0.0.5", "10.0.0.0/24"); empty = any source
  std::vector<HostAllow> allow_parsed;  // the same, parsed
  std::uint32_t replay_window = 64;     // sequence numbers remembered behind the newest, in [1, 1024]
  double interpolation_delay = 0.04;    // [s] setpoints are played this far behind the newest (>= 2 host periods)
  double max_extrapolation = 0.05;      // [s] past the newest setpoint: extrapolate this long, then hold
  double max_velocity_ratio = 2.0;      // a setpoint velocity above this times [limits] velocity is rejected
  std::string telemetry_to;             // "ADDR:PORT" the status packets go to; "" = only telemetry_reply
  bool telemetry_reply = false;         // also send them to the source of the newest accepted packet
  double telemetry_rate_hz = 50.0;      // [Hz] status packets per second, in (0, 1000]

  // Resolved by the loader (memory only, never written by describe()).
  std::vector<std::uint8_t> key;        // the key file's bytes
  std::uint32_t telemetry_ip = 0;       // telemetry_to parsed (host byte order); port 0 = none
  std::uint16_t telemetry_port = 0;
};

// "a.b.c.d" -> address in host byte order; false when it is not a dotted quad.
bool parse_ipv4(const std::string& text, std::uint32_t& out) noexcept;
inline bool is_loopback_ipv4(std::uint32_t a) noexcept { return (a >> 24) == 127u; }

}  // namespace stewart::runtime
