// SocketCAN. Without CAN in the kernel (this development VM, qemu-user on
// it) opening fails with the precise message. With STEWART_VCAN=vcan0 set
// and that interface up (the vcan guest) two sockets exchange frames on it,
// filters included. Anything else skips with its reason.
#include <linux/can.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stewart/can/transport.hpp"

namespace stewart::can {
namespace {

// 0 when the kernel has AF_CAN, else the errno of socket(AF_CAN).
int can_socket_errno() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return errno;
  ::close(fd);
  return 0;
}

TEST(SocketCan, WithoutCanSupportOpeningSaysSoAndWhatToUseInstead) {
  const int e = can_socket_errno();
  if (e == 0) GTEST_SKIP() << "this kernel has CAN support; the vcan tests below cover SocketCAN";
  ASSERT_EQ(e, EAFNOSUPPORT) << std::strerror(e);
  for (const char* spec : {"socketcan:can0", "can0"}) {
    const OpenResult r = open_transport(spec);
    EXPECT_FALSE(r.ok());
    EXPECT_EQ(r.error, "this kernel has no CAN support (socket(AF_CAN) failed: " + std::string(std::strerror(EAFNOSUPPORT)) +
                           "); use the user-space bus udp:PATH or run in the vcan guest (tools/vcan-vm)");
  }
}

TEST(SocketCan, AMissingInterfaceIsNamed) {
  if (const int e = can_socket_errno(); e != 0) GTEST_SKIP() << "no CAN support in this kernel: " << std::strerror(e);
  const OpenResult r = open_transport("socketcan:nosuchcan7");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error.rfind("no CAN interface 'nosuchcan7' (", 0), 0u) << r.error;
  EXPECT_NE(r.error.find("ip link show"), std::string::npos) << r.error;
}

TEST(SocketCan, ATooLongInterfaceNameIsRefused) {
  const OpenResult r = open_transport("socketcan:" + std::string(IFNAMSIZ, 'x'));
  EXPECT_FALSE(r.ok());
  if (can_socket_errno() == 0) {
    EXPECT_NE(r.error.find("longer than the 15"), std::string::npos) << r.error;
  }
}

// The interface named by STEWART_VCAN, or a skip reason.
std::string vcan_or_skip_reason(std::string& reason) {
  const char* env = std::getenv("STEWART_VCAN");
  if (env == nullptr || *env == '\0') {
    reason = "STEWART_VCAN is not set (set STEWART_VCAN=vcan0 where a vcan interface is up, e.g. in tools/vcan-vm)";
    return {};
  }
  if (const int e = can_socket_errno(); e != 0) {
    reason = std::string("STEWART_VCAN=") + env + " but this kernel has no CAN support: " + std::strerror(e);
    return {};
  }
  if (::if_nametoindex(env) == 0) {
    reason = std::string("STEWART_VCAN=") + env + " but there is no such interface";
    return {};
  }
  return env;
}

std::vector<Frame> drain(Transport& t) {
  std::vector<Frame> v;
  Frame f;
  // vcan delivers synchronously on write; a short wait covers a loaded guest.
  while (t.wait(200'000'000) && t.receive(f)) v.push_back(f);
  return v;
}

TEST(SocketCan, VcanRoundTripWithFilters) {
  std::string reason;
  const std::string ifname = vcan_or_skip_reason(reason);
  if (ifname.empty()) GTEST_SKIP() << reason;
  const Filter tpdo1[] = {{0x180, 0x780}};
  OpenResult a = open_transport("socketcan:" + ifname), b = open_transport(ifname, tpdo1), c = open_transport("socketcan:" + ifname);
  ASSERT_TRUE(a.ok()) << a.error;
  ASSERT_TRUE(b.ok()) << b.error;
  ASSERT_TRUE(c.ok()) << c.error;
  Frame ext = Frame::make(0x181, {9});  // same id bits, 29-bit: the filter compares the id only
  ext.flags = Frame::kExtended;
  Frame rtr;
  rtr.id = 0x1A0;
  rtr.len = 2;
  rtr.flags = Frame::kRtr;
  const std::vector<Frame> frames = {Frame::make(0x181, {1, 2, 3, 4, 5, 6, 7, 8}), Frame::make(0x201, {1}), ext, rtr,
                                     Frame::make(0x000, {})};
  for (const Frame& f : frames) ASSERT_EQ(a.transport->send(f), SendStatus::kSent) << std::strerror(a.transport->counters().last_errno);
  EXPECT_EQ(drain(*c.transport), frames);
  EXPECT_EQ(drain(*b.transport), (std::vector<Frame>{frames[0], ext, rtr}));
  Frame own;
  EXPECT_FALSE(a.transport->receive(own));  // CAN_RAW_RECV_OWN_MSGS off
  ASSERT_EQ(c.transport->send(Frame::make(0x7FF, {0xAA})), SendStatus::kSent);
  EXPECT_EQ(drain(*a.transport), std::vector<Frame>{Frame::make(0x7FF, {0xAA})});
  EXPECT_EQ(a.transport->counters().sent, frames.size());
  EXPECT_EQ(c.transport->counters().received, frames.size());
}

TEST(SocketCan, VcanRefusesErrorFramesAndBadIds) {
  std::string reason;
  const std::string ifname = vcan_or_skip_reason(reason);
  if (ifname.empty()) GTEST_SKIP() << reason;
  OpenResult a = open_transport("socketcan:" + ifname);
  ASSERT_TRUE(a.ok()) << a.error;
  Frame bus_off;
  bus_off.id = err::kBusOff;
  bus_off.len = 8;
  bus_off.flags = Frame::kError;
  EXPECT_EQ(a.transport->send(bus_off), SendStatus::kFailed);
  EXPECT_EQ(a.transport->counters().last_errno, EINVAL);
  EXPECT_EQ(a.transport->send(Frame::make(0x800, {})), SendStatus::kFailed);
  EXPECT_EQ(a.transport->counters().send_failed, 2u);
}

}  // namespace
}  // namespace stewart::can
