// stewartctl: the host side of stewartd's host interface (docs/host-protocol.md).
//   stewartctl command engage|park|reset|stop|inhibit|resume
//   stewartctl stream paper|demo|FILE.csv --rate 60 [--engage] [--park-at-end]
//   stewartctl status [--follow]
//   stewartctl hostile --count 10000          (tests: packets stewartd must reject)
// Packets go to --host (default: [host] bind_address:port of --config), signed
// with --key (default: [host] key_file of --config). Telemetry is read on the
// client's own socket: bind it with --telemetry-port to the port of [host]
// telemetry_to, or let stewartd answer the sender (telemetry_reply = true).
// Exit codes: 0 done, 1 a run-time failure (no telemetry, stewartd faulted,
// timeout), 2 bad usage or configuration.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <numbers>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "stewart/common/programs.hpp"
#include "host_trajectory.hpp"
#include "moog_host.hpp"
#include "string_host.hpp"
#include "stewart/cueing/manoeuvres.hpp"
#include "stewart/host/hmac.hpp"
#include "stewart/host/packet.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/commands.hpp"
#include "stewart/runtime/faults.hpp"
#include "stewart/runtime/log_record.hpp"
#include "stewart/runtime/monotonic.hpp"
#include "stewart/trajectory/csv.hpp"
#include "stewart/trajectory/paper.hpp"
#include "stewart/trajectory/sinusoid.hpp"

using namespace stewart;
using host::Command;
using host::HostPacket;
using host::Telemetry;

namespace {

volatile int g_interrupted = 0;  // (an int is written atomically on Linux; sig_atomic_t is int there)
extern "C" void on_signal(int) { g_interrupted = 1; }
volatile int& g_interrupted_int() { return g_interrupted; }

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::string ipv4_text(std::uint32_t a) {
  return std::to_string(a >> 24) + "." + std::to_string((a >> 16) & 0xff) + "." + std::to_string((a >> 8) & 0xff) +
         "." + std::to_string(a & 0xff);
}

bool parse_endpoint(const std::string& text, std::uint32_t& ip, std::uint16_t& port) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || !runtime::parse_ipv4(text.substr(0, colon), ip)) return false;
  const std::string p = text.substr(colon + 1);
  if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos) return false;
  const long v = std::stol(p);
  if (v < 1 || v > 65535) return false;
  port = static_cast<std::uint16_t>(v);
  return true;
}

class Client {
 public:
  ~Client() {
    if (fd_ >= 0) ::close(fd_);
  }
  // Returns an error message, or "".
  std::string open(std::uint32_t ip, std::uint16_t port, std::uint16_t listen_port, const std::vector<std::uint8_t>& key) {
    if (!key.empty()) {
      mac_ = std::make_unique<host::HmacSha256>(key);
      if (!mac_->error().empty()) return "HMAC-SHA256: " + mac_->error();
    }
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) return std::string("socket: ") + std::strerror(errno);
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_addr.s_addr = htonl(INADDR_ANY);
    local.sin_port = htons(listen_port);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0)
      return "cannot bind UDP port " + std::to_string(listen_port) + " (--telemetry-port): " + std::strerror(errno);
    dst_ = sockaddr_in{};
    dst_.sin_family = AF_INET;
    dst_.sin_addr.s_addr = htonl(ip);
    dst_.sin_port = htons(port);
    std::random_device rd;
    sender_ = (static_cast<std::uint32_t>(rd()) ^ static_cast<std::uint32_t>(getpid())) | 1u;
    // Sequence numbers start at the wall-clock time in ns: a later run of
    // the same sender never reuses one (see the protocol's replay rules).
    seq_ = static_cast<std::uint64_t>(realtime_ns());
    return {};
  }
  host::Mac* mac() { return mac_.get(); }
  std::uint32_t sender() const { return sender_; }
  std::uint64_t next_sequence() { return ++seq_; }

  // Fills sender, sequence and host time (now, unless given); encodes, signs, sends.
  bool send(HostPacket p, std::vector<std::uint8_t>* copy = nullptr, std::int64_t host_time_ns = -1) {
    p.sender = sender_;
    p.sequence = next_sequence();
    p.host_time_ns = host_time_ns >= 0 ? host_time_ns : stewart::monotonic_ns();
    std::uint8_t buf[host::kMaxHostPacket];
    const std::size_t n = host::encode_host_packet(p, mac_.get(), buf);
    if (n == 0) return false;
    if (copy != nullptr) copy->assign(buf, buf + n);
    return send_raw(std::span<const std::uint8_t>(buf, n));
  }
  bool send_raw(std::span<const std::uint8_t> bytes) {
    ++sent_;
    return ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&dst_), sizeof dst_) ==
           static_cast<ssize_t>(bytes.size());
  }
  // The newest telemetry packet that arrives within timeout_ms (all queued ones are read).
  bool telemetry(Telemetry& out, int timeout_ms) {
    bool got = false;
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, got ? 0 : timeout_ms) <= 0) return got;
      std::uint8_t buf[1024];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
      if (n <= 0) return got;
      Telemetry t;
      std::array<std::uint8_t, host::kTagBytes> tag{};
      const std::span<const std::uint8_t> in(buf, static_cast<std::size_t>(n));
      if (!host::decode_telemetry(in, t, tag)) {
        ++bad_telemetry_;
        continue;
      }
      if (mac_) {
        std::array<std::uint8_t, host::kTagBytes> want{};
        if (!mac_->compute(in.first(in.size() - host::kTagBytes), want) || !host::tags_equal(want, tag)) {
          ++bad_telemetry_;
          continue;
        }
      }
      out = t;
      got = true;
    }
  }
  std::uint64_t sent() const { return sent_; }
  std::uint64_t bad_telemetry() const { return bad_telemetry_; }

 private:
  int fd_ = -1;
  sockaddr_in dst_{};
  std::unique_ptr<host::HmacSha256> mac_;
  std::uint32_t sender_ = 0;
  std::uint64_t seq_ = 0;
  std::uint64_t sent_ = 0;
  std::uint64_t bad_telemetry_ = 0;
};

