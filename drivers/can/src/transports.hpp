// The two transports behind open_transport(); internal to stewart_can.
#pragma once

#include <span>
#include <string>

#include "stewart/can/transport.hpp"

namespace stewart::can::detail {

// name: what open_transport() was given; ifname / dir: the part after the prefix.
OpenResult open_socketcan(const std::string& name, const std::string& ifname, std::span<const Filter> filters,
                          bool error_frames);
OpenResult open_user_space_bus(const std::string& name, const std::string& dir, std::span<const Filter> filters,
                               bool error_frames);

// The error classes both transports deliver when error_frames is set:
// bus-off, error passive / controller problems, protocol violations, transmit
// timeouts and controller restarts (linux/can/error.h values).
inline constexpr std::uint32_t kErrorClasses = err::kBusOff | err::kController | err::kProtocol | err::kTxTimeout |
                                               err::kRestarted;

// ppoll for POLLIN on fd; timeout_ns < 0 waits without limit. EINTR = false.
bool wait_readable(int fd, std::int64_t timeout_ns) noexcept;

}  // namespace stewart::can::detail
