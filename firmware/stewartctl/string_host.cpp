#include "string_host.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "host_trajectory.hpp"
#include "stewart/host/output_string.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/runtime/monotonic.hpp"

namespace stewartctl {

using namespace stewart;

namespace {

// The raw value of each axis for a pose: the inverse of stewartd's
// StringFilter (min at 0, max at full scale, clamped).
std::array<std::uint32_t, 6> raw_of(const runtime::StringHostConfig& s, const Geometry& g, const Pose& neutral, const Pose& p,
                                    double full) {
  static constexpr const char* kDof[] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};
  const Vec6 offset = p.as_vec() - neutral.as_vec();
  const LegVec legs = leg_lengths(g, p);
  std::array<std::uint32_t, 6> raw{};
  for (std::size_t k = 0; k < 6 && k < s.axes.size(); ++k) {
    double v = 0.0;
    bool found = false;
    for (int i = 0; i < 6; ++i) {
      if (s.axes[k] == kDof[i]) v = offset[i], found = true;
      if (s.axes[k] == "leg" + std::to_string(i + 1)) v = legs[i], found = true;
    }
    if (!found) continue;
    const double x = std::round((v - s.min[k]) / (s.max[k] - s.min[k]) * full);
    raw[k] = static_cast<std::uint32_t>(std::clamp(x, 0.0, full));
  }
  return raw;
}

}  // namespace

int run_string(const daemon::DaemonConfig& cfg, std::uint32_t ip, std::uint16_t port, const StringRequest& r,
               volatile int& interrupted) {
  const runtime::StringHostConfig& s = cfg.host.string;
  host::OutputFormat f;
  std::string why;
  if (s.format.empty() ||
      !host::parse_output_format(s.format, s.encoding == "decimal" ? host::OutputFormat::Encoding::kDecimal
                                                                    : host::OutputFormat::Encoding::kBinary,
                                 s.bits, f, why)) {
    std::fprintf(stderr, "stewartctl: --protocol string needs [host.string] format in the configuration%s%s\n",
                 why.empty() ? "" : ": ", why.c_str());
    return 2;
  }
  const std::unique_ptr<trajectory::Trajectory> traj = load_host_trajectory(cfg, r.trajectory);
  if (!traj) return 2;

  int fd = -1;
  sockaddr_in to{};
  if (!r.device.empty()) {
    fd = ::open(r.device.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
      std::fprintf(stderr, "stewartctl: cannot open %s: %s\n", r.device.c_str(), std::strerror(errno));
      return 1;
    }
    termios t{};
    if (::tcgetattr(fd, &t) == 0) {  // a serial port: raw, at stewartd's rate
      ::cfmakeraw(&t);
      t.c_cflag |= CLOCAL;
      const speed_t speed = s.baud == 9600 ? B9600 : s.baud == 57600 ? B57600 : s.baud == 230400 ? B230400 : B115200;
      ::cfsetospeed(&t, speed);
      ::cfsetispeed(&t, speed);
      ::tcsetattr(fd, TCSANOW, &t);
    }
  } else {
    fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(ip);
    to.sin_port = htons(port);
  }
  const double full = static_cast<double>((std::uint64_t{1} << f.bits) - 1);
  std::uint8_t buf[512];
  std::uint64_t frames = 0, failed = 0;
  const auto period = static_cast<std::int64_t>(1e9 / r.rate);
  std::int64_t next = stewart::monotonic_ns();
  auto send = [&](const Pose& p) {
    const std::size_t n = host::encode_output_string(f, raw_of(s, cfg.platform.geometry, cfg.platform.neutral, p, full), buf);
    const ssize_t w = r.device.empty() ? ::sendto(fd, buf, n, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to)
                                       : ::write(fd, buf, n);
    (w == static_cast<ssize_t>(n) ? frames : failed) += 1;
    next += period;
    stewart::sleep_until_monotonic_ns(next);
  };
  for (int k = 0; k < static_cast<int>(r.hold_start * r.rate) && !interrupted; ++k) send(traj->sample(0.0).pose);
  for (std::int64_t k = 0; !interrupted; ++k) {
    const double t = static_cast<double>(k) / r.rate;
    if (t > traj->duration()) break;
    send(traj->sample(t).pose);
  }
  for (int k = 0; k < static_cast<int>(r.hold_end * r.rate) && !interrupted; ++k) send(traj->sample(traj->duration()).pose);
  ::close(fd);
  std::printf("stewartctl: sent %llu %s frames of %s at %g Hz to %s (%s, %d bit)%s\n", static_cast<unsigned long long>(frames),
              "output-string", r.trajectory.c_str(), r.rate,
              r.device.empty() ? ("udp " + std::string(inet_ntoa(to.sin_addr)) + ":" + std::to_string(port)).c_str()
                               : r.device.c_str(),
              s.encoding.c_str(), s.bits, failed ? (", " + std::to_string(failed) + " could not be sent").c_str() : "");
  return failed == 0 ? 0 : 1;
}

}  // namespace stewartctl