const char* state_name(std::uint8_t s) { return runtime::to_string(static_cast<runtime::State>(s)); }
const char* fault_name(std::uint8_t f) { return runtime::to_string(static_cast<runtime::Fault>(f)); }

std::string rejections(const Telemetry& t) {
  std::string s = std::to_string(t.rejected[0]);
  std::string by;
  for (std::size_t i = 1; i < host::kRejectSlots; ++i)
    if (t.rejected[i] > 0)
      by += (by.empty() ? "" : ", ") + std::string(host::to_string(static_cast<host::Reject>(i))) + " " +
            std::to_string(t.rejected[i]);
  return by.empty() ? s : s + " (" + by + ")";
}

// The [safety] lines, numbered as stewartd --check-config numbers them:
// "5 inputs: 2 open, 4 not heard; outputs on: 1, 3 of 3".
std::string safety_text(const Telemetry& t) {
  auto list = [](std::uint32_t mask, int n) {
    std::string s;
    for (int i = 0; i < n && i < 32; ++i)
      if ((mask >> i) & 1u) s += (s.empty() ? "" : ", ") + std::to_string(i + 1);
    return s.empty() ? std::string("none") : s;
  };
  const int n = t.safety_inputs, m = t.safety_output_count;
  std::string s = std::to_string(n) + (n == 1 ? " input" : " inputs");
  const std::uint32_t open = t.safety_open & ~t.safety_unknown;
  s += ": open " + list(open, n) + "; not heard " + list(t.safety_unknown, n);
  if (m > 0) s += "; outputs on " + list(t.safety_outputs, m) + " of " + std::to_string(m);
  return s;
}

// The runtime's newest refusal of an operator command in words ("" when it
// refused none): why an engage or a reset did nothing.
std::string refusal_text(const Telemetry& t) {
  if (t.refusals == 0) return "";
  return runtime::describe_refusal(static_cast<runtime::OperatorCommand>(t.refused_command),
                                   static_cast<runtime::CommandRefusal>(t.refusal), t.refusal_leg, t.refusal_code);
}

void print_status(const Telemetry& t) {
  double dq = 0, eps = 0;
  for (int i = 0; i < 6; ++i) {
    dq = std::max(dq, std::abs(t.dq[static_cast<std::size_t>(i)]));
    eps = std::max(eps, std::abs(t.eps[static_cast<std::size_t>(i)]));
  }
  std::printf("t=%.3f s %s", static_cast<double>(t.time_ns) * 1e-9, state_name(t.state));
  if (t.fault != 0) {
    std::printf(" FAULT %s", fault_name(t.fault));
    if (t.fault_leg >= 0) std::printf(" leg %d", t.fault_leg + 1);
  }
  if ((t.flags & host::kTelemetryInhibited) != 0) std::printf(" INHIBITED");
  std::printf("%s\n", (t.flags & host::kTelemetryStreaming) != 0 ? " streaming" : "");
  std::printf("  pose     X %+.4f Y %+.4f Z %.4f m  alpha %+.3f beta %+.3f gamma %+.3f deg\n", t.pose[0], t.pose[1], t.pose[2],
              t.pose[3] * 180 / std::numbers::pi, t.pose[4] * 180 / std::numbers::pi, t.pose[5] * 180 / std::numbers::pi);
  std::printf("  legs     q [m]");
  for (double q : t.q) std::printf(" %.4f", q);
  std::printf("\n  forces   [N]  ");
  for (double f : t.tau) std::printf(" %.0f", f);
  std::printf("\n  errors   max|dq| %.3f mm, max|eps| %.3f mm, max|dq| while tracking %.3f mm\n", dq * 1e3, eps * 1e3,
              t.max_abs_dq_engaged * 1e3);
  std::printf("  loop     cycle %.1f us (worst %.1f us), overruns %u\n", t.cycle_us, t.worst_cycle_us, t.overruns);
  if (t.refusals > 0) std::printf("  refused  %u commands; newest: %s\n", t.refusals, refusal_text(t).c_str());
  if (t.safety_inputs > 0 || t.safety_output_count > 0)
    std::printf("  safety   %s\n", safety_text(t).c_str());
  std::printf("  packets  accepted %llu setpoints, %llu commands, %llu ignored (inhibited); rejected %s\n",
              static_cast<unsigned long long>(t.accepted_setpoints), static_cast<unsigned long long>(t.accepted_commands),
              static_cast<unsigned long long>(t.ignored_inhibited), rejections(t).c_str());
  std::fflush(stdout);
}

