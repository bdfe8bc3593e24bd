#include "moog_host.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>

#include "host_trajectory.hpp"
#include "stewart/cueing/manoeuvres.hpp"
#include "stewart/host/moog.hpp"
#include "stewart/runtime/monotonic.hpp"

namespace stewartctl {

namespace {

using namespace stewart;
namespace moog = stewart::host::moog;
using moog::Mcw;

const char* state_text(std::uint32_t word) {
  switch (static_cast<moog::MachineState>(word & 0x0F)) {
    case moog::MachineState::kPowerUp: return "power-up";
    case moog::MachineState::kIdle: return "idle";
    case moog::MachineState::kStandby: return "standby";
    case moog::MachineState::kEngaged: return "engaged";
    case moog::MachineState::kParking: return "parking";
    case moog::MachineState::kFault1: return "fault 1";
    case moog::MachineState::kFault2: return "fault 2";
    case moog::MachineState::kFault3: return "fault 3";
    case moog::MachineState::kDisabled: return "disabled";
    case moog::MachineState::kInhibited: return "inhibited";
  }
  return "unknown";
}

// One UDP socket to the base; every datagram sent is answered with a status.
class MoogClient {
 public:
  ~MoogClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  std::string open(std::uint32_t ip, std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) return std::string("socket: ") + std::strerror(errno);
    to_.sin_family = AF_INET;
    to_.sin_addr.s_addr = htonl(ip);
    to_.sin_port = htons(port);
    return {};
  }
  bool send(Mcw w, const std::array<float, 6>& words = {}) {
    std::array<std::uint8_t, moog::kCommandBytes> b{};
    moog::encode_command(moog::CommandFrame{static_cast<std::uint32_t>(w), words}, b);
    return ::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_) ==
           static_cast<ssize_t>(b.size());
  }
  // Takes the replies that came (waiting up to timeout_ms for the first); true when one did.
  bool receive(int timeout_ms) {
    bool got = false;
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, got ? 0 : timeout_ms) <= 0) return got;
      std::uint8_t buf[256];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
      if (n < 0) return got;
      moog::StatusFrame s;
      if (moog::decode_status(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)), s)) {
        status_ = s;
        have_ = true;
        got = true;
        ++replies_;
      }
    }
  }
  bool have() const { return have_; }
  const moog::StatusFrame& status() const { return status_; }
  std::uint32_t state() const { return status_.machine_state & 0x0F; }
  std::uint64_t replies() const { return replies_; }

 private:
  int fd_ = -1;
  sockaddr_in to_{};
  moog::StatusFrame status_;
  bool have_ = false;
  std::uint64_t replies_ = 0;
};

void print_status(const moog::StatusFrame& s) {
  std::printf("machine state %u (%s), mode 0x%02X, faults 0x%04X; DOF roll %.4f pitch %.4f heave %.4f surge %.4f yaw %.4f "
              "lateral %.4f\n",
              s.machine_state & 0x0F, state_text(s.machine_state), s.machine_state & 0x60, s.faults, static_cast<double>(s.dof[0]),
              static_cast<double>(s.dof[1]), static_cast<double>(s.dof[2]), static_cast<double>(s.dof[3]),
              static_cast<double>(s.dof[4]), static_cast<double>(s.dof[5]));
}

}  // namespace

