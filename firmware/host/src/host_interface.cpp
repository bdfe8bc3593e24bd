// The host interface: sockets, threads and the loop side (see host_interface.hpp).
#include "stewart/host/host_interface.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cstring>

#include "stewart/host/hmac.hpp"
#include "stewart/runtime/faults.hpp"
#include "stewart/runtime/monotonic.hpp"

namespace stewart::host {

namespace {

InterpolatorOptions interpolator_options(const runtime::RuntimeConfig& cfg) {
  InterpolatorOptions o;
  o.delay_ns = static_cast<std::int64_t>(cfg.host.interpolation_delay * 1e9);
  o.max_extrapolation_ns = static_cast<std::int64_t>(cfg.host.max_extrapolation * 1e9);
  o.timeout_ns = static_cast<std::int64_t>(cfg.watchdog.reference_timeout * 1e9);
  o.low_latency = cfg.host.latency == "low";  // played at the newest setpoint
  o.auto_latency = cfg.host.latency == "auto";
  return o;
}

sockaddr_in make_addr(std::uint32_t ip, std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(ip);
  a.sin_port = htons(port);
  return a;
}

}  // namespace

// ------------------------------------------------------------------ HostReference

HostReference::HostReference(const runtime::RuntimeConfig& cfg, NowFn now) noexcept
    : now_(now),
      cue_timeout_ns_(static_cast<std::int64_t>(cfg.watchdog.reference_timeout * 1e9)),
      interp_(interpolator_options(cfg)),
      washout_(cfg.washout, 1.0 / cfg.loop.rate_hz),
      envelope_(host_envelope(cfg)),
      geometry_(cfg.platform.geometry) {}

HostReference::Delivery HostReference::deliver(const Setpoint& in, runtime::Runtime& rt) noexcept {
  Delivery d;
  Setpoint s = in;
  const std::size_t o = s.origin < kOrigins ? s.origin : 0;
  Command c = s.command;
  s.command = Command::kNone;
  // The runtime's commands first: nothing the ring holds delays them.
  switch (c) {
    case Command::kStop: rt.post(runtime::OperatorCommand::kStop); break;
    case Command::kPark: rt.post(runtime::OperatorCommand::kPark); break;
    case Command::kReset: rt.post(runtime::OperatorCommand::kReset); break;
    case Command::kRescue: rt.post(runtime::OperatorCommand::kRescue); break;
    default: break;
  }
  if (s.has_cue || s.has_pose) {
    // One protocol drives at a time: the one whose setpoint is newest
    // within the reference timeout. Another's setpoints meanwhile are
    // counted and dropped, and an engage riding on one (a first-frame
    // engage of the one not driving) with them; its other commands go on.
    const bool driving = have_driver_ && s.arrival_ns - driver_arrival_ns_ <= cue_timeout_ns_;
    if (driving && s.origin != driver_) {
      bump(not_driving_, o);
      d.not_driving = true;
      if (c == Command::kEngage) c = Command::kNone;
    } else {
      if (have_driver_ && s.origin != driver_) restart_ = true;  // another host's clock: start afresh
      driver_ = s.origin;
      have_driver_ = true;
      driver_arrival_ns_ = s.arrival_ns;
      if (rx_inhibited_) {
        ignored_.fetch_add(1, std::memory_order_relaxed);
        d.ignored = true;
      } else {
        s.resumes = rx_resumes_;
        s.new_driver = restart_;
        if (ring_.push(s)) {
          restart_ = false;
          d.setpoint = true;
        } else {
          bump(queue_full_, o);
          d.queue_full = true;
        }
      }
    }
  }
  // After the setpoint it came with, as the packet's order is: a setpoint
  // carrying an inhibit is still played, one carrying a resume is not.
  if (c == Command::kEngage) rt.post(runtime::OperatorCommand::kEngage);
  if (c == Command::kInhibit || c == Command::kResume) {
    if (c == Command::kResume && rx_inhibited_) ++rx_resumes_;
    rx_inhibited_ = c == Command::kInhibit;
    inhibit_word_.store((rx_resumes_ << 1) | (rx_inhibited_ ? 1u : 0u), std::memory_order_release);
  }
  if (c != Command::kNone) {
    bump(posted_, o);
    d.command = true;
  }
  return d;
}

void HostReference::drain() noexcept {
  Setpoint s;
  while (ring_.pop(s)) {
    // Received before a resume the loop already applied (below, in an
    // earlier cycle): the resume cleared what came before it.
    if (s.resumes < resumes_) continue;
    if (s.resumes > resumes_) {
      interp_.clear();  // the first setpoint after a resume: start afresh from it
      resumes_ = s.resumes;
    }
    if (s.new_driver) {
      interp_.clear();
      mda_ = false;
    }
    if (s.has_cue) {
      if (!mda_) washout_.reset();  // a cue stream starts from neutral
      mda_ = true;
      cue_ = s;
    }
    if (s.has_pose) {
      mda_ = false;
      interp_.push(s);
    }
  }
  // After the ring: the word was stored before any setpoint popped above was
  // pushed, so it is at least as new as each of them.
  const std::uint64_t w = inhibit_word_.load(std::memory_order_acquire);
  inhibited_ = (w & 1u) != 0;
  const std::uint64_t resumes = w >> 1;
  if (resumes > resumes_) {
    interp_.clear();  // a resume with no setpoint after it yet
    resumes_ = resumes;
  }
}

bool HostReference::sample(double /*t*/, trajectory::PoseSample& out) noexcept {
  if (inhibited_) {
    if (!have_hold_) return false;
    out = hold_;
    return true;
  }
  if (mda_ ? !sample_cue(out) : !interp_.sample(now_(), out)) return false;
  hold_.pose = out.pose;
  hold_.rate.setZero();
  hold_.acc.setZero();
  have_hold_ = true;
  return true;
}

// The washout on the newest cue, held; none once the cues stopped for the
// reference timeout (the runtime then holds, and parks, as for poses).
bool HostReference::sample_cue(trajectory::PoseSample& out) noexcept {
  if (now_() - cue_.arrival_ns > cue_timeout_ns_) return false;
  cueing::CueInput in;
  in.specific_force = Vec3(cue_.cue[0], cue_.cue[1], cue_.cue[2]);
  in.angular_rate = Vec3(cue_.cue[3], cue_.cue[4], cue_.cue[5]);
  cueing::CuePose p = washout_.step(in);
  cueing::scale_into_envelope(geometry_, envelope_, p);
  out.pose.position = envelope_.neutral.position + p.offset.head<3>();
  out.pose.angles = envelope_.neutral.angles + p.offset.tail<3>();
  out.rate = p.rate;
  out.acc = p.acc;
  return true;
}

// ------------------------------------------------------------------ HostInterface

HostInterface::HostInterface(const runtime::RuntimeConfig& cfg, NowFn now)
    : hcfg_(cfg.host), now_(now), reference_(cfg, now), neutral_(cfg.platform.neutral) {
  auto listed = [&](const char* p) { return std::find(hcfg_.protocols.begin(), hcfg_.protocols.end(), p) != hcfg_.protocols.end(); };
  if (listed("moog")) moog_ = std::make_unique<MoogFilter>(cfg);
  if (listed("string")) string_ = std::make_unique<StringFilter>(cfg);
  if (listed("stewart") && !hcfg_.key.empty()) {
    auto rx = std::make_unique<HmacSha256>(hcfg_.key);
    auto tx = std::make_unique<HmacSha256>(hcfg_.key);
    if (!rx->error().empty()) {
      error_ = "stewartd: host: HMAC-SHA256: " + rx->error();
      return;
    }
    rx_mac_ = std::move(rx);
    tx_mac_ = std::move(tx);
  }
  // Keep the key only inside the MAC contexts.
  std::fill(hcfg_.key.begin(), hcfg_.key.end(), std::uint8_t{0});
  hcfg_.key.clear();
  if (listed("stewart")) filter_ = std::make_unique<PacketFilter>(cfg, rx_mac_.get());

  // Every socket and device is opened here, so that a bad address, a port
  // in use or a missing serial port is an error before anything is enabled.
  for (const std::string& p : hcfg_.protocols) {
    bool ok = true;
    if (p == "stewart") ok = open_udp(Origin::kStewart, hcfg_.bind_address, hcfg_.stewart_port, cfg.source);
    if (p == "moog") ok = open_udp(Origin::kMoog, hcfg_.bind_address, hcfg_.moog_port, cfg.source);
    if (p == "string")
      ok = hcfg_.string.transport == "serial" ? open_serial(hcfg_.string.device, hcfg_.string.baud)
                                             : open_udp(Origin::kString, hcfg_.bind_address, hcfg_.string.port, cfg.source);
    if (!ok) return;
  }
  fd_ = udp_fd_[static_cast<std::size_t>(Origin::kStewart)];
  for (const int f : udp_fd_)
    if (fd_ < 0) fd_ = f;
  const std::string& first = hcfg_.protocols.front();
  bound_port_ = udp_port_[static_cast<std::size_t>(first == "moog" ? Origin::kMoog : first == "string" ? Origin::kString
                                                                                                      : Origin::kStewart)];
}

bool HostInterface::open_udp(Origin o, const std::string& bind, std::uint16_t port, const std::string& source) {
  std::uint32_t ip = 0;
  runtime::parse_ipv4(bind, ip);
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error_ = std::string("stewartd: host: socket: ") + std::strerror(errno);
    return false;
  }
  udp_fd_[static_cast<std::size_t>(o)] = fd;
  const sockaddr_in a = make_addr(ip, port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const std::string key = o == Origin::kStewart && hcfg_.protocol != "stewart" ? "[host.stewart] port"
                            : o == Origin::kMoog && hcfg_.protocol != "moog"     ? "[host.moog] port"
                            : o == Origin::kString && hcfg_.protocol != "string" ? "[host.string] port"
                                                                                 : "[host] bind_address/port";
    error_ = "stewartd: host: " + std::string(to_string(o)) + ": cannot bind UDP " + bind + ":" + std::to_string(port) + ": " +
             std::strerror(errno) + " (" + key + " in " + source + ")";
    return false;
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  udp_port_[static_cast<std::size_t>(o)] = ntohs(bound.sin_port);
  return true;
}

namespace {

speed_t baud_constant(std::uint32_t baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 2000000: return B2000000;
    default: return B0;
  }
}

}  // namespace

