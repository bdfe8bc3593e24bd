// stewartd's link to the motion-cueing host ([host] in the config): setpoints
// and commands in over UDP, telemetry out (firmware/host). When [host] is
// enabled the host drives the runtime (engage, park, reset, stop, and the
// reference stream) instead of a scripted trajectory.
#pragma once

#include <memory>
#include <string>

#include "stewart/runtime/config.hpp"
#include "stewart/runtime/log_record.hpp"
#include "stewart/runtime/runtime.hpp"

namespace stewartd {

class HostLink {
 public:
  virtual ~HostLink() = default;
  // The setpoint stream as the runtime's reference (valid while the link lives).
  virtual stewart::runtime::ReferenceSource& source() noexcept = 0;
  // Loop thread, once per cycle after Runtime::cycle(): take the setpoints
  // received into the reference, publish telemetry. Real-time path: no
  // allocation, no lock, no blocking, no logging.
  virtual void on_cycle(const stewart::runtime::Runtime& rt, const stewart::runtime::LogRecord& rec) noexcept = 0;
  // Before the loop starts (threads that must not be real-time), and after
  // it ended. The receiver thread posts the host's commands to `rt` the
  // moment they arrive (Runtime::post), never behind its setpoints.
  virtual void start(stewart::runtime::Runtime& rt) = 0;
  virtual void stop() = 0;
  // One line for the exit summary (packets accepted, rejected by reason), or "".
  virtual std::string summary() const = 0;
};

struct HostLinkResult {
  std::unique_ptr<HostLink> link;  // null when [host] is not enabled, or on error
  int exit_code = 0;               // on error: 2 (configuration) or 1 (e.g. the socket cannot be bound)
  std::string error;               // non-empty on error
};

HostLinkResult make_host_link(const stewart::runtime::RuntimeConfig& cfg);

}  // namespace stewartd
