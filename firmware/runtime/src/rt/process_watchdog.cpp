// systemd notification (sd_notify) and the Linux /dev/watchdog keep-alive.
// Built without libsystemd (STEWART_HAVE_SYSTEMD undefined) the notifier is
// inert, so the cross build links without it.
#include "stewart/runtime/process_watchdog.hpp"

#include <fcntl.h>
#include <linux/watchdog.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#if defined(STEWART_HAVE_SYSTEMD)
#include <systemd/sd-daemon.h>
#endif

namespace stewart::runtime {

// ---- SystemdNotifier -------------------------------------------------------

bool SystemdNotifier::available() noexcept {
#if defined(STEWART_HAVE_SYSTEMD)
  return true;
#else
  return false;
#endif
}

SystemdNotifier::SystemdNotifier(bool enabled) noexcept {
#if defined(STEWART_HAVE_SYSTEMD)
  const char* socket = std::getenv("NOTIFY_SOCKET");
  active_ = enabled && socket != nullptr && socket[0] != '\0';
  if (!active_) return;
  std::uint64_t usec = 0;
  // > 0 only when WATCHDOG_USEC is set and WATCHDOG_PID (if set) is us.
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    // Half the timeout, as sd_watchdog_enabled(3) recommends, so one late
    // ping does not already trip it.
    ping_interval_ns_ = static_cast<std::int64_t>(usec) * 1000 / 2;
  }
#else
  (void)enabled;
#endif
}

bool SystemdNotifier::notify(const char* message) noexcept {
  if (!active_) return false;
#if defined(STEWART_HAVE_SYSTEMD)
  // sd_notify opens a datagram socket, sends one message and closes it; it
  // does not allocate.
  return sd_notify(0, message) > 0;
#else
  (void)message;
  return false;
#endif
}

bool SystemdNotifier::ready() noexcept { return notify("READY=1"); }

bool SystemdNotifier::stopping() noexcept { return notify("STOPPING=1"); }

bool SystemdNotifier::status(const char* text) noexcept {
  if (!active_) return false;
  char buf[7 + 256];
  std::snprintf(buf, sizeof buf, "STATUS=%.255s", text != nullptr ? text : "");
  return notify(buf);
}

void SystemdNotifier::kick(std::int64_t now_ns) noexcept {
  if (ping_interval_ns_ <= 0) return;
  if (pinged_ && now_ns - last_ping_ns_ < ping_interval_ns_) return;
  if (notify("WATCHDOG=1")) ++pings_;
  // Also on failure: retry at the next interval, not every cycle.
  last_ping_ns_ = now_ns;
  pinged_ = true;
}

// ---- WatchdogDevice --------------------------------------------------------

namespace {
std::string errno_text(int err) { return std::string(std::strerror(err)) + " (errno " + std::to_string(err) + ")"; }
}  // namespace

WatchdogDevice::~WatchdogDevice() { close_fault(); }

hal::Result WatchdogDevice::open(const std::string& path, double timeout_s) {
  if (is_open()) return hal::Result::failure("watchdog device " + path_ + " is already open");
  if (!(timeout_s > 0.0 && timeout_s <= 3600.0)) {
    return hal::Result::failure("watchdog device " + path + ": timeout " + std::to_string(timeout_s) +
                                " s: must be in (0, 3600] ([watchdog] device_timeout)");
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    std::string hint;
    if (err == ENOENT) hint = ": no such device (check [watchdog] device; without a hardware watchdog, 'modprobe softdog' provides /dev/watchdog)";
    if (err == EACCES || err == EPERM) hint = ": needs root or write access to the device";
    if (err == EBUSY) hint = ": already open (systemd RuntimeWatchdogSec= or a watchdog daemon holds it; use /dev/watchdog1 or stop that)";
    return hal::Result::failure("cannot open watchdog device " + path + ": " + errno_text(err) + hint);
  }
  fd_ = fd;
  path_ = path;
  ioctl_keepalive_ = true;

  // The timer runs from the open on: every failure below must disarm it.
  int want = static_cast<int>(std::ceil(timeout_s));
  if (ioctl(fd_, WDIOC_SETTIMEOUT, &want) != 0) {
    const int err = errno;
    close_clean();
    return hal::Result::failure("watchdog device " + path + ": WDIOC_SETTIMEOUT " + std::to_string(want) +
                                " s failed: " + errno_text(err) +
                                (err == ENOTTY ? ": not a watchdog device" : ": the driver does not support that timeout"));
  }
  int got = 0;
  if (ioctl(fd_, WDIOC_GETTIMEOUT, &got) == 0 && got > 0) want = got;
  timeout_s_ = want;
  timer_ = KeepAliveTimer(kick_interval_ns());
  // First keep-alive now; a driver without WDIOC_KEEPALIVE is fed by write().
  int dummy = 0;
  if (ioctl(fd_, WDIOC_KEEPALIVE, &dummy) != 0) {
    ioctl_keepalive_ = false;
    if (!kick()) {
      const int err = errno;
      close_clean();
      return hal::Result::failure("watchdog device " + path + ": keep-alive failed: " + errno_text(err));
    }
  }
  return hal::Result::success();
}

bool WatchdogDevice::kick() noexcept {
  if (fd_ < 0) return false;
  if (ioctl_keepalive_) {
    int dummy = 0;
    return ioctl(fd_, WDIOC_KEEPALIVE, &dummy) == 0;
  }
  const char c = '\0';
  return ::write(fd_, &c, 1) == 1;
}

void WatchdogDevice::close_clean() noexcept {
  if (fd_ < 0) return;
  const char magic = 'V';
  // A short or failed write leaves the timer armed; nothing else to do then.
  [[maybe_unused]] const auto n = ::write(fd_, &magic, 1);
  ::close(fd_);
  fd_ = -1;
}

void WatchdogDevice::close_fault() noexcept {
  if (fd_ < 0) return;
  ::close(fd_);
  fd_ = -1;
}

}  // namespace stewart::runtime