bool HostInterface::open_serial(const std::string& device, std::uint32_t baud) {
  serial_device_ = device;
  const speed_t speed = baud_constant(baud);
  if (speed == B0) {
    error_ = "stewartd: host: string: [host.string] baud = " + std::to_string(baud) +
             ": accepted 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600, 1000000, 2000000";
    return false;
  }
  const int fd = ::open(device.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error_ = "stewartd: host: string: cannot open serial port " + device + ": " + std::strerror(errno) +
             " ([host.string] device)";
    return false;
  }
  serial_fd_ = fd;
  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    error_ = "stewartd: host: string: " + device + " is not a serial port (tcgetattr: " + std::strerror(errno) +
             "; [host.string] device)";
    return false;
  }
  ::cfmakeraw(&t);  // bytes as sent: no echo, no line editing, no translation
  t.c_cflag |= CLOCAL | CREAD;
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
  if (::tcsetattr(fd, TCSANOW, &t) != 0) {
    error_ = "stewartd: host: string: cannot set " + device + " to raw at " + std::to_string(baud) + " Bd: " +
             std::strerror(errno);
    return false;
  }
  ::tcflush(fd, TCIFLUSH);  // what a host sent before we listened is old
  return true;
}

HostInterface::~HostInterface() {
  stop();
  for (const int f : udp_fd_)
    if (f >= 0) ::close(f);
  if (serial_fd_ >= 0) ::close(serial_fd_);
}

