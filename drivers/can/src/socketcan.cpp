// The SocketCAN transport: one raw CAN socket bound to one interface.
// Non-blocking; the kernel applies the receive and error filters; a small
// send buffer turns a full transmit queue into ENOBUFS/EAGAIN (kBusy) within
// a few frames instead of letting stale frames pile up.
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "transports.hpp"

namespace stewart::can::detail {
namespace {

static_assert(err::kTxTimeout == CAN_ERR_TX_TIMEOUT && err::kLostArbitration == CAN_ERR_LOSTARB &&
              err::kController == CAN_ERR_CRTL && err::kProtocol == CAN_ERR_PROT && err::kTransceiver == CAN_ERR_TRX &&
              err::kNoAck == CAN_ERR_ACK && err::kBusOff == CAN_ERR_BUSOFF && err::kBusError == CAN_ERR_BUSERROR &&
              err::kRestarted == CAN_ERR_RESTARTED);
static_assert(err::kCtrlRxPassive == CAN_ERR_CRTL_RX_PASSIVE && err::kCtrlTxPassive == CAN_ERR_CRTL_TX_PASSIVE &&
              err::kCtrlRxOverflow == CAN_ERR_CRTL_RX_OVERFLOW && err::kCtrlActive == CAN_ERR_CRTL_ACTIVE);

std::string errno_text(int e) { return std::strerror(e); }

class SocketCanTransport final : public Transport {
 public:
  SocketCanTransport(std::string name, int fd) : name_(std::move(name)), fd_(fd) {}
  ~SocketCanTransport() override { ::close(fd_); }
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  const std::string& name() const noexcept override { return name_; }
  int fd() const noexcept override { return fd_; }
  const TransportCounters& counters() const noexcept override { return counters_; }

  SendStatus send(const Frame& f) noexcept override {
    // User space cannot send error frames on SocketCAN; ids past their range
    // would be cut by the driver, so both are refused here.
    const bool ext = (f.flags & Frame::kExtended) != 0;
    if (f.is_error() || f.len > 8 || f.id > (ext ? CAN_EFF_MASK : CAN_SFF_MASK)) return fail(EINVAL);
    can_frame cf{};
    cf.can_id = f.id | (ext ? CAN_EFF_FLAG : 0U) | (f.is_rtr() ? CAN_RTR_FLAG : 0U);
    cf.len = f.len;
    if (!f.is_rtr()) std::memcpy(cf.data, f.data.data(), f.len);
    const ssize_t n = ::send(fd_, &cf, sizeof cf, MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(sizeof cf)) {
      ++counters_.sent;
      return SendStatus::kSent;
    }
    const int e = n < 0 ? errno : EIO;
    if (e == ENOBUFS || e == EAGAIN || e == EWOULDBLOCK) {
      ++counters_.busy;
      counters_.last_errno = e;
      return SendStatus::kBusy;
    }
    return fail(e);
  }

  bool receive(Frame& out) noexcept override {
    for (;;) {
      can_frame cf{};
      const ssize_t n = ::recv(fd_, &cf, sizeof cf, MSG_DONTWAIT);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno != EAGAIN && errno != EWOULDBLOCK) counters_.last_errno = errno;
        return false;
      }
      if (n != static_cast<ssize_t>(sizeof cf)) {  // not a classic frame (CAN FD is not enabled)
        ++counters_.malformed;
        continue;
      }
      Frame f;
      f.len = cf.len > 8 ? std::uint8_t{8} : cf.len;
      if ((cf.can_id & CAN_ERR_FLAG) != 0) {
        f.flags = Frame::kError;
        f.id = cf.can_id & CAN_ERR_MASK;
        ++counters_.error_frames;
      } else {
        const bool ext = (cf.can_id & CAN_EFF_FLAG) != 0;
        f.flags = static_cast<std::uint8_t>((ext ? Frame::kExtended : 0) | ((cf.can_id & CAN_RTR_FLAG) ? Frame::kRtr : 0));
        f.id = cf.can_id & (ext ? CAN_EFF_MASK : CAN_SFF_MASK);
        ++counters_.received;
      }
      if (!f.is_rtr()) std::memcpy(f.data.data(), cf.data, f.len);
      out = f;
      return true;
    }
  }

