// A stop in the middle of a flood is never lost and never waits behind it:
// 10 000 valid setpoints sent as fast as the receiver takes them, one stop
// in their middle, into each protocol's real port (UDP for stewart, moog and
// string; string over a serial port, a pseudo-terminal), read by a
// HostInterface that feeds a real Runtime on the simulated plant, ENGAGED.
// Every time (kTrials per protocol), the stop is taken by the second cycle at
// the latest that starts after the receive path accepted it.
//
// The string protocol has no commands: its operator stops over the stewart
// port. Also while a string host floods faster than the receiver parses
// (UDP datagrams sent 64 a call, the kernel dropping what it has no room
// for; the pty written 1 KiB at a time): the flood goes on until the stop
// was read, for at most kUntilReadNs, so a receiver that served only the
// flooded port while it had data would read the stop only once it stopped.
//
// The loop steps every kPeriodNs of wall time (its own time is simulated,
// 1 ms a cycle): the 256-slot setpoint ring then overflows between two
// cycles at any receive rate above 256 per kPeriodNs, the condition under
// which a stop that travelled in the ring was dropped with the setpoints.
// Wall-clock waits: a burst lasts as long as the receiver takes to read it
// (well under a second); the test waits at most kGraceCycles cycles after the
// flood for a stop that never comes (a lost one), and 5 s for the engage.
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/uio.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "runtime/fixture.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/host/hmac.hpp"
#include "stewart/host/host_interface.hpp"
#include "stewart/host/moog.hpp"
#include "stewart/runtime/monotonic.hpp"