std::string HostInterface::listening() const {
  std::string out;
  for (const std::string& p : hcfg_.protocols) {
    const Origin o = p == "moog" ? Origin::kMoog : p == "string" ? Origin::kString : Origin::kStewart;
    if (!out.empty()) out += ", ";
    if (o == Origin::kString && serial_fd_ >= 0)
      out += "serial " + serial_device_ + " at " + std::to_string(hcfg_.string.baud) + " Bd (string)";
    else
      out += "udp " + hcfg_.bind_address + ":" + std::to_string(udp_port_[static_cast<std::size_t>(o)]) + " (" + p + ")";
  }
  return out;
}

void HostInterface::on_cycle(const runtime::Runtime& rt, const runtime::LogRecord& rec) noexcept {
  reference_.drain();
  worst_cycle_us_ = std::max(worst_cycle_us_, rec.cycle_us);
  LoopSnapshot s;
  s.time_ns = static_cast<std::int64_t>(rec.t * 1e9);
  s.overruns = rec.overruns;
  s.state = static_cast<std::uint8_t>(rec.state);
  s.fault = rec.fault;
  s.fault_leg = rec.fault_leg;
  s.flags = static_cast<std::uint8_t>((reference_.inhibited() ? kTelemetryInhibited : 0) |
                                      (reference_.streaming() ? kTelemetryStreaming : 0));
  s.pose = rec.pose;
  s.pose_ref = rec.pose_ref;
  s.q = rec.q;
  s.tau = rec.tau;
  s.dq = rec.dq;
  s.eps = rec.eps;
  s.max_abs_dq_engaged = rt.max_abs_dq_engaged();
  s.cycle_us = rec.cycle_us;
  s.worst_cycle_us = worst_cycle_us_;
  s.refusals = rec.refusals;
  s.refusal = rec.refusal;
  s.refused_command = rec.refused_command;
  s.refusal_leg = rec.refusal_leg;
  s.refusal_code = rec.refusal_code;
  s.safety_open = rec.safety_open;
  s.safety_unknown = rec.safety_unknown;
  s.safety_outputs = rec.safety_outputs;
  s.safety_inputs = static_cast<std::uint8_t>(rt.safety().inputs());
  s.safety_output_count = static_cast<std::uint8_t>(rt.safety_outputs());
  snapshot_.store(s);
}