int run_moog(const daemon::DaemonConfig& cfg, std::uint32_t ip, std::uint16_t port, const MoogRequest& r,
             volatile int& interrupted) {
  MoogClient c;
  if (const std::string e = c.open(ip, port); !e.empty()) {
    std::fprintf(stderr, "stewartctl: %s\n", e.c_str());
    return 1;
  }
  const auto period = static_cast<std::int64_t>(1e9 / r.rate);
  std::int64_t next = stewart::monotonic_ns();
  // One frame per period, the replies taken as they come.
  auto tick = [&](Mcw w, const std::array<float, 6>& words) {
    c.send(w, words);
    next += period;
    stewart::sleep_until_monotonic_ns(next);
    c.receive(0);
  };
  // Frames of `words` until the machine state is `want` (or time runs out).
  auto wait_state = [&](moog::MachineState want, Mcw w, const std::array<float, 6>& words) {
    const std::int64_t give_up = stewart::monotonic_ns() + static_cast<std::int64_t>(r.wait_timeout * 1e9);
    while (!interrupted && stewart::monotonic_ns() < give_up) {
      tick(w, words);
      if (c.have() && c.state() == static_cast<std::uint32_t>(want)) return true;
    }
    return false;
  };

  if (r.what == "command") {
    static const std::map<std::string, Mcw> names = {{"engage", Mcw::kEngage}, {"park", Mcw::kPark},     {"reset", Mcw::kReset},
                                                     {"stop", Mcw::kDisable},  {"inhibit", Mcw::kInhibit}, {"resume", Mcw::kStart}};
    const auto it = names.find(r.name);
    if (it == names.end()) {
      std::fprintf(stderr, "stewartctl: --protocol moog command %s: accepted: engage, park, reset, stop, inhibit, resume\n",
                   r.name.c_str());
      return 2;
    }
    c.send(it->second);
    if (!c.receive(1000)) {
      std::fprintf(stderr, "stewartctl: sent %s, no status reply within 1 s\n", moog::to_string(it->second));
      return 1;
    }
    std::printf("stewartctl: sent %s; ", moog::to_string(it->second));
    print_status(c.status());
    return 0;
  }
  if (r.what == "status") {
    do {
      c.send(Mcw::kLowLimitEnable);  // answered with a status, changes nothing
      if (!c.receive(1000)) {
        std::fprintf(stderr, "stewartctl: no status reply within 1 s\n");
        return 1;
      }
      print_status(c.status());
      if (r.follow) usleep(1000000);
    } while (r.follow && !interrupted);
    return 0;
  }

  const Pose neutral = cfg.platform.neutral;
  const std::array<float, 6> rest{};
  if (r.what == "stream") {
    std::unique_ptr<trajectory::Trajectory> traj = load_host_trajectory(cfg, r.name);
    if (!traj) return 2;
    auto dof = [&](double t) { return moog::pose_to_dof(traj->sample(t).pose, neutral); };
    c.send(Mcw::kDofMode);
    if (r.engage) {
      c.send(Mcw::kEngage);
      if (!wait_state(moog::MachineState::kEngaged, Mcw::kNewPosition, dof(0.0))) {
        std::fprintf(stderr, "stewartctl: not engaged within %.0f s (%s)\n", r.wait_timeout,
                     c.have() ? state_text(c.status().machine_state) : "no status reply");
        return 1;
      }
      for (int k = 0; k < static_cast<int>(2.0 * r.rate) && !interrupted; ++k) tick(Mcw::kNewPosition, dof(0.0));  // to the start
    }
    std::uint64_t frames = 0;
    for (std::int64_t k = 0; !interrupted; ++k) {
      const double t = static_cast<double>(k) / r.rate;
      if (t > traj->duration()) break;
      tick(Mcw::kNewPosition, dof(t));
      ++frames;
    }
    for (int k = 0; k < static_cast<int>(r.hold_end * r.rate) && !interrupted; ++k) tick(Mcw::kNewPosition, dof(traj->duration()));
    std::printf("stewartctl: streamed %llu DOF frames of %s at %g Hz; ", static_cast<unsigned long long>(frames), r.name.c_str(), r.rate);
    print_status(c.status());
  } else if (r.what == "mda") {
    const cueing::Manoeuvre* m = cueing::find_manoeuvre(r.name);
    if (m == nullptr) {
      std::fprintf(stderr, "stewartctl: --protocol moog mda %s: accepted: braking, turn, runway\n", r.name.c_str());
      return 2;
    }
    auto words = [&](double t) {
      const cueing::CueInput in = m->input(t);
      return std::array<float, 6>{static_cast<float>(in.specific_force[0]), static_cast<float>(in.specific_force[1]),
                                  static_cast<float>(in.specific_force[2]), static_cast<float>(in.angular_rate[0]),
                                  static_cast<float>(in.angular_rate[1]), static_cast<float>(in.angular_rate[2])};
    };
    c.send(Mcw::kDofMode);
    c.send(Mcw::kEngage);
    if (!wait_state(moog::MachineState::kEngaged, Mcw::kNewPosition, rest)) {
      std::fprintf(stderr, "stewartctl: not engaged within %.0f s\n", r.wait_timeout);
      return 1;
    }
    c.send(Mcw::kMdaMode);
    float max_pitch = 0.0f, max_surge = 0.0f;
    std::uint64_t frames = 0;
    for (std::int64_t k = 0; !interrupted; ++k) {
      const double t = static_cast<double>(k) / r.rate;
      if (t > m->duration) break;
      tick(Mcw::kNewPosition, words(t));
      max_pitch = std::max(max_pitch, std::abs(c.status().dof[1]));
      max_surge = std::max(max_surge, std::abs(c.status().dof[3]));
      ++frames;
    }
    c.send(Mcw::kDofMode);
    std::printf("stewartctl: streamed %llu MDA frames of %s (%s) at %g Hz: surge up to %.1f mm, pitch up to %.2f deg\n",
                static_cast<unsigned long long>(frames), m->name, m->title, r.rate, static_cast<double>(max_surge) * 1e3,
                static_cast<double>(max_pitch) * 180.0 / 3.14159265358979);
  } else {
    std::fprintf(stderr, "stewartctl: --protocol moog %s: accepted: command, status, stream, mda\n", r.what.c_str());
    return 2;
  }
  int rc = (c.status().faults & ~moog::kFaultCommandRange) != 0 ? 1 : 0;
  if (r.park_at_end || r.what == "mda") {
    c.send(Mcw::kPark);
    if (!wait_state(moog::MachineState::kIdle, Mcw::kNewPosition, rest)) {
      std::fprintf(stderr, "stewartctl: not parked (idle) within %.0f s\n", r.wait_timeout);
      rc = 1;
    }
  }
  std::printf("stewartctl: %llu status replies; ", static_cast<unsigned long long>(c.replies()));
  print_status(c.status());
  return rc;
}

}  // namespace stewartctl
