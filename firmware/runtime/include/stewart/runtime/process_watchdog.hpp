// The two watchdogs outside the control loop that reset or restart the
// controller when the loop stops running:
//  - SystemdNotifier: the service manager's (sd_notify READY=1, STATUS=,
//    WATCHDOG=1, STOPPING=1; stewartd.service has Type=notify and
//    WatchdogSec=). systemd restarts the service when the pings stop.
//  - WatchdogDevice: a hardware (or softdog) timer through the Linux
//    /dev/watchdog API; the board resets when the keep-alives stop.
// Open/configure off the real-time path; kick() is called every cycle and
// never allocates, locks, throws or logs.
#pragma once

#include <cstdint>
#include <string>

#include "stewart/hal/actuators.hpp"

namespace stewart::runtime {

class SystemdNotifier {
 public:
  // Whether this build has libsystemd. Without it (the aarch64 cross build)
  // every method is a no-op and active() is false.
  static bool available() noexcept;

  // Reads NOTIFY_SOCKET and WATCHDOG_USEC/WATCHDOG_PID (sd_watchdog_enabled).
  // enabled=false (config [watchdog] systemd = false) makes a no-op notifier.
  // Not started by systemd (no NOTIFY_SOCKET): a no-op notifier.
  explicit SystemdNotifier(bool enabled = true) noexcept;

  bool active() const noexcept { return active_; }  // messages are being sent
  bool watchdog_enabled() const noexcept { return ping_interval_ns_ > 0; }
  // Half of WatchdogSec [ns], the interval kick() pings at; 0 = no watchdog.
  std::int64_t ping_interval_ns() const noexcept { return ping_interval_ns_; }

  // Each returns whether the message was sent (false when inactive or when
  // sd_notify failed). None allocates.
  bool ready() noexcept;                 // READY=1
  bool status(const char* text) noexcept;  // STATUS=<text> (cut at 255 bytes)
  bool stopping() noexcept;              // STOPPING=1
  // Cyclic: sends WATCHDOG=1 when ping_interval_ns has passed since the last
  // ping (now_ns on any monotonic clock: the loop's). The first call pings.
  void kick(std::int64_t now_ns) noexcept;
  std::uint64_t pings() const noexcept { return pings_; }

 private:
  bool notify(const char* message) noexcept;
  bool active_ = false;
  std::int64_t ping_interval_ns_ = 0;
  std::int64_t last_ping_ns_ = 0;
  bool pinged_ = false;
  std::uint64_t pings_ = 0;
};

// When a keep-alive is due: the first call, then once `interval_ns` has
// passed since the last one that was due.
class KeepAliveTimer {
 public:
  explicit KeepAliveTimer(std::int64_t interval_ns = 0) noexcept : interval_ns_(interval_ns) {}
  bool due(std::int64_t now_ns) noexcept {
    if (started_ && now_ns - last_ns_ < interval_ns_) return false;
    started_ = true;
    last_ns_ = now_ns;
    return true;
  }

 private:
  std::int64_t interval_ns_;
  std::int64_t last_ns_ = 0;
  bool started_ = false;
};

class WatchdogDevice {
 public:
  WatchdogDevice() = default;
  WatchdogDevice(const WatchdogDevice&) = delete;
  WatchdogDevice& operator=(const WatchdogDevice&) = delete;
  // Still open at destruction: closed WITHOUT the magic close, so the timer
  // stays armed and the board resets (an unplanned exit is a fault).
  ~WatchdogDevice();

  // Opens path (e.g. /dev/watchdog), which starts the timer, and sets its
  // timeout to timeout_s rounded up to whole seconds (the driver may pick a
  // different one: timeout_s() says which). On any failure after the open
  // the device is disarmed again (magic close) and the message says why.
  hal::Result open(const std::string& path, double timeout_s);

  bool is_open() const noexcept { return fd_ >= 0; }
  int timeout_s() const noexcept { return timeout_s_; }
  const std::string& path() const noexcept { return path_; }

  // Cyclic: one keep-alive (WDIOC_KEEPALIVE, or a write for drivers without
  // the ioctl). Returns false when it could not be sent.
  bool kick() noexcept;
  // Cyclic: kick() when a quarter of the timeout has passed since the last
  // one (the timer is seconds long: a syscall every cycle would cost the
  // loop for nothing). True when none was due or it was sent.
  bool kick_if_due(std::int64_t now_ns) noexcept { return !timer_.due(now_ns) || kick(); }
  std::int64_t kick_interval_ns() const noexcept { return static_cast<std::int64_t>(timeout_s_) * 250'000'000; }
  // Clean shutdown: magic close ('V'), the timer stops (unless the kernel was
  // built with WATCHDOG_NOWAYOUT).
  void close_clean() noexcept;
  // Fault: close without the magic character; the board resets after the timeout.
  void close_fault() noexcept;

 private:
  int fd_ = -1;
  int timeout_s_ = 0;
  KeepAliveTimer timer_;
  bool ioctl_keepalive_ = true;
  std::string path_;
};

}  // namespace stewart::runtime