void HostInterface::start(runtime::Runtime& rt) {
  if ((fd_ < 0 && serial_fd_ < 0) || rx_thread_.joinable()) return;
  runtime_ = &rt;  // before the thread: its creation orders this write before its reads
  stop_.store(false);
  rx_thread_ = std::thread([this] { receive_loop(); });
  if (fd_ >= 0 && (hcfg_.telemetry_port != 0 || hcfg_.telemetry_reply)) tx_thread_ = std::thread([this] { telemetry_loop(); });
}

void HostInterface::stop() {
  stop_.store(true);
  if (rx_thread_.joinable()) rx_thread_.join();
  if (tx_thread_.joinable()) tx_thread_.join();
}

// Each port (or the serial device) gets a bounded turn per poll() round: a
// flood on one, faster than this thread can take it, never keeps another's
// datagrams (an operator's stop on the stewart port beside a streaming
// string host) waiting until the flood is over.
constexpr int kDatagramsPerTurn = 32;
constexpr int kSerialReadsPerTurn = 4;  // 2 KiB: some 100 frames

void HostInterface::receive_loop() {
  std::uint8_t buf[2048];
  while (!stop_.load(std::memory_order_relaxed)) {
    pollfd p[kOrigins + 1];
    Origin which[kOrigins + 1];
    nfds_t n = 0;
    for (std::size_t i = 0; i < kOrigins; ++i) {
      if (udp_fd_[i] < 0) continue;
      p[n] = pollfd{udp_fd_[i], POLLIN, 0};
      which[n++] = static_cast<Origin>(i);
    }
    const nfds_t serial_at = n;
    if (serial_fd_ >= 0) p[n++] = pollfd{serial_fd_, POLLIN, 0};
    const int r = ::poll(p, n, 50);
    if (r <= 0) continue;
    for (nfds_t i = 0; i < n; ++i) {
      if (p[i].revents == 0) continue;
      if (i == serial_at && serial_fd_ >= 0)
        receive_serial();
      else
        receive_udp(which[i], buf, sizeof buf);
    }
  }
}

void HostInterface::receive_serial() noexcept {
  std::uint8_t buf[512];
  for (int turn = 0; turn < kSerialReadsPerTurn; ++turn) {
    const ssize_t n = ::read(serial_fd_, buf, sizeof buf);
    if (n <= 0) {
      // A port whose far end went away (a pty closed, a USB adapter
      // unplugged) reads 0 or fails: wait a little instead of spinning; the
      // stream's silence is the runtime's reference timeout.
      if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) ::poll(nullptr, 0, 20);
      return;
    }
    const std::int64_t arrival = now_();
    for (ssize_t k = 0; k < n; ++k) {
      Setpoint s;
      if (!string_->byte(buf[k], arrival, s)) continue;
      s.origin = static_cast<std::uint8_t>(Origin::kString);
      reference_.deliver(s, *runtime_);  // a full ring: the stream holds (the interpolator's gap), counted
    }
  }
}