namespace stewart::host {
namespace {

namespace fs = std::filesystem;

constexpr int kSetpoints = 10000;
constexpr int kStopAt = 5000;  // the stop goes out before setpoint kStopAt
constexpr int kTrials = 5;
constexpr std::int64_t kPeriodNs = 20'000'000;
constexpr int kGraceCycles = 100;
constexpr std::int64_t kUntilReadNs = 3'000'000'000;
constexpr int kChunk = 64;  // frames a write or a sendmmsg
const std::string kSimTools = "<255><255><Axis1a><Axis2a><Axis3a><Axis4a><Axis5a><Axis6a><10><13>";

enum class Kind { kStewart, kMoog, kStringUdp, kStringSerial };
// kBurst: kSetpoints as fast as the receiver takes them, none lost on the
// way. kUntilRead: faster than it parses them, until the stop was read.
enum class Mode { kBurst, kUntilRead };
const char* name(Kind k) {
  return k == Kind::kStewart ? "stewart" : k == Kind::kMoog ? "moog" : k == Kind::kStringUdp ? "string udp" : "string serial";
}

fs::path key_file() {
  static const fs::path p = [] {
    const fs::path dir = fs::temp_directory_path() / ("stewart-flood-test-" + std::to_string(getpid()));
    fs::create_directories(dir);
    const fs::path f = dir / "host.key";
    std::ofstream(f, std::ios::binary) << std::string(32, '\x5a');
    chmod(f.c_str(), 0600);
    return f;
  }();
  return p;
}

daemon::DaemonConfig config(Kind k, const std::string& device) {
  std::string text = std::string("platform_file = \"") + STEWART_CONFIG_DIR + "/platforms/reference.toml\"\n[host]\nenable = true\n" +
                     "port = 0\nallow = \"127.0.0.1\"\n";
  if (k != Kind::kMoog) text += "key_file = \"" + key_file().string() + "\"\nrequire_auth = true\n";
  if (k == Kind::kMoog) text += "protocol = \"moog\"\n";
  if (k == Kind::kStringUdp) text += "protocol = [\"stewart\", \"string\"]\n[host.string]\nport = 0\nformat = \"" + kSimTools + "\"\n";
  if (k == Kind::kStringSerial)
    text += "protocol = [\"stewart\", \"string\"]\n[host.string]\ntransport = \"serial\"\ndevice = \"" + device + "\"\nformat = \"" +
            kSimTools + "\"\n";
  auto r = daemon::parse_daemon_config(text, "flood.toml", STEWART_CONFIG_DIR);
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors.front());
  return r.ok() ? *r.value : daemon::DaemonConfig{};
}

// A UDP socket of a host on loopback, sending to `port`.
class Udp {
 public:
  explicit Udp(std::uint16_t port) : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {
    to_.sin_family = AF_INET;
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to_.sin_port = htons(port);
  }
  ~Udp() { ::close(fd_); }
  bool send(const std::vector<std::uint8_t>& b) const {
    return ::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_) ==
           static_cast<ssize_t>(b.size());
  }
  // One datagram each, in one call (what the kernel has no room for, it drops).
  bool send_many(const std::vector<std::vector<std::uint8_t>>& bs) {
    std::vector<mmsghdr> m(bs.size());
    std::vector<iovec> io(bs.size());
    for (std::size_t i = 0; i < bs.size(); ++i) {
      io[i] = iovec{const_cast<std::uint8_t*>(bs[i].data()), bs[i].size()};
      m[i].msg_hdr.msg_name = &to_;
      m[i].msg_hdr.msg_namelen = sizeof to_;
      m[i].msg_hdr.msg_iov = &io[i];
      m[i].msg_hdr.msg_iovlen = 1;
    }
    return ::sendmmsg(fd_, m.data(), static_cast<unsigned>(m.size()), 0) == static_cast<int>(m.size());
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

// A host of our protocol: its own sender id and sequence numbers.
struct StewartHost {
  explicit StewartHost(std::uint32_t sender) : id(sender) {}
  HmacSha256 mac{std::vector<std::uint8_t>(32, 0x5a)};
  std::uint32_t id;
  std::uint64_t seq = 1;
  std::int64_t time = 1'000'000'000;
  std::vector<std::uint8_t> packet(Command c, const std::array<double, 6>* pose) {
    HostPacket p;
    p.flags = pose != nullptr ? (kFlagPose | kFlagVelocity) : 0;
    p.command = c;
    p.sender = id;
    p.sequence = ++seq;
    time += 1'000'000;
    p.host_time_ns = time;
    if (pose != nullptr) p.pose = *pose;
    std::vector<std::uint8_t> b(kMaxHostPacket);
    b.resize(encode_host_packet(p, &mac, b));
    return b;
  }
};

std::vector<std::uint8_t> moog_frame(std::uint32_t mcw, double heave) {
  moog::CommandFrame f;
  f.mcw = mcw;
  f.word[2] = static_cast<float>(heave);
  std::array<std::uint8_t, moog::kCommandBytes> b{};
  moog::encode_command(f, b);
  return {b.begin(), b.end()};
}

// A SimTools frame about mid scale (neutral), heave moving by some LSBs.
std::vector<std::uint8_t> string_frame(int k) {
  std::vector<std::uint8_t> b = {255, 255};
  for (int axis = 0; axis < 6; ++axis) {
    const auto v = static_cast<std::uint32_t>(32768 + (axis == 2 ? (k % 64) : 0));
    b.push_back(static_cast<std::uint8_t>(v >> 8));
    b.push_back(static_cast<std::uint8_t>(v & 0xff));
  }
  b.push_back(10);
  b.push_back(13);
  return b;
}

// The kernel's queue of the UDP socket bound to 127.0.0.1:port (bytes) and
// the datagrams it dropped for a full buffer, from /proc/net/udp.
struct KernelQueue {
  long queued = -1;
  long drops = -1;
};
KernelQueue kernel_queue(std::uint16_t port) {
  std::ifstream f("/proc/net/udp");
  std::string line;
  std::getline(f, line);  // the header
  char want[16];
  std::snprintf(want, sizeof want, "0100007F:%04X", port);
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::string sl, local, remote, st, queues, timer, retr, uid, timeout, inode, ref, pointer;
    long drops = 0;
    in >> sl >> local >> remote >> st >> queues >> timer >> retr >> uid >> timeout >> inode >> ref >> pointer >> drops;
    if (local != want) continue;
    return {std::strtol(queues.substr(queues.find(':') + 1).c_str(), nullptr, 16), drops};
  }
  return {};
}

long receive_buffer_bytes() {
  std::ifstream f("/proc/sys/net/core/rmem_default");
  long v = 212992;
  f >> v;
  return v;
}

struct Result {
  int arrived_at = -1;  // the first cycle to start after the receive path had accepted the stop
  int sent_at = -1;     // the first cycle to start after it was in the socket (or the pty)
  int taken_at = -1;    // the cycle that latched the operator stop
  int cycles = 0;
  int sent_when_accepted = -1;  // flood setpoints sent by the time the receive path had accepted the stop (-1: after the flood)
  int sent = 0;                 // flood setpoints sent in all
  std::uint64_t queue_full = 0;
  long kernel_drops = 0;  // on the ports flooded or carrying the stop
};

// One trial: a fresh HostInterface and runtime, engaged over the port, then
// the flood with its stop, the loop paced at kPeriodNs.
void run_trial(Kind kind, Mode mode, Result& r) {
  int master = -1;
  std::string device;
  if (kind == Kind::kStringSerial) {
    master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    ASSERT_GE(master, 0) << std::strerror(errno);
    ASSERT_EQ(::grantpt(master), 0);
    ASSERT_EQ(::unlockpt(master), 0);
    device = ::ptsname(master);
  }
  struct CloseMaster {
    int fd;
    ~CloseMaster() {
      if (fd >= 0) ::close(fd);
    }
  } close_master{master};
  const daemon::DaemonConfig cfg = config(kind, device);
  HostInterface host(cfg, &stewart::monotonic_ns);
  ASSERT_EQ(host.error(), "");
  runtime::test::SimRig rig(cfg, &host.source());
  rig.recorder.hook = [&host](const runtime::Runtime& rt, const runtime::LogRecord& rec) { host.on_cycle(rt, rec); };
  struct StopFirst {  // the receiver thread posts to the runtime: it ends before the rig
    HostInterface& h;
    ~StopFirst() { h.stop(); }
  } stop_first{host};
  host.start(*rig.runtime);
  // One cycle, then the simulated time of one period (Loop::run leaves
  // before its sleep once it ran max_cycles).
  const auto period_sim_ns = static_cast<std::int64_t>(std::llround(1e9 / cfg.loop.rate_hz));
  auto step = [&] {
    rig.run(rig.loop->stats().cycles + 1);
    rig.clock->sleep_until(rig.clock->now_ns() + period_sim_ns);
  };
  step();
  ASSERT_EQ(rig.runtime->state(), runtime::State::kParked);

  const bool moog = kind == Kind::kMoog;
  const Origin flood_origin = moog ? Origin::kMoog : kind == Kind::kStewart ? Origin::kStewart : Origin::kString;
  const Origin stop_origin = moog ? Origin::kMoog : Origin::kStewart;
  Udp stop_socket(host.port(stop_origin));
  Udp flood_socket(host.port(flood_origin));
  StewartHost streaming(77), operator_host(78);
  // Engaged over the port, as a host or an operator does; the simulated
  // clock runs as fast as it can meanwhile.
  ASSERT_TRUE(stop_socket.send(moog ? moog_frame(static_cast<std::uint32_t>(moog::Mcw::kEngage), 0)
                                    : operator_host.packet(Command::kEngage, nullptr)));
  const std::int64_t give_up = stewart::monotonic_ns() + 5'000'000'000;
  while (rig.runtime->state() == runtime::State::kParked && stewart::monotonic_ns() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    step();
  }
  for (int k = 0; k < 600 && rig.runtime->state() != runtime::State::kEngaged; ++k) rig.run(rig.loop->stats().cycles + 100);
  ASSERT_EQ(rig.runtime->state(), runtime::State::kEngaged);

  // The flood, its stop in the middle, from a thread of its own.
  const std::uint64_t base = host.commands_accepted(stop_origin);
  const long queue_limit = receive_buffer_bytes() / 2;
  std::atomic<std::int64_t> stop_sent_ns{0};
  std::atomic<int> sent_when_accepted{-1};
  std::atomic<bool> flood_over{false};
  std::atomic<int> sent_total{0};
  std::thread flood([&] {
    std::array<double, 6> pose{};
    const Vec6 neutral = cfg.platform.neutral.as_vec();
    for (int i = 0; i < 6; ++i) pose[static_cast<std::size_t>(i)] = neutral(i);
    const std::int64_t until = stewart::monotonic_ns() + kUntilReadNs;
    auto accepted = [&] { return host.commands_accepted(stop_origin) > base; };
    int k = 0;
    while (mode == Mode::kBurst ? k < kSetpoints : (k < kStopAt || !accepted()) && stewart::monotonic_ns() < until) {
      if (k == kStopAt) {
        const bool ok = kind == Kind::kStewart ? flood_socket.send(streaming.packet(Command::kStop, nullptr))
                        : moog                 ? flood_socket.send(moog_frame(static_cast<std::uint32_t>(moog::Mcw::kDisable), 0))
                                               : stop_socket.send(operator_host.packet(Command::kStop, nullptr));
        EXPECT_TRUE(ok);
        stop_sent_ns.store(stewart::monotonic_ns());
      }
      // kChunk frames at once (to the stop, then on), or one.
      int n = kind == Kind::kStringSerial || mode == Mode::kUntilRead ? std::min(k < kStopAt ? kStopAt - k : kChunk, kChunk) : 1;
      if (mode == Mode::kBurst) n = std::min(n, kSetpoints - k);
      if (kind == Kind::kStringSerial) {
        // Blocking: a full pty holds the writer, it loses nothing.
        std::vector<std::uint8_t> b;
        for (int j = k; j < k + n; ++j) {
          const std::vector<std::uint8_t> f = string_frame(j);
          b.insert(b.end(), f.begin(), f.end());
        }
        EXPECT_EQ(::write(master, b.data(), b.size()), static_cast<ssize_t>(b.size()));
      } else if (mode == Mode::kUntilRead) {
        std::vector<std::vector<std::uint8_t>> bs;
        for (int j = k; j < k + n; ++j) bs.push_back(string_frame(j));
        EXPECT_TRUE(flood_socket.send_many(bs));
      } else {
        // As fast as the receiver reads, but never so far ahead that the
        // kernel drops a datagram (the socket's buffer, rmem_default, is
        // not the firmware's to lose).
        if (k % 16 == 0)
          while (kernel_queue(host.port(flood_origin)).queued > queue_limit) std::this_thread::sleep_for(std::chrono::microseconds(50));
        pose[2] = neutral(2) + 0.001 * std::sin(k * 1e-3);
        EXPECT_TRUE(flood_socket.send(kind == Kind::kStewart ? streaming.packet(Command::kNone, &pose)
                                      : moog                 ? moog_frame(static_cast<std::uint32_t>(moog::Mcw::kNewPosition), 0.001 * std::sin(k * 1e-3))
                                                             : string_frame(k)));
      }
      k += n;
      if (sent_when_accepted.load() < 0 && accepted()) sent_when_accepted.store(k);
    }
    sent_total.store(k);
    flood_over.store(true);
  });

  std::int64_t next = stewart::monotonic_ns();
  int over_at = -1;
  for (;;) {
    next += kPeriodNs;
    stewart::sleep_until_monotonic_ns(next);
    // Before the cycle: what it may take.
    const bool accepted = host.commands_accepted(stop_origin) > base;
    const std::int64_t sent = stop_sent_ns.load();
    const bool in_socket = sent != 0 && sent <= stewart::monotonic_ns();
    step();
    const int cycle = ++r.cycles;
    if (accepted && r.arrived_at < 0) r.arrived_at = cycle;
    if (in_socket && r.sent_at < 0) r.sent_at = cycle;
    if (r.taken_at < 0 && rig.runtime->fault().fault == runtime::Fault::kOperatorStop) r.taken_at = cycle;
    if (flood_over.load() && over_at < 0) over_at = cycle;
    if (over_at >= 0 && r.taken_at >= 0 && r.arrived_at >= 0) break;
    if (over_at >= 0 && cycle > over_at + kGraceCycles) break;
  }
  flood.join();
  r.sent_when_accepted = sent_when_accepted.load();
  r.sent = sent_total.load();
  r.queue_full = host.reference().queue_full(flood_origin);
  r.kernel_drops = kernel_queue(host.port(stop_origin)).drops;
  if (kind == Kind::kStringUdp) r.kernel_drops += kernel_queue(host.port(flood_origin)).drops;
  std::printf("[ flood ] %s: stop in the socket before cycle %d, accepted before cycle %d, taken by cycle %d "
              "(%d cycles of %.0f ms); %llu setpoints dropped queue-full, %ld datagrams dropped by the kernel, "
              "%d of the %d sent when the stop was accepted\n[ flood ]   %s\n",
              name(kind), r.sent_at, r.arrived_at, r.taken_at, r.cycles, kPeriodNs * 1e-6,
              static_cast<unsigned long long>(r.queue_full), r.kernel_drops, r.sent_when_accepted, r.sent, host.summary().c_str());
}

std::string param_name(const ::testing::TestParamInfo<Kind>& i) {
  return i.param == Kind::kStewart ? "Stewart" : i.param == Kind::kMoog ? "Moog" : i.param == Kind::kStringUdp ? "StringUdp" : "StringSerial";
}

class Flood : public ::testing::TestWithParam<Kind> {};

TEST_P(Flood, AStopInTheMiddleIsTakenWithinTwoCyclesEveryTime) {
  const Kind kind = GetParam();
  std::uint64_t overflowed = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    Result r;
    run_trial(kind, Mode::kBurst, r);
    if (HasFatalFailure()) return;
    ASSERT_GE(r.arrived_at, 0) << "trial " << trial << ": the stop never reached the receive path (" << r.kernel_drops
                               << " datagrams dropped by the kernel)";
    EXPECT_GE(r.taken_at, 0) << "trial " << trial << ": the stop was lost";
    EXPECT_LE(r.taken_at, r.arrived_at + 1) << "trial " << trial << ": accepted before cycle " << r.arrived_at;
    overflowed += r.queue_full;
  }
  // What the trials were about: the ring overflowed around the stops.
  EXPECT_GT(overflowed, 0u);
}

INSTANTIATE_TEST_SUITE_P(EveryProtocol, Flood, ::testing::Values(Kind::kStewart, Kind::kMoog, Kind::kStringUdp, Kind::kStringSerial),
                         param_name);

class FasterThanTheReceiver : public ::testing::TestWithParam<Kind> {};

TEST_P(FasterThanTheReceiver, AStringFloodLetsTheStewartPortsStopThrough) {
  const Kind kind = GetParam();
  for (int trial = 0; trial < 3; ++trial) {
    Result r;
    run_trial(kind, Mode::kUntilRead, r);
    if (HasFatalFailure()) return;
    EXPECT_GE(r.sent_when_accepted, kStopAt)
        << "trial " << trial << ": the stewart port's stop was read only once the string flood stopped";
    ASSERT_GE(r.arrived_at, 0) << "trial " << trial << ": the stop never reached the receive path";
    EXPECT_GE(r.taken_at, 0) << "trial " << trial << ": the stop was lost";
    EXPECT_LE(r.taken_at, r.arrived_at + 1) << "trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(String, FasterThanTheReceiver, ::testing::Values(Kind::kStringUdp, Kind::kStringSerial), param_name);

}  // namespace
}  // namespace stewart::host
