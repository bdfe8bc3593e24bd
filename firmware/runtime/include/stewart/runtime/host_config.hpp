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

// [host.string]: the "output string" of hobby and prosumer motion hosts
// (SimTools, FlyPT Mover, SimHub): a frame the user lays out in the host and
// here alike (stewart/host/output_string.hpp), over UDP or a serial port.
// Each axis drives a pose DOF about neutral or a leg's length, linearly from
// min (raw 0) to max (raw full scale). Such hosts send no engage or park.
struct StringHostConfig {
  std::string format;                 // e.g. "<255><255><Axis1a><Axis2a><Axis3a><Axis4a><Axis5a><Axis6a><10><13>"
  std::string encoding = "binary";    // "binary" (each axis `bits` big-endian) or "decimal" (its digits)
  int bits = 16;                      // binary: 8, 16 or 24; decimal: 1..24 (the host's "bit range")
  std::string transport = "udp";      // "udp" or "serial"
  std::uint16_t port = 0;             // UDP port when "string" is not the first protocol
  std::string device;                 // serial: the port's path (e.g. /dev/ttyUSB0)
  std::uint32_t baud = 115200;        // serial: its bit rate
  // What axis K (1..6) drives: "surge", "sway", "heave", "roll", "pitch",
  // "yaw" (about neutral), "leg1".."leg6" (a length), or "none"; all DOFs or
  // all legs.
  std::vector<std::string> axes{"surge", "sway", "heave", "roll", "pitch", "yaw"};
  std::vector<double> min, max;       // per axis: the value at raw 0 and at full scale [m, rad]; loader fills defaults
  // "operator": the base is engaged and parked by a command (stewartctl, on
  // another protocol); "first-frame": the first frame of a stream (after a
  // silence of [watchdog] reference_timeout) engages it.
  std::string engage = "operator";
};

struct HostConfig {
  bool enable = false;                  // listen for a host; the reference comes from its setpoints
  // What the host speaks: "stewart" (docs/host-protocol.md: HMAC-SHA256,
  // replay window, telemetry) or "moog" (the Moog 6DOF2000E interface, which
  // has no authentication: only with a non-empty allow list and a bind
  // address other than 0.0.0.0, unless insecure_ok).
  std::string protocol = "stewart";
  // Each protocol listening, in the file's order ([host] protocol is one name
  // or a list): the first on [host] port, every other on [host.NAME] port.
  // Setpoints come from one of them at a time (the one streaming).
  std::vector<std::string> protocols{"stewart"};
  std::uint16_t stewart_port = 7410, moog_port = 0;  // resolved by the loader
  StringHostConfig string;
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
  // "smooth": interpolation_delay behind the newest setpoint (interpolated
  // between two); "low": at the newest, extrapolated with its velocity (no
  // delay; a small correction at each setpoint); "auto": "low" for a stream
  // of setpoints with velocities, "smooth" for one of poses only.
  std::string latency = "auto";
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
