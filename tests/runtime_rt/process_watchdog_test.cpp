// SystemdNotifier against a real Unix datagram socket standing in for
// systemd's notify socket (real sd_notify), and WatchdogDevice's error paths
// (a real watchdog is not opened here: that would arm a machine reset).
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "stewart/runtime/process_watchdog.hpp"
#include "support/alloc_counter.hpp"

namespace {

using stewart::runtime::KeepAliveTimer;
using stewart::runtime::SystemdNotifier;
using stewart::runtime::WatchdogDevice;

constexpr std::int64_t kMs = 1'000'000;

// A bound AF_UNIX datagram socket; NOTIFY_SOCKET points at it while alive.
class NotifySocket {
 public:
  NotifySocket() {
    path_ = "/tmp/stewart-notify-" + std::to_string(getpid()) + ".sock";
    unlink(path_.c_str());
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    path_.copy(a.sun_path, sizeof a.sun_path - 1);
    bound_ = fd_ >= 0 && bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    setenv("NOTIFY_SOCKET", path_.c_str(), 1);
  }
  ~NotifySocket() {
    unsetenv("NOTIFY_SOCKET");
    if (fd_ >= 0) close(fd_);
    unlink(path_.c_str());
  }
  bool bound() const { return bound_; }
  // The next datagram, or "" when none is waiting.
  std::string next() {
    char buf[512];
    const ssize_t n = recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

class Systemd : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    unsetenv("WATCHDOG_PID");
  }
  void TearDown() override { SetUp(); }
};

TEST_F(Systemd, WithoutNotifySocketEverythingIsANoOp) {
  SystemdNotifier n;
  EXPECT_FALSE(n.active());
  EXPECT_FALSE(n.watchdog_enabled());
  EXPECT_FALSE(n.ready());
  EXPECT_FALSE(n.status("running"));
  for (int i = 0; i < 10; ++i) n.kick(i * 1000 * kMs);
  EXPECT_EQ(n.pings(), 0U);
  EXPECT_FALSE(n.stopping());
}

TEST_F(Systemd, DisabledByConfigSendsNothing) {
  NotifySocket sock;
  ASSERT_TRUE(sock.bound());
  setenv("WATCHDOG_USEC", "200000", 1);
  SystemdNotifier n(false);
  EXPECT_FALSE(n.active());
  EXPECT_FALSE(n.ready());
  n.kick(0);
  EXPECT_EQ(sock.next(), "");
}

TEST_F(Systemd, ReadyStatusWatchdogStoppingArrive) {
  if (!SystemdNotifier::available()) GTEST_SKIP() << "built without libsystemd";
  NotifySocket sock;
  ASSERT_TRUE(sock.bound());
  setenv("WATCHDOG_USEC", "200000", 1);  // WatchdogSec=0.2
  setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  SystemdNotifier n;
  ASSERT_TRUE(n.active());
  ASSERT_TRUE(n.watchdog_enabled());
  EXPECT_EQ(n.ping_interval_ns(), 100 * kMs);

  EXPECT_TRUE(n.ready());
  EXPECT_EQ(sock.next(), "READY=1");
  EXPECT_TRUE(n.status("RUNNING, 1000 Hz"));
  EXPECT_EQ(sock.next(), "STATUS=RUNNING, 1000 Hz");

  const std::int64_t t0 = 5000 * kMs;
  n.kick(t0);
  EXPECT_EQ(sock.next(), "WATCHDOG=1");
  n.kick(t0 + 1 * kMs);
  n.kick(t0 + 99 * kMs);
  EXPECT_EQ(sock.next(), "") << "pinged before half the watchdog interval";
  n.kick(t0 + 100 * kMs);
  EXPECT_EQ(sock.next(), "WATCHDOG=1");
  EXPECT_EQ(n.pings(), 2U);

  EXPECT_TRUE(n.stopping());
  EXPECT_EQ(sock.next(), "STOPPING=1");
}

TEST_F(Systemd, WatchdogForAnotherPidIsNotOurs) {
  if (!SystemdNotifier::available()) GTEST_SKIP() << "built without libsystemd";
  NotifySocket sock;
  setenv("WATCHDOG_USEC", "200000", 1);
  setenv("WATCHDOG_PID", std::to_string(getpid() + 1).c_str(), 1);
  SystemdNotifier n;
  EXPECT_TRUE(n.active());
  EXPECT_FALSE(n.watchdog_enabled());
  n.kick(0);
  EXPECT_EQ(sock.next(), "");
}

TEST_F(Systemd, KickNeverAllocates) {
  NotifySocket sock;
  setenv("WATCHDOG_USEC", "2000", 1);  // ping every 1 ms of the given clock
  SystemdNotifier n;
  WatchdogDevice dev;  // closed: kick() returns false
  // The socket is drained as systemd would: a full receive queue blocks
  // sd_notify (a blocking datagram send).
  long long allocated = 0;
  int received = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto before = stewart::test::allocations();
    n.kick(i * kMs / 2);
    EXPECT_FALSE(dev.kick());
    allocated += stewart::test::allocations() - before;
    if (sock.next() == "WATCHDOG=1") ++received;
  }
  EXPECT_EQ(allocated, 0);
  if (SystemdNotifier::available()) {
    EXPECT_EQ(n.pings(), 1000U);
    EXPECT_EQ(received, 1000);
  }
}

TEST(KeepAliveTimer, DueFirstThenOncePerInterval) {
  KeepAliveTimer t(250 * kMs);
  EXPECT_TRUE(t.due(10 * kMs)) << "the first call";
  int kicks = 1;
  for (std::int64_t now = 11 * kMs; now <= 1010 * kMs; now += kMs) kicks += t.due(now) ? 1 : 0;
  EXPECT_EQ(kicks, 5) << "1 s of 1 kHz cycles: one keep-alive per 250 ms, not one per cycle";
  EXPECT_FALSE(t.due(1100 * kMs));
  EXPECT_TRUE(t.due(1260 * kMs));
}

TEST(WatchdogDevice, MissingDeviceNamesThePath) {
  WatchdogDevice dev;
  const auto r = dev.open("/nonexistent/stewart-watchdog0", 1.0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("cannot open watchdog device /nonexistent/stewart-watchdog0"), std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("No such file or directory"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("softdog"), std::string::npos) << r.message;
  EXPECT_FALSE(dev.is_open());
  EXPECT_FALSE(dev.kick());
}

TEST(WatchdogDevice, NotAWatchdogIsRefusedAndClosed) {
  if (std::getenv("STEWART_UNDER_EMULATOR") != nullptr)
    GTEST_SKIP() << "qemu-user passes the watchdog ioctls on /dev/null through differently; this runs natively";
  WatchdogDevice dev;
  const auto r = dev.open("/dev/null", 2.0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("/dev/null: WDIOC_SETTIMEOUT 2 s failed"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("not a watchdog device"), std::string::npos) << r.message;
  EXPECT_FALSE(dev.is_open());
}

TEST(WatchdogDevice, BadTimeoutIsRefusedBeforeOpening) {
  WatchdogDevice dev;
  for (const double t : {0.0, -1.0, 7200.0}) {
    const auto r = dev.open("/dev/null", t);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.message.find("device_timeout"), std::string::npos) << r.message;
    EXPECT_FALSE(dev.is_open());
  }
}

}  // namespace
