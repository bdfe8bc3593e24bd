// open_transport(): parses the bus spec and opens the transport it names.
#include <poll.h>
#include <time.h>

#include <string>

#include "stewart/can/transport.hpp"
#include "transports.hpp"

namespace stewart::can {

namespace detail {

bool wait_readable(int fd, std::int64_t timeout_ns) noexcept {
  pollfd p{fd, POLLIN, 0};
  timespec ts{};
  timespec* tsp = nullptr;
  if (timeout_ns >= 0) {
    ts.tv_sec = static_cast<time_t>(timeout_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(timeout_ns % 1'000'000'000);
    tsp = &ts;
  }
  const int n = ::ppoll(&p, 1, tsp, nullptr);
  return n > 0 && (p.revents & POLLIN) != 0;
}

}  // namespace detail

OpenResult open_transport(const std::string& spec, std::span<const Filter> filters, bool error_frames) {
  constexpr const char* kExpected = "expected socketcan:IFNAME, udp:PATH or a bare interface name such as can0";
  if (spec.empty()) return {nullptr, std::string("empty CAN bus name; ") + kExpected};
  const auto colon = spec.find(':');
  if (colon == std::string::npos) return detail::open_socketcan(spec, spec, filters, error_frames);
  const std::string kind = spec.substr(0, colon), rest = spec.substr(colon + 1);
  if (kind == "socketcan") {
    if (rest.empty()) return {nullptr, "'" + spec + "': no interface name after 'socketcan:'; " + kExpected};
    return detail::open_socketcan(spec, rest, filters, error_frames);
  }
  if (kind == "udp") {
    if (rest.empty()) return {nullptr, "'" + spec + "': no directory after 'udp:'; " + kExpected};
    return detail::open_user_space_bus(spec, rest, filters, error_frames);
  }
  return {nullptr, "'" + spec + "': unknown CAN transport '" + kind + "'; " + kExpected};
}

}  // namespace stewart::can