void HostInterface::receive_udp(Origin o, std::uint8_t* buf, std::size_t cap) noexcept {
  const int fd = udp_fd_[static_cast<std::size_t>(o)];
  for (int turn = 0; turn < kDatagramsPerTurn; ++turn) {
    sockaddr_in from{};
    socklen_t fl = sizeof from;
    // MSG_TRUNC: the datagram's real length, even when it exceeds buf.
    const ssize_t n = ::recvfrom(fd, buf, cap, MSG_DONTWAIT | MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &fl);
    if (n < 0) break;
    const std::int64_t arrival = now_();
    // A datagram longer than buf is longer than any packet: clamped, it
    // is still rejected on its length.
    const std::size_t len = std::min(static_cast<std::size_t>(n), cap);
    const std::uint32_t ip = ntohl(from.sin_addr.s_addr);
    Setpoint s;
    if (o == Origin::kMoog) {
      // Every datagram from an allowed source is answered with a status
      // datagram, as that base does; the setpoint or command goes on.
      const moog::Reject why = moog_->process(std::span<const std::uint8_t>(buf, len), ip, arrival, s);
      if (why != moog::Reject::kSourceNotAllowed) reply_moog(ip, ntohs(from.sin_port));
      if (why != moog::Reject::kNone || (!s.has_pose && !s.has_cue && s.command == Command::kNone)) continue;
      s.origin = static_cast<std::uint8_t>(Origin::kMoog);
      reference_.deliver(s, *runtime_);  // a full ring: the stream holds (the interpolator's gap), counted
      continue;
    }
    if (o == Origin::kString) {
      if (!string_->datagram(std::span<const std::uint8_t>(buf, len), ip, arrival, s)) continue;
      s.origin = static_cast<std::uint8_t>(Origin::kString);
      reference_.deliver(s, *runtime_);
      continue;
    }
    const Reject why = filter_->process(std::span<const std::uint8_t>(buf, len), ip, arrival, s);
    if (why != Reject::kNone) continue;
    s.origin = static_cast<std::uint8_t>(Origin::kStewart);
    const HostReference::Delivery d = reference_.deliver(s, *runtime_);
    if (d.queue_full) filter_->count_dropped();
    if (d.queue_full && !d.command) continue;  // nothing of it was taken
    if (hcfg_.telemetry_reply)
      reply_to_.store((std::uint64_t{ip} << 16) | ntohs(from.sin_port), std::memory_order_relaxed);
  }
}

void HostInterface::reply_moog(std::uint32_t ip, std::uint16_t port) noexcept {
  moog::StatusFrame st;
  LoopSnapshot snap;
  const bool have = snapshot_.load(snap);
  const auto state = have ? static_cast<runtime::State>(snap.state) : runtime::State::kBoot;
  const auto fault = have ? static_cast<runtime::Fault>(snap.fault) : runtime::Fault::kNone;
  st.faults = moog::fault_bits(fault) | moog_->latched_faults();
  st.machine_state = moog::machine_state_word(moog::machine_state(state, fault, reference_.inhibit_requested()), moog_->mode());
  if (have) {
    Pose p;
    p.position = Vec3(snap.pose[0], snap.pose[1], snap.pose[2]);
    p.angles = Vec3(snap.pose[3], snap.pose[4], snap.pose[5]);
    st.dof = moog::pose_to_dof(p, neutral_);
  }
  std::array<std::uint8_t, moog::kStatusBytes> buf{};
  moog::encode_status(st, buf);
  const sockaddr_in a = make_addr(ip, port);
  if (::sendto(udp_fd_[static_cast<std::size_t>(Origin::kMoog)], buf.data(), buf.size(), MSG_DONTWAIT,
               reinterpret_cast<const sockaddr*>(&a), sizeof a) ==
      static_cast<ssize_t>(buf.size()))
    moog_replies_.fetch_add(1, std::memory_order_relaxed);
}