  bool wait(std::int64_t timeout_ns) noexcept override { return wait_readable(fd_, timeout_ns); }

 private:
  SendStatus fail(int e) noexcept {
    ++counters_.send_failed;
    counters_.last_errno = e;
    return SendStatus::kFailed;
  }

  std::string name_;
  int fd_;
  TransportCounters counters_;
};

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
  int release() { return std::exchange(fd, -1); }
};

}  // namespace

OpenResult open_socketcan(const std::string& name, const std::string& ifname, std::span<const Filter> filters,
                          bool error_frames) {
  auto fail = [&](const std::string& why) { return OpenResult{nullptr, "CAN interface '" + ifname + "': " + why}; };
  if (ifname.size() >= IFNAMSIZ)
    return fail("the name is " + std::to_string(ifname.size()) + " characters, longer than the " +
                std::to_string(IFNAMSIZ - 1) + " an interface name can have");
  Fd s{::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW)};
  if (s.fd < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT)
      return {nullptr, "this kernel has no CAN support (socket(AF_CAN) failed: " + errno_text(e) +
                           "); use the user-space bus udp:PATH or run in the vcan guest (tools/vcan-vm)"};
    return fail("socket(AF_CAN, SOCK_RAW, CAN_RAW) failed: " + errno_text(e));
  }
  const unsigned index = ::if_nametoindex(ifname.c_str());
  if (index == 0) {
    const int e = errno;
    return {nullptr, "no CAN interface '" + ifname + "' (" + errno_text(e) + "; ip link show type can, ip link show type vcan" +
                         " list them; a virtual one: ip link add dev " + ifname + " type vcan && ip link set up " + ifname +
                         ")"};
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size());
  if (::ioctl(s.fd, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0)
    return fail("the interface is down (ip link set " + ifname + " up, with 'type can bitrate N' on real hardware)");

  if (!filters.empty()) {
    if (filters.size() > CAN_RAW_FILTER_MAX)
      return fail(std::to_string(filters.size()) + " receive filters, more than the " +
                  std::to_string(CAN_RAW_FILTER_MAX) + " CAN_RAW_FILTER accepts");
    // Filters compare the identifier only: flag bits stay out of id and mask,
    // the same rule the user-space bus applies.
    std::vector<can_filter> kf(filters.size());
    for (std::size_t i = 0; i < filters.size(); ++i) {
      kf[i].can_id = filters[i].id & CAN_EFF_MASK;
      kf[i].can_mask = filters[i].mask & CAN_EFF_MASK;
    }
    if (::setsockopt(s.fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf.data(), static_cast<socklen_t>(kf.size() * sizeof(can_filter))) != 0)
      return fail("setsockopt(CAN_RAW_FILTER) failed: " + errno_text(errno));
  }
  const can_err_mask_t err_mask = error_frames ? kErrorClasses : 0U;
  if (::setsockopt(s.fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0)
    return fail("setsockopt(CAN_RAW_ERR_FILTER) failed: " + errno_text(errno));
  // Other local sockets on the interface see our frames (as nodes on a wire
  // would); this socket does not receive its own.
  const int loopback = 1, own = 0;
  if (::setsockopt(s.fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loopback, sizeof loopback) != 0 ||
      ::setsockopt(s.fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own) != 0)
    return fail("setsockopt(CAN_RAW_LOOPBACK / CAN_RAW_RECV_OWN_MSGS) failed: " + errno_text(errno));
  // The kernel raises this to its minimum (a few frames): back-pressure
  // within a few frames, never a deep queue of stale commands.
  const int sndbuf = 1;
  if (::setsockopt(s.fd, SOL_SOCKET, SO_SNDBUF, &sndbuf, sizeof sndbuf) != 0)
    return fail("setsockopt(SO_SNDBUF) failed: " + errno_text(errno));

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(s.fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    if (e == ENODEV) return fail("not a CAN interface (bind: " + errno_text(e) + ")");
    return fail("bind failed: " + errno_text(e));
  }
  return {std::make_unique<SocketCanTransport>(name, s.release()), {}};
}

}  // namespace stewart::can::detail