bool read_key(const std::string& path, std::vector<std::uint8_t>& key, std::string& why) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    why = "cannot read key file \"" + path + "\": " + std::strerror(errno);
    return false;
  }
  key.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  if (key.size() < 32) {
    why = "key file \"" + path + "\" holds " + std::to_string(key.size()) + " bytes; a key is >= 32 bytes";
    return false;
  }
  return true;
}

// Sleeps until an absolute CLOCK_MONOTONIC time.
void sleep_until(std::int64_t t) { stewart::sleep_until_monotonic_ns(t); }

HostPacket setpoint(const trajectory::PoseSample& s, bool with_velocity) {
  HostPacket p;
  p.flags = host::kFlagPose | (with_velocity ? host::kFlagVelocity : 0);
  const Vec6 x = s.pose.as_vec();
  for (int i = 0; i < 6; ++i) {
    p.pose[static_cast<std::size_t>(i)] = x(i);
    p.velocity[static_cast<std::size_t>(i)] = with_velocity ? s.rate(i) : 0.0;
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stewartctl: drive stewartd over its host interface (UDP, HMAC-SHA256; docs/host-protocol.md).\n"
               "Exit codes: 0 done, 1 run-time failure (no telemetry, a fault, a timeout), 2 bad usage or configuration."};
  app.require_subcommand(1);
  std::string config_path = stewart::default_config_file();
  std::string host_text, key_path;
  int telemetry_port = 0;
  app.add_option("--config", config_path, std::string("stewartd configuration: the platform, and defaults for --host and --key ([host])") +
                                                 stewart::default_config_help());
  app.add_option("--host", host_text, "stewartd's host socket ADDR:PORT (default: [host] bind_address:port of --config)");
  app.add_option("--key", key_path, "Pre-shared key file (default: [host] key_file of --config)");
  app.add_option("--telemetry-port", telemetry_port, "Local UDP port to receive telemetry on (the port of [host] telemetry_to); "
                                                     "0 = an ephemeral port (works with telemetry_reply = true)")
      ->check(CLI::Range(0, 65535));

  auto* cmd = app.add_subcommand("command", "Send one command");
  std::string command_name;
  int repeat = 1;
  cmd->add_option("name", command_name, "engage, park, reset, stop, inhibit (ignore setpoints, hold), resume or rescue")
      ->required()
      ->check(CLI::IsMember({"engage", "park", "reset", "stop", "inhibit", "resume", "rescue"}));
  cmd->add_option("--repeat", repeat, "Send it this many times, 10 ms apart (commands are idempotent)")->check(CLI::Range(1, 100));

  auto* rescue = app.add_subcommand("rescue",
                                    "FAULT_HOLD: lower the platform slowly to park on the loop's position hold (the same as "
                                    "`command rescue`; refused, with the reason in `status`, unless the chain is closed and every "
                                    "leg's drive and feedback can be trusted: docs/safety.md)");
  rescue->add_option("--repeat", repeat, "Send it this many times, 10 ms apart")->check(CLI::Range(1, 100));

  auto* stream = app.add_subcommand("stream", "Stream a trajectory as setpoints");
  std::string traj_name;
  double rate = 60.0, wait_timeout = 30.0, hold_end = 0.5;
  bool engage = false, park_at_end = false, no_velocity = false;
  stream->add_option("trajectory", traj_name, "paper, demo, or a CSV file t,X,Y,Z,alpha,beta,gamma (stewartd's format)")->required();
  stream->add_option("--rate", rate, "Setpoints per second")->capture_default_str()->check(CLI::Range(1.0, 2000.0));
  stream->add_flag("--engage", engage, "Send engage first, hold the start pose until stewartd is ENGAGED there (needs telemetry)");
  stream->add_flag("--park-at-end", park_at_end, "Send park at the end and wait for PARKED (needs telemetry)");
  stream->add_flag("--no-velocity", no_velocity, "Send poses only (stewartd then interpolates linearly)");
  stream->add_option("--wait-timeout", wait_timeout, "Seconds to wait for ENGAGED / PARKED")->capture_default_str()->check(CLI::PositiveNumber);
  stream->add_option("--hold-end", hold_end, "Seconds the last pose is held before parking")->capture_default_str()->check(CLI::NonNegativeNumber);

  auto* status = app.add_subcommand("status", "Print stewartd's telemetry");
  bool follow = false;
  double status_timeout = 2.0;
  status->add_flag("--follow", follow, "Keep printing (one status per second) until interrupted");
  status->add_option("--timeout", status_timeout, "Seconds to wait for a status packet")->capture_default_str()->check(CLI::PositiveNumber);

  std::string protocol = "stewart";
  app.add_option("--protocol", protocol,
                 "What to speak: stewart (stewartd's own protocol), moog (a Moog 6DOF2000E host: command, status, stream in "
                 "DOF mode, mda NAME) or string (a hobby host's output string of [host.string]: stream only, over UDP or "
                 "--device); the default port is the protocol's in --config")
      ->capture_default_str()
      ->check(CLI::IsMember({"stewart", "moog", "string"}));
  std::string device;
  stream->add_option("--device", device, "--protocol string: write the frames to this serial port (or pty) instead of UDP");
  double hold_start = 0.0;
  stream->add_option("--hold-start", hold_start, "--protocol string: seconds the first pose is sent before the trajectory")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  auto* mda = app.add_subcommand("mda", "Stream a synthetic manoeuvre as motion cues (specific force, angular rate) for "
                                        "stewartd's on-board washout at --rate, engaged first, parked after: braking, turn or "
                                        "runway (stewart: cue packets, needs telemetry; moog: MDA mode)");
  std::string manoeuvre;
  double mda_rate = 60.0;
  mda->add_option("manoeuvre", manoeuvre, "braking, turn or runway")->required()->check(CLI::IsMember({"braking", "turn", "runway"}));
  mda->add_option("--rate", mda_rate, "Frames per second")->capture_default_str()->check(CLI::Range(1.0, 2000.0));
  auto* hostile = app.add_subcommand("hostile", "Send packets stewartd must reject (tests): random, truncated, wrong version, "
                                                "bad tag, replayed, NaN/huge values, poses outside the workspace");
  std::uint64_t hostile_count = 10000;
  double hostile_rate = 5000.0;
  std::uint64_t seed = 1;
  hostile->add_option("--count", hostile_count, "Number of hostile packets")->capture_default_str()->check(CLI::PositiveNumber);
  hostile->add_option("--rate", hostile_rate, "Packets per second")->capture_default_str()->check(CLI::Range(1.0, 1e6));
  hostile->add_option("--seed", seed, "Random seed")->capture_default_str();
  std::string hostile_only;
  hostile->add_option("--only", hostile_only,
                      "Only these kinds, comma-separated (default all): random-bytes, truncated, oversized, bad-magic, wrong-version, "
                      "bad-flags, bad-command, bad-tag, no-tag, replayed, nan, infinite, huge, outside-box, outside-legs, velocity, "
                      "cue-nan, cue-range");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  const auto loaded = daemon::load_daemon_config(config_path);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::fprintf(stderr, "%s\n", e.c_str());
    std::fprintf(stderr, "stewartctl: %zu error(s) in %s\n", loaded.errors.size(), config_path.c_str());
    return 2;
  }
  const daemon::DaemonConfig& cfg = *loaded.value;
  std::uint32_t ip = 0;
  // Each protocol's own port (the first listed is on [host] port).
  std::uint16_t port = protocol == "moog" ? cfg.host.moog_port : protocol == "string" ? cfg.host.string.port : cfg.host.stewart_port;
  if (port == 0 && cfg.host.protocol == protocol) port = cfg.host.port;
  if (host_text.empty()) {
    runtime::parse_ipv4(cfg.host.bind_address, ip);
    if (ip == 0) ip = 0x7f000001;  // bound to every interface: talk to it on loopback
  } else if (!parse_endpoint(host_text, ip, port)) {
    std::fprintf(stderr, "stewartctl: --host: expected ADDR:PORT with an IPv4 address and a port in [1, 65535], got \"%s\"\n",
                 host_text.c_str());
    return 2;
  }
  if (protocol == "string") {
    if (!*stream) {
      std::fprintf(stderr, "stewartctl: --protocol string: an output string carries no commands or status, only poses: use "
                           "stream (engage with --protocol stewart command engage, or [host.string] engage = \"first-frame\")\n");
      return 2;
    }
    if (port == 0 && device.empty()) {
      std::fprintf(stderr, "stewartctl: --protocol string: no UDP port for \"string\" in %s: give --host ADDR:PORT or --device\n",
                   config_path.c_str());
      return 2;
    }
    stewartctl::StringRequest sr;
    sr.trajectory = traj_name;
    sr.device = device;
    sr.rate = rate;
    sr.hold_start = hold_start;
    sr.hold_end = hold_end;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    return stewartctl::run_string(cfg, ip, port, sr, g_interrupted_int());
  }
  if (!device.empty() || hold_start > 0.0) {
    std::fprintf(stderr, "stewartctl: --device and --hold-start are for --protocol string\n");
    return 2;
  }
  if (port == 0) {
    std::fprintf(stderr, "stewartctl: no port for protocol \"%s\" in %s (0, ephemeral, or not listed in [host] protocol): give "
                         "--host ADDR:PORT\n", protocol.c_str(), config_path.c_str());
    return 2;
  }
  if (protocol == "moog") {
    if (*hostile) {
      std::fprintf(stderr, "stewartctl: --protocol moog: hostile is for stewartd's own protocol (tests/host/moog_host_test.py "
                           "sends the Moog protocol's hostile datagrams)\n");
      return 2;
    }
    stewartctl::MoogRequest mr;
    mr.what = *cmd ? "command" : *status ? "status" : *stream ? "stream" : "mda";
    mr.name = *cmd ? command_name : *stream ? traj_name : manoeuvre;
    mr.rate = *stream ? rate : mda_rate;
    mr.engage = engage;
    mr.park_at_end = park_at_end;
    mr.follow = follow;
    mr.wait_timeout = wait_timeout;
    mr.hold_end = hold_end;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    return stewartctl::run_moog(cfg, ip, port, mr, g_interrupted_int());
  }
  std::vector<std::uint8_t> key = cfg.host.key;
  if (!key_path.empty()) {
    std::string why;
    if (!read_key(key_path, key, why)) {
      std::fprintf(stderr, "stewartctl: --key: %s\n", why.c_str());
      return 2;
    }
  }
  Client client;
  if (const std::string err = client.open(ip, port, static_cast<std::uint16_t>(telemetry_port), key); !err.empty()) {
    std::fprintf(stderr, "stewartctl: %s\n", err.c_str());
    return err.rfind("cannot bind", 0) == 0 ? 2 : 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const std::string target = ipv4_text(ip) + ":" + std::to_string(port);

  if (*rescue) command_name = "rescue";
  if (*cmd || *rescue) {
    static const std::map<std::string, Command> names = {{"engage", Command::kEngage}, {"park", Command::kPark},
                                                          {"reset", Command::kReset},   {"stop", Command::kStop},
                                                          {"inhibit", Command::kInhibit}, {"resume", Command::kResume},
                                                          {"rescue", Command::kRescue}};
    HostPacket p;
    p.command = names.at(command_name);
    for (int i = 0; i < repeat; ++i) {
      if (!client.send(p)) {
        std::fprintf(stderr, "stewartctl: cannot send to %s: %s\n", target.c_str(), std::strerror(errno));
        return 1;
      }
      if (i + 1 < repeat) usleep(10000);
    }
    std::printf("stewartctl: sent %s to %s\n", command_name.c_str(), target.c_str());
    return 0;
  }

  if (*status) {
    Telemetry t;
    do {
      if (!client.telemetry(t, static_cast<int>(status_timeout * 1000))) {
        std::fprintf(stderr, "stewartctl: no telemetry within %.1f s on UDP port %d: set [host] telemetry_to to this port "
                             "(--telemetry-port) or telemetry_reply = true\n",
                     status_timeout, telemetry_port);
        return 1;
      }
      print_status(t);
      if (follow) usleep(1000000);
    } while (follow && !g_interrupted);
    return 0;
  }

  if (*stream) {
    std::unique_ptr<trajectory::Trajectory> traj = stewartctl::load_host_trajectory(cfg, traj_name);
    if (!traj) return 2;
    const auto period = static_cast<std::int64_t>(1e9 / rate);
    Telemetry t;
    bool have_t = false;
    auto poll_telemetry = [&] {
      if (client.telemetry(t, 0)) have_t = true;
    };
    trajectory::PoseSample start = traj->sample(0.0);
    start.rate.setZero();
    std::int64_t next = stewart::monotonic_ns();
    // Each pose is stamped with its nominal instant on the send grid.
    auto send_at_rate = [&](const trajectory::PoseSample& s) {
      client.send(setpoint(s, !no_velocity), nullptr, next);
      next += period;
      sleep_until(next);
      poll_telemetry();
    };
    if (engage) {
      HostPacket p;
      p.command = Command::kEngage;
      client.send(p);
      const std::int64_t give_up = stewart::monotonic_ns() + static_cast<std::int64_t>(wait_timeout * 1e9);
      bool there = false;
      while (!there && !g_interrupted) {
        send_at_rate(start);
        if (stewart::monotonic_ns() > give_up) break;
        if (!have_t) continue;
        if (t.state == static_cast<std::uint8_t>(runtime::State::kParked) && t.fault == 0) client.send(p);  // engage again
        double off = 0.0;
        const Vec6 x = start.pose.as_vec();
        for (int i = 0; i < 6; ++i) off = std::max(off, std::abs(t.pose_ref[static_cast<std::size_t>(i)] - x(i)));
        there = t.state == static_cast<std::uint8_t>(runtime::State::kEngaged) && off < 1e-4;
      }
      if (!there) {
        std::fprintf(stderr, "stewartctl: stewartd did not reach ENGAGED at the start pose within %.0f s (%s)\n", wait_timeout,
                     have_t ? (std::string("last state ") + state_name(t.state) + (t.fault ? std::string(", fault ") + fault_name(t.fault) : "") +
                               (t.refusals > 0 ? "; " + refusal_text(t) : ""))
                                  .c_str()
                            : "no telemetry: set [host] telemetry_to to --telemetry-port, or telemetry_reply = true");
        return 1;
      }
    }
    const std::int64_t t0 = stewart::monotonic_ns();
    next = t0;
    std::uint64_t streamed = 0;
    for (std::int64_t k = 0; !g_interrupted; ++k) {
      const double tt = static_cast<double>(k) / rate;
      if (tt > traj->duration()) break;
      send_at_rate(traj->sample(tt));
      ++streamed;
    }
    trajectory::PoseSample end = traj->sample(traj->duration());
    end.rate.setZero();
    for (std::int64_t k = 0; k < static_cast<std::int64_t>(hold_end * rate) && !g_interrupted; ++k) send_at_rate(end);
    const double seconds = static_cast<double>(stewart::monotonic_ns() - t0) * 1e-9;
    // The tracking error as it stood at the end of the trajectory.
    const Telemetry tracked = t;
    int rc = 0;
    if (park_at_end) {
      HostPacket p;
      p.command = Command::kPark;
      client.send(p);
      const std::int64_t give_up = stewart::monotonic_ns() + static_cast<std::int64_t>(wait_timeout * 1e9);
      bool parked = false;
      while (!parked && stewart::monotonic_ns() < give_up && !g_interrupted) {
        if (client.telemetry(t, 100)) have_t = true;
        parked = have_t && (t.state == static_cast<std::uint8_t>(runtime::State::kParked) ||
                            t.state == static_cast<std::uint8_t>(runtime::State::kFaultHold));
      }
      if (!parked) {
        std::fprintf(stderr, "stewartctl: stewartd did not park within %.0f s\n", wait_timeout);
        rc = 1;
      }
    }
    std::printf("stewartctl: streamed %llu setpoints of %s at %g Hz in %.3f s to %s\n",
                static_cast<unsigned long long>(streamed), traj_name.c_str(), rate, seconds, target.c_str());
    if (have_t) {
      std::printf("stewartctl: stewartd %s%s%s, max|dq| while tracking %.3f mm, overruns %u; accepted %llu setpoints, "
                  "%llu commands; rejected %s\n",
                  state_name(t.state), t.fault ? ", fault " : "", t.fault ? fault_name(t.fault) : "",
                  tracked.max_abs_dq_engaged * 1e3, t.overruns, static_cast<unsigned long long>(t.accepted_setpoints),
                  static_cast<unsigned long long>(t.accepted_commands), rejections(t).c_str());
      if (t.fault != 0) rc = 1;
    }
    return rc;
  }

  if (*mda) {
    // Our protocol's cue packets (flags bit 2), through stewartd's washout.
    const cueing::Manoeuvre* m = cueing::find_manoeuvre(manoeuvre);
    if (m == nullptr) return 2;  // CLI11 checked the name
    Telemetry t;
    bool have_t = false;
    auto wait_state = [&](runtime::State want, double seconds, const HostPacket& command_p) {
      const std::int64_t give_up = stewart::monotonic_ns() + static_cast<std::int64_t>(seconds * 1e9);
      std::int64_t resend = 0;
      while (stewart::monotonic_ns() < give_up && !g_interrupted) {
        if (stewart::monotonic_ns() > resend) {  // commands are idempotent: repeated until seen
          client.send(command_p);
          resend = stewart::monotonic_ns() + 500'000'000;
        }
        if (client.telemetry(t, 50)) have_t = true;
        if (have_t && t.state == static_cast<std::uint8_t>(want)) return true;
        if (have_t && t.fault != 0) return false;
      }
      return false;
    };
    HostPacket engage_p;
    engage_p.command = Command::kEngage;
    if (!wait_state(runtime::State::kEngaged, wait_timeout, engage_p)) {
      std::fprintf(stderr, "stewartctl: stewartd did not reach ENGAGED within %.0f s (%s)\n", wait_timeout,
                   have_t ? (std::string(state_name(t.state)) + (t.refusals > 0 ? "; " + refusal_text(t) : "")).c_str()
                          : "no telemetry: set [host] telemetry_to to --telemetry-port, or telemetry_reply = true");
      return 1;
    }
    const Vec6 neutral = cfg.platform.neutral.as_vec();
    const auto period = static_cast<std::int64_t>(1e9 / mda_rate);
    std::int64_t next = stewart::monotonic_ns();
    double max_surge = 0.0, max_pitch = 0.0;
    std::uint64_t frames = 0;
    for (std::int64_t k = 0; !g_interrupted; ++k) {
      const double tt = static_cast<double>(k) / mda_rate;
      if (tt > m->duration) break;
      const cueing::CueInput in = m->input(tt);
      HostPacket p;
      p.flags = host::kFlagCue;
      for (int i = 0; i < 3; ++i) {
        p.cue[static_cast<std::size_t>(i)] = in.specific_force[i];
        p.cue[static_cast<std::size_t>(i + 3)] = in.angular_rate[i];
      }
      client.send(p, nullptr, next);
      ++frames;
      next += period;
      sleep_until(next);
      if (client.telemetry(t, 0)) {
        have_t = true;
        max_surge = std::max(max_surge, std::abs(t.pose[0] - neutral(0)));
        max_pitch = std::max(max_pitch, std::abs(t.pose[4] - neutral(4)));
      }
    }
    const Telemetry tracked = t;
    HostPacket park_p;
    park_p.command = Command::kPark;
    const bool parked = wait_state(runtime::State::kParked, wait_timeout, park_p);
    std::printf("stewartctl: streamed %llu cue packets of %s (%s) at %g Hz to %s: surge up to %.1f mm, pitch up to %.2f deg; "
                "max|dq| while tracking %.3f mm; stewartd %s%s%s\n",
                static_cast<unsigned long long>(frames), m->name, m->title, mda_rate, target.c_str(), max_surge * 1e3,
                max_pitch * 180.0 / std::numbers::pi, tracked.max_abs_dq_engaged * 1e3, state_name(t.state),
                t.fault ? ", fault " : "", t.fault ? fault_name(t.fault) : "");
    if (!parked) std::fprintf(stderr, "stewartctl: stewartd did not park within %.0f s\n", wait_timeout);
    return parked && t.fault == 0 ? 0 : 1;
  }

  if (*hostile) {
    if (key.empty()) {
      std::fprintf(stderr, "stewartctl: hostile: needs the key (--key or [host] key_file): the forged-tag cases are only "
                           "rejected when stewartd checks tags, and the bad-value cases carry valid tags\n");
      return 2;
    }
    std::mt19937_64 rng(seed);
    auto byte = [&] { return static_cast<std::uint8_t>(rng() & 0xff); };
    // A pose inside the pose box whose legs are outside the soft limits.
    const Vec6 lo = cfg.limits.pose_min, hi = cfg.limits.pose_max;
    Vec6 unreachable = hi;
    bool found = false;
    for (int k = 0; k < 20000 && !found; ++k) {
      Vec6 x;
      for (int i = 0; i < 6; ++i) x(i) = lo(i) + (hi(i) - lo(i)) * static_cast<double>(rng() % 1000) / 999.0;
      const LegVec q = leg_lengths(cfg.platform.geometry, Pose::from_vec(x));
      for (int i = 0; i < kLegs; ++i)
        if (q[i] < cfg.platform.limits.soft_min || q[i] > cfg.platform.limits.soft_max) found = true;
      if (found) unreachable = x;
    }
    HostPacket ping;  // a valid no-op: its copies are the replays
    std::vector<std::uint8_t> ping_bytes;
    client.send(ping, &ping_bytes);
    const Vec6 neutral = cfg.platform.neutral.as_vec();
    auto valid_setpoint = [&](const Vec6& x, const Vec6& v) {
      HostPacket p;
      p.flags = host::kFlagPose | host::kFlagVelocity;
      for (int i = 0; i < 6; ++i) {
        p.pose[static_cast<std::size_t>(i)] = x(i);
        p.velocity[static_cast<std::size_t>(i)] = v(i);
      }
      p.sender = client.sender();
      p.sequence = client.next_sequence();
      p.host_time_ns = stewart::monotonic_ns();
      std::vector<std::uint8_t> b(host::kMaxHostPacket);
      b.resize(host::encode_host_packet(p, client.mac(), b));
      return b;
    };
    const char* kinds[] = {"random-bytes", "truncated",  "oversized",     "bad-magic",   "wrong-version", "bad-flags",
                           "bad-command",  "bad-tag",    "no-tag",        "replayed",    "nan",           "infinite",
                           "huge",         "outside-box", "outside-legs", "velocity",     "cue-nan",     "cue-range"};
    constexpr std::size_t kKinds = sizeof kinds / sizeof kinds[0];
    std::vector<std::size_t> allowed;
    for (std::size_t pos = 0; !hostile_only.empty() && pos <= hostile_only.size();) {
      const std::size_t comma = std::min(hostile_only.find(',', pos), hostile_only.size());
      const std::string name = hostile_only.substr(pos, comma - pos);
      std::size_t k = 0;
      while (k < kKinds && name != kinds[k]) ++k;
      if (k == kKinds) {
        std::string all;
        for (const char* n : kinds) all += (all.empty() ? "" : ", ") + std::string(n);
        std::fprintf(stderr, "stewartctl: hostile --only: unknown kind '%s' (accepted: %s)\n", name.c_str(), all.c_str());
        return 2;
      }
      allowed.push_back(k);
      pos = comma + 1;
    }
    if (allowed.empty())
      for (std::size_t k = 0; k < kKinds; ++k) allowed.push_back(k);
    std::array<std::uint64_t, kKinds> sent{};
    const auto gap = static_cast<std::int64_t>(1e9 / hostile_rate);
    std::int64_t next = stewart::monotonic_ns();
    for (std::uint64_t n = 0; n < hostile_count && !g_interrupted; ++n) {
      const std::size_t kind = allowed[static_cast<std::size_t>(rng() % allowed.size())];
      std::vector<std::uint8_t> b = valid_setpoint(neutral, Vec6::Zero());
      switch (kind) {
        case 0: b.resize(rng() % 300); for (auto& x : b) x = byte(); break;
        case 1: b.resize(rng() % b.size()); break;
        case 2: b.resize(b.size() + 1 + rng() % 1500, 0); break;
        case 3: { const std::size_t i = rng() % 4; b[i] = static_cast<std::uint8_t>(b[i] ^ (1 + rng() % 255)); break; }
        case 4: b[4] = static_cast<std::uint8_t>(2 + rng() % 254); break;
        case 5: b[5] = static_cast<std::uint8_t>(b[5] | (0x04u << (rng() % 6))); break;
        case 6: b[6] = static_cast<std::uint8_t>(7 + rng() % 249); break;
        case 7: { const std::size_t i = b.size() - 1 - rng() % host::kTagBytes; b[i] = static_cast<std::uint8_t>(b[i] ^ (1 + rng() % 255)); break; }
        case 8: std::fill(b.end() - static_cast<std::ptrdiff_t>(host::kTagBytes), b.end(), std::uint8_t{0}); break;
        case 9: b = ping_bytes; break;
        case 10: { Vec6 x = neutral; x(static_cast<int>(rng() % 6)) = std::nan(""); b = valid_setpoint(x, Vec6::Zero()); break; }
        case 11: { Vec6 v = Vec6::Zero(); v(static_cast<int>(rng() % 6)) = -std::numeric_limits<double>::infinity(); b = valid_setpoint(neutral, v); break; }
        case 12: { Vec6 x = neutral; x(static_cast<int>(rng() % 6)) = (rng() % 2 ? 1 : -1) * 1e300; b = valid_setpoint(x, Vec6::Zero()); break; }
        case 13: { Vec6 x = neutral; const int i = static_cast<int>(rng() % 6); x(i) = (rng() % 2) ? hi(i) + 0.01 : lo(i) - 0.01; b = valid_setpoint(x, Vec6::Zero()); break; }
        case 14: b = valid_setpoint(unreachable, Vec6::Zero()); break;
        case 15: { Vec6 v = Vec6::Zero(); const int i = static_cast<int>(rng() % 6); v(i) = 10.0 * cfg.limits.velocity(i) * cfg.host.max_velocity_ratio; b = valid_setpoint(neutral, v); break; }
        case 16:
        case 17: {  // a motion cue: NaN, or beyond its range
          HostPacket p;
          p.flags = host::kFlagCue;
          p.cue = {0.0, 0.0, 9.81, 0.0, 0.0, 0.0};
          const auto i = static_cast<std::size_t>(rng() % 6);
          p.cue[i] = kind == 16 ? std::nan("") : (i < 3 ? 2.0 * host::kMaxCueForce : 2.0 * host::kMaxCueRate);
          p.sender = client.sender();
          p.sequence = client.next_sequence();
          p.host_time_ns = stewart::monotonic_ns();
          b.assign(host::kMaxHostPacket, 0);
          b.resize(host::encode_host_packet(p, client.mac(), b));
          break;
        }
      }
      ++sent[kind];
      client.send_raw(b);
      next += gap;
      sleep_until(next);
    }
    std::uint64_t total = 0;
    std::string by;
    for (std::size_t k = 0; k < kKinds; ++k) {
      total += sent[k];
      by += (by.empty() ? "" : ", ") + std::string(kinds[k]) + " " + std::to_string(sent[k]);
    }
    std::printf("stewartctl: sent %llu hostile packets to %s (%s), after 1 valid no-op%s\n", static_cast<unsigned long long>(total),
                target.c_str(), by.c_str(), found ? "" : "; no unreachable pose found inside the box: outside-legs sent the box corner");
    return 0;
  }
  return 2;
}