Telemetry HostInterface::telemetry() const noexcept {
  Telemetry t;
  LoopSnapshot s;
  if (snapshot_.load(s)) {
    t.state = s.state;
    t.fault = s.fault;
    t.fault_leg = s.fault_leg;
    t.flags = s.flags;
    t.time_ns = s.time_ns;
    t.overruns = s.overruns;
    t.pose = s.pose;
    t.pose_ref = s.pose_ref;
    t.q = s.q;
    t.tau = s.tau;
    t.dq = s.dq;
    t.eps = s.eps;
    t.max_abs_dq_engaged = s.max_abs_dq_engaged;
    t.cycle_us = s.cycle_us;
    t.worst_cycle_us = s.worst_cycle_us;
    t.refusals = s.refusals;
    t.refusal = s.refusal;
    t.refused_command = s.refused_command;
    t.refusal_leg = s.refusal_leg;
    t.refusal_code = s.refusal_code;
    t.safety_open = s.safety_open;
    t.safety_unknown = s.safety_unknown;
    t.safety_outputs = s.safety_outputs;
    t.safety_inputs = s.safety_inputs;
    t.safety_output_count = s.safety_output_count;
  }
  if (hcfg_.require_auth) t.flags |= kTelemetryAuthRequired;
  if (!filter_) return t;  // the Moog protocol: its counters are in summary()
  const FilterCounters& c = filter_->counters();
  t.accepted_setpoints = c.accepted_setpoints.load(std::memory_order_relaxed);
  t.accepted_commands = c.accepted_commands.load(std::memory_order_relaxed);
  t.ignored_inhibited = reference_.ignored_inhibited();
  for (std::size_t i = 0; i < kRejectSlots; ++i) t.rejected[i] = c.rejected[i].load(std::memory_order_relaxed);
  return t;
}

void HostInterface::telemetry_loop() {
  const auto period = static_cast<std::int64_t>(1e9 / hcfg_.telemetry_rate_hz);
  std::int64_t next = stewart::monotonic_ns();
  std::uint8_t buf[kTelemetryBytes];
  while (!stop_.load(std::memory_order_relaxed)) {
    next += period;
    // Absolute deadlines, in slices so that stop() is never kept waiting long.
    for (;;) {
      const std::int64_t now = stewart::monotonic_ns();
      if (now >= next || stop_.load(std::memory_order_relaxed)) break;
      stewart::sleep_until_monotonic_ns(std::min(next, now + 50'000'000));
    }
    if (stop_.load(std::memory_order_relaxed)) break;
    const std::int64_t now = stewart::monotonic_ns();
    if (now > next + period) next = now;  // fell behind: do not burst
    Telemetry t = telemetry();
    t.sequence = telemetry_seq_.fetch_add(1, std::memory_order_relaxed) + 1;
    const std::size_t n = encode_telemetry(t, tx_mac_.get(), buf);
    if (n == 0) continue;
    auto send = [&](std::uint32_t ip, std::uint16_t port) {
      const sockaddr_in a = make_addr(ip, port);
      if (::sendto(fd_, buf, n, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&a), sizeof a) == static_cast<ssize_t>(n))
        telemetry_sent_.fetch_add(1, std::memory_order_relaxed);
    };
    if (hcfg_.telemetry_port != 0) send(hcfg_.telemetry_ip, hcfg_.telemetry_port);
    const std::uint64_t reply = reply_to_.load(std::memory_order_relaxed);
    if (reply != 0) {
      const auto ip = static_cast<std::uint32_t>(reply >> 16);
      const auto port = static_cast<std::uint16_t>(reply & 0xffff);
      if (!(ip == hcfg_.telemetry_ip && port == hcfg_.telemetry_port)) send(ip, port);
    }
  }
}

std::uint64_t HostInterface::commands_accepted(Origin o) const noexcept {
  if (o == Origin::kStewart && filter_) return filter_->counters().accepted_commands.load(std::memory_order_relaxed);
  if (o == Origin::kMoog && moog_) return moog_->counters().accepted_commands.load(std::memory_order_relaxed);
  if (o == Origin::kString && string_) return string_->counters().engages.load(std::memory_order_relaxed);
  return 0;
}

std::string HostInterface::summary() const {
  std::string out;
  for (const std::string& p : hcfg_.protocols) {
    std::string one = p == "moog" ? summary_moog() : p == "string" ? summary_string() : summary_stewart();
    const Origin o = p == "moog" ? Origin::kMoog : p == "string" ? Origin::kString : Origin::kStewart;
    if (hcfg_.protocols.size() > 1)
      one += "; " + std::to_string(reference_.not_driving(o)) + " setpoints rejected while another protocol drove";
    out += (out.empty() ? "" : "\nstewartd: host: ") + one;
  }
  return out;
}

std::string HostInterface::summary_moog() const {
  const MoogCounters& c = moog_->counters();
  std::string s = "udp " + hcfg_.bind_address + ":" + std::to_string(udp_port_[static_cast<std::size_t>(Origin::kMoog)]) +
                  ", moog 6DOF2000E (no auth); received " + std::to_string(c.received.load()) + ", accepted " +
                  std::to_string(c.accepted_setpoints.load()) + " setpoints (" + std::to_string(c.scaled.load()) +
                  " scaled into the envelope) and " + std::to_string(c.accepted_commands.load()) + " commands (" +
                  std::to_string(reference_.commands_posted(Origin::kMoog)) + " posted), " +
                  std::to_string(reference_.ignored_inhibited()) + " ignored while inhibited; rejected " +
                  std::to_string(c.rejected[0].load());
  std::string by;
  for (std::size_t i = 1; i < moog::kRejectSlots; ++i) {
    const std::uint64_t n = c.rejected[i].load();
    if (n > 0) by += (by.empty() ? "" : ", ") + std::string(moog::to_string(static_cast<moog::Reject>(i))) + " " + std::to_string(n);
  }
  if (!by.empty()) s += " (" + by + ")";
  // Accepted, but the loop had not taken the previous 256 yet (as the stewart protocol's queue-full).
  if (const std::uint64_t n = reference_.queue_full(Origin::kMoog); n > 0)
    s += "; " + std::to_string(n) + " setpoints dropped queue-full";
  return s + "; status replies " + std::to_string(moog_replies_.load());
}

std::string HostInterface::summary_string() const {
  const StringCounters& c = string_->counters();
  const bool serial = serial_fd_ >= 0;
  std::string s = (serial ? "serial " + serial_device_
                          : "udp " + hcfg_.bind_address + ":" + std::to_string(udp_port_[static_cast<std::size_t>(Origin::kString)])) +
                  ", output string (" + hcfg_.string.encoding + ", " + std::to_string(hcfg_.string.bits) + " bit, no auth); received " +
                  std::to_string(c.received.load()) + (serial ? " bytes" : " datagrams") + ", accepted " +
                  std::to_string(c.accepted_setpoints.load()) + " frames (" + std::to_string(c.scaled.load()) +
                  " scaled into the envelope, " + std::to_string(c.engages.load()) + " engaging a stream); rejected " +
                  std::to_string(string_->rejected()) + " (partial " + std::to_string(string_->dropped());
  if (!serial)
    s += ", no-frame " + std::to_string(c.no_frame.load()) + ", source-not-allowed " + std::to_string(c.not_allowed.load());
  s += ", no-pose " + std::to_string(c.no_pose.load()) + ")";
  if (const std::uint64_t n = reference_.queue_full(Origin::kString); n > 0)
    s += "; " + std::to_string(n) + " frames dropped queue-full";
  return s;
}

std::string HostInterface::summary_stewart() const {
  const FilterCounters& c = filter_->counters();
  std::string s = "udp " + hcfg_.bind_address + ":" + std::to_string(udp_port_[static_cast<std::size_t>(Origin::kStewart)]) +
                  ", auth " + (rx_mac_ ? "hmac-sha256" : "off") + "; received " + std::to_string(c.received.load()) +
                  ", accepted " + std::to_string(c.accepted_setpoints.load()) + " setpoints and " +
                  std::to_string(c.accepted_commands.load()) + " commands (" +
                  std::to_string(reference_.commands_posted(Origin::kStewart)) + " posted), " + std::to_string(reference_.ignored_inhibited()) + " ignored while inhibited; rejected " +
                  std::to_string(c.rejected[0].load());
  std::string by;
  for (std::size_t i = 1; i < kRejectSlots; ++i) {
    const std::uint64_t n = c.rejected[i].load();
    if (n > 0) by += (by.empty() ? "" : ", ") + std::string(to_string(static_cast<Reject>(i))) + " " + std::to_string(n);
  }
  if (!by.empty()) s += " (" + by + ")";
  s += "; telemetry sent " + std::to_string(telemetry_sent_.load());
  return s;
}

}  // namespace stewart::host
