// The user-space bus in one process: frames reach every other transport on
// the same PATH in order and never their sender; filters, malformed
// datagrams, peers that leave, stale socket files, members that do not read
// (their frames wait in the sender's backlog: never refused, never
// blocking, never repeated), error frames, and the open errors.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <atomic>
#include <chrono>
#include <fstream>
#include <thread>
#include <tuple>

#include <gtest/gtest.h>

#include "bus_fixture.hpp"
#include "stewart/can/bus_record.hpp"

namespace stewart::can::test {
namespace {

Frame numbered(std::uint32_t id, std::uint8_t k) { return Frame::make(id, {k, static_cast<std::uint8_t>(k ^ 0xFF)}); }

// Everything waiting on t, in order.
std::vector<Frame> drain(Transport& t) {
  std::vector<Frame> v;
  Frame f;
  while (t.receive(f)) v.push_back(f);
  return v;
}

// A datagram from an unnamed socket straight to a transport's socket file.
void inject(const std::filesystem::path& sock, const void* data, std::size_t n) {
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, sock.c_str(), sizeof a.sun_path - 1);
  ASSERT_EQ(::sendto(fd, data, n, 0, reinterpret_cast<const sockaddr*>(&a), sizeof a), static_cast<ssize_t>(n))
      << std::strerror(errno);
  ::close(fd);
}

TEST_F(BusTest, TwoTransportsExchangeFramesInOrderBothWays) {
  auto a = open(), b = open();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(b->counters().peers, 1u);  // found a when it opened
  for (std::uint8_t k = 0; k < 8; ++k) ASSERT_EQ(a->send(numbered(0x181, k)), SendStatus::kSent);
  EXPECT_EQ(a->counters().peers, 1u);  // read b's hello before sending
  const auto got_b = drain(*b);
  ASSERT_EQ(got_b.size(), 8u);
  for (std::uint8_t k = 0; k < 8; ++k) EXPECT_EQ(got_b[k], numbered(0x181, k)) << int(k);
  for (std::uint8_t k = 0; k < 8; ++k) ASSERT_EQ(b->send(numbered(0x201, k)), SendStatus::kSent);
  const auto got_a = drain(*a);
  ASSERT_EQ(got_a.size(), 8u);
  for (std::uint8_t k = 0; k < 8; ++k) EXPECT_EQ(got_a[k], numbered(0x201, k)) << int(k);
  EXPECT_EQ(a->counters().sent, 8u);
  EXPECT_EQ(a->counters().received, 8u);
  EXPECT_EQ(b->counters().received, 8u);
  EXPECT_EQ(a->name(), spec_);
}

TEST_F(BusTest, ExtendedRtrAndEmptyFramesCrossUnchanged) {
  auto a = open(), b = open();
  Frame ext = Frame::make(0x1ABCDEF0, {1, 2, 3, 4, 5, 6, 7, 8});
  ext.flags = Frame::kExtended;
  Frame rtr;
  rtr.id = 0x7FF;
  rtr.len = 4;
  rtr.flags = Frame::kRtr;
  const Frame empty = Frame::make(0x000, {});
  for (const Frame& f : {ext, rtr, empty}) ASSERT_EQ(a->send(f), SendStatus::kSent);
  const auto got = drain(*b);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], ext);
  EXPECT_EQ(got[1], rtr);
  EXPECT_EQ(got[2], empty);
}

TEST_F(BusTest, AThirdTransportSeesBothAndBothSeeIt) {
  auto a = open(), b = open(), c = open();
  ASSERT_TRUE(a && b && c);
  ASSERT_EQ(a->send(numbered(0x10, 1)), SendStatus::kSent);
  ASSERT_EQ(b->send(numbered(0x20, 2)), SendStatus::kSent);
  ASSERT_EQ(c->send(numbered(0x30, 3)), SendStatus::kSent);
  for (auto* t : {a.get(), b.get(), c.get()}) EXPECT_EQ(t->counters().peers, 2u);
  EXPECT_EQ(drain(*a), (std::vector<Frame>{numbered(0x20, 2), numbered(0x30, 3)}));
  EXPECT_EQ(drain(*b), (std::vector<Frame>{numbered(0x10, 1), numbered(0x30, 3)}));
  EXPECT_EQ(drain(*c), (std::vector<Frame>{numbered(0x10, 1), numbered(0x20, 2)}));
}

TEST_F(BusTest, OwnFramesAreNotReceived) {
  auto a = open();
  ASSERT_EQ(a->send(numbered(0x100, 0)), SendStatus::kSent);  // nobody there: sent, as on an empty wire
  Frame f;
  EXPECT_FALSE(a->receive(f));
  auto b = open();
  ASSERT_EQ(a->send(numbered(0x100, 1)), SendStatus::kSent);
  EXPECT_FALSE(a->receive(f));
  ASSERT_TRUE(b->receive(f));
  EXPECT_EQ(f, numbered(0x100, 1));
  EXPECT_EQ(a->counters().received, 0u);
}

TEST_F(BusTest, FiltersPassMatchingIdsAndCountTheRest) {
  const Filter tpdo1[] = {{0x180, 0x780}};  // 0x180..0x1FF
  auto a = open(), b = open(tpdo1);
  for (std::uint32_t id : {0x181u, 0x201u, 0x1FFu, 0x080u, 0x581u}) ASSERT_EQ(a->send(Frame::make(id, {1})), SendStatus::kSent);
  Frame bus_off;
  bus_off.id = err::kBusOff;
  bus_off.len = 8;
  bus_off.flags = Frame::kError;
  ASSERT_EQ(a->send(bus_off), SendStatus::kSent);  // filters are for data frames
  const auto got = drain(*b);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].id, 0x181u);
  EXPECT_EQ(got[1].id, 0x1FFu);
  EXPECT_TRUE(got[2].is_error());
  EXPECT_EQ(b->counters().filtered, 3u);
  EXPECT_EQ(b->counters().received, 2u);
  EXPECT_EQ(b->counters().error_frames, 1u);
}

TEST_F(BusTest, SeveralFiltersAreOred) {
  const Filter two[] = {{0x181, 0x7FF}, {0x700, 0x780}};
  auto a = open(), b = open(two);
  for (std::uint32_t id : {0x181u, 0x182u, 0x701u, 0x77Fu, 0x000u}) ASSERT_EQ(a->send(Frame::make(id, {})), SendStatus::kSent);
  const auto got = drain(*b);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].id, 0x181u);
  EXPECT_EQ(got[1].id, 0x701u);
  EXPECT_EQ(got[2].id, 0x77Fu);
}

TEST_F(BusTest, ErrorFramesEmulateBusOffAndAreDroppedWhenNotWanted) {
  auto a = open(), b = open(), quiet = open({}, false);
  Frame passive;
  passive.id = err::kController;
  passive.len = 8;
  passive.flags = Frame::kError;
  passive.data[1] = err::kCtrlRxPassive | err::kCtrlTxPassive;
  Frame lost_arbitration;  // not a class the transports deliver
  lost_arbitration.id = err::kLostArbitration;
  lost_arbitration.len = 8;
  lost_arbitration.flags = Frame::kError;
  ASSERT_EQ(a->send(passive), SendStatus::kSent);
  ASSERT_EQ(a->send(lost_arbitration), SendStatus::kSent);
  const auto got = drain(*b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].is_error());
  EXPECT_EQ(got[0].id, err::kController);
  EXPECT_EQ(got[0].data[1], err::kCtrlRxPassive | err::kCtrlTxPassive);
  EXPECT_EQ(b->counters().error_frames, 1u);
  EXPECT_EQ(b->counters().received, 0u);
  EXPECT_TRUE(drain(*quiet).empty());
  EXPECT_EQ(quiet->counters().filtered, 2u);
}

TEST_F(BusTest, MalformedDatagramsAreCountedNeverDelivered) {
  auto b = open();
  const auto socks = sockets();
  ASSERT_EQ(socks.size(), 1u);
  const std::filesystem::path sock = socks[0];
  bus::Record good = bus::encode(Frame::make(0x123, {0xDE, 0xAD}));
  const char text[] = "hello, bus";
  inject(sock, text, sizeof text);
  bus::Record r = good;
  r[0] = 0x00;  // magic
  inject(sock, r.data(), r.size());
  r = good;
  r[1] = 0x20;  // version 2
  inject(sock, r.data(), r.size());
  r = good;
  r[2] = 9;  // len
  inject(sock, r.data(), r.size());
  r = good;
  r[12] = 0xFF;  // a byte past len
  inject(sock, r.data(), r.size());
  r = good;
  r[5] = 0x08;  // id 0x823 without kExtended
  inject(sock, r.data(), r.size());
  std::uint8_t longer[bus::kRecordSize + 4] = {};
  std::memcpy(longer, good.data(), good.size());
  inject(sock, longer, sizeof longer);
  inject(sock, good.data(), good.size() - 1);
  inject(sock, good.data(), good.size());
  std::filesystem::path hello_sock = sock;
  hello_sock.replace_extension(".hello");
  inject(hello_sock, good.data(), good.size());  // a frame where only hellos belong
  const auto got = drain(*b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], Frame::make(0x123, {0xDE, 0xAD}));
  EXPECT_EQ(b->counters().malformed, 9u);
  EXPECT_EQ(b->counters().peers, 0u);  // an unnamed sender is no peer
}

TEST_F(BusTest, APeerThatLeavesIsRemovedWithoutAnError) {
  auto a = open(), b = open(), c = open();
  Frame f;
  EXPECT_FALSE(a->receive(f));  // reads the hellos of b and c
  ASSERT_EQ(a->counters().peers, 2u);
  b.reset();
  EXPECT_EQ(sockets().size(), 2u);  // b unlinked its socket files
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_ / "bus"), std::filesystem::directory_iterator{}), 4);
  ASSERT_EQ(a->send(numbered(0x1, 1)), SendStatus::kSent);
  EXPECT_EQ(a->counters().peers, 1u);
  EXPECT_EQ(a->counters().send_failed, 0u);
  EXPECT_EQ(a->counters().last_errno, 0);
  EXPECT_EQ(drain(*c), std::vector<Frame>{numbered(0x1, 1)});
}

// A peer that bound its sockets with another spelling of the bus's path
// (relative to its own working directory) is found by the scan and then
// heard from under that spelling: it is still one peer, and each frame
// reaches it once (it used to be two peers, every frame sent twice).
TEST_F(BusTest, APeerSpelledRelativelyIsOnePeerAndGetsEachFrameOnce) {
  auto keep = open();  // creates the directory
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir_);
  auto bind_at = [](const char* path) {
    const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path, sizeof addr.sun_path - 1);
    EXPECT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0) << path << ": " << std::strerror(errno);
    return fd;
  };
  const int hello = bind_at("bus/777777-0.hello");
  const int frames = bind_at("bus/777777-0.sock");
  std::filesystem::current_path(cwd);
  auto a = open();  // the scan finds the peer under a's spelling of the path
  ASSERT_EQ(a->counters().peers, 2u);
  // The peer sends a frame from its (relatively named) frame socket.
  sockaddr_un to{};
  to.sun_family = AF_UNIX;
  const bus::Record r = bus::encode(numbered(0x181, 1));
  for (const auto& p : sockets()) {
    if (p.filename() == "777777-0.sock") continue;
    std::strncpy(to.sun_path, p.c_str(), sizeof to.sun_path - 1);
    ASSERT_EQ(::sendto(frames, r.data(), r.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(r.size()));
  }
  EXPECT_EQ(drain(*a), std::vector<Frame>{numbered(0x181, 1)});
  EXPECT_EQ(a->counters().peers, 2u) << "the sender is the peer the scan found";
  ASSERT_EQ(a->send(numbered(0x201, 2)), SendStatus::kSent);
  std::uint8_t buf[32];
  int copies = 0;
  while (::recv(frames, buf, sizeof buf, 0) > 0) ++copies;
  EXPECT_EQ(copies, 1);
  ::close(frames);
  ::close(hello);
}

TEST_F(BusTest, AStaleSocketFileIsRemovedWhenTheBusOpens) {
  auto keep = open();  // creates the directory
  const std::filesystem::path stale = dir_ / "bus" / "999999-0.sock";
  {
    const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, stale.c_str(), sizeof addr.sun_path - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
    ::close(fd);  // as a killed process leaves it
  }
  ASSERT_TRUE(std::filesystem::exists(stale));
  auto a = open();
  EXPECT_FALSE(std::filesystem::exists(stale));
  EXPECT_EQ(a->counters().peers, 1u);
  std::ofstream(dir_ / "bus" / "notes.txt") << "not a socket";
  auto b = open();  // other files are left alone
  EXPECT_TRUE(std::filesystem::exists(dir_ / "bus" / "notes.txt"));
  EXPECT_EQ(b->counters().peers, 2u);
}

// Datagrams a Unix socket's receive queue holds (net.unix.max_dgram_qlen + 1).
int receive_queue_frames() {
  int qlen = 10;
  std::ifstream("/proc/sys/net/unix/max_dgram_qlen") >> qlen;
  return qlen + 1;
}

// Frame k of a long run: k in the first two data bytes, so 65536 differ.
Frame seq(std::uint32_t id, int k) {
  return Frame::make(id, {static_cast<std::uint8_t>(k), static_cast<std::uint8_t>(k >> 8)});
}
std::vector<Frame> run_of(std::uint32_t id, int from, int to) {
  std::vector<Frame> v;
  for (int k = from; k < to; ++k) v.push_back(seq(id, k));
  return v;
}
// "" when got holds seq(id, k) for k in [from, to) exactly once each, in
// order; else the first thing wrong ("frame 6 came 4 times").
std::string run_error(const std::vector<Frame>& got, std::uint32_t id, int from, int to) {
  std::vector<int> times(65536, 0);
  int last = -1;
  std::string order;
  for (const Frame& f : got) {
    const int k = f.data[0] | (f.data[1] << 8);
    if (f.id != id || f.len != 2) return "a frame not of the run (id " + std::to_string(f.id) + ")";
    ++times[static_cast<std::size_t>(k)];
    if (k < last && order.empty()) order = "frame " + std::to_string(k) + " came after frame " + std::to_string(last);
    last = k;
  }
  for (int k = from; k < to; ++k) {
    const int t = times[static_cast<std::size_t>(k)];
    if (t == 0) return "frame " + std::to_string(k) + " never came";
    if (t > 1) return "frame " + std::to_string(k) + " came " + std::to_string(t) + " times";
  }
  if (!order.empty()) return order;
  return got.size() == static_cast<std::size_t>(to - from) ? "" : "frames outside the run";
}
// The frames of got with this id, in the order they came.
std::vector<Frame> with_id(const std::vector<Frame>& got, std::uint32_t id) {
  std::vector<Frame> v;
  for (const Frame& f : got)
    if (f.id == id) v.push_back(f);
  return v;
}

// A member that reads nothing (a stopped stewart-can dump) while two others
// talk: they still get every frame of each other's exactly once and in
// order, and no send is refused. The senders retry a refused frame as the
// drive simulator's transmit queue does; the bus used to refuse (kBusy) a
// frame the idle member's full queue did not take although the other had it,
// so every retry reached the other again: the repeated SDO segments that
// failed the boot with the listener on the bus. The idle member misses
// nothing either: what its queue did not take waits in each sender's backlog
// and goes out as it reads, in order.
TEST_F(BusTest, AMemberThatDoesNotReadChangesNothingForTheOthers) {
  const int queue = receive_queue_frames();
  if (queue > 5000) GTEST_SKIP() << "net.unix.max_dgram_qlen is " << queue - 1 << ": too deep to fill in a unit test";
  auto a = open(), b = open(), idle = open();
  const int n = queue + 100;
  std::vector<Frame> at_a, at_b;
  auto take = [](Transport& t, std::vector<Frame>& into) {
    Frame f;
    while (t.receive(f)) into.push_back(f);
  };
  int refused = 0;
  for (int k = 0; k < n; ++k) {
    for (auto [from, to, id] : {std::tuple{a.get(), b.get(), 0x181u}, std::tuple{b.get(), a.get(), 0x201u}}) {
      SendStatus s = from->send(seq(id, k));
      for (int tries = 0; s == SendStatus::kBusy && tries < 3; ++tries) {
        ++refused;
        take(*to, to == b.get() ? at_b : at_a);  // the next poll
        s = from->send(seq(id, k));
      }
      ASSERT_NE(s, SendStatus::kFailed) << std::strerror(from->counters().last_errno);
    }
    take(*a, at_a);
    take(*b, at_b);
  }
  EXPECT_EQ(refused, 0) << "a member that does not read held back the others' frames";
  EXPECT_EQ(run_error(at_b, 0x181, 0, n), "") << "b: every frame of a's once, in order";
  EXPECT_EQ(run_error(at_a, 0x201, 0, n), "") << "a: every frame of b's once, in order";
  for (const Transport* t : {a.get(), b.get()}) {
    EXPECT_EQ(t->counters().busy, 0u);
    EXPECT_EQ(t->counters().peer_lost, 0u);
    EXPECT_GT(t->counters().peer_waited, 0u) << "the idle member's copies waited";
  }
  // The idle member reads at last: each sender's frames, once, in order,
  // as the senders get to them (here: when they look for frames).
  std::vector<Frame> at_idle;
  for (int round = 0; round < 4 * n && at_idle.size() < 2u * static_cast<std::size_t>(n); ++round) {
    take(*idle, at_idle);
    Frame f;
    EXPECT_FALSE(a->receive(f));
    EXPECT_FALSE(b->receive(f));
  }
  EXPECT_EQ(run_error(with_id(at_idle, 0x181), 0x181, 0, n), "");
  EXPECT_EQ(run_error(with_id(at_idle, 0x201), 0x201, 0, n), "");
  EXPECT_EQ(at_idle.size(), 2u * static_cast<std::size_t>(n));
}

// A member more than a sender's backlog behind loses that sender's oldest
// frames it had not got, counted by the sender (peer_lost); what it gets is
// in order, nothing twice, and the member that reads gets everything.
TEST_F(BusTest, AMemberTooFarBehindLosesItsOldestFramesOnly) {
  const int queue = receive_queue_frames();
  if (queue > 5000) GTEST_SKIP() << "net.unix.max_dgram_qlen is " << queue - 1 << ": too deep to fill in a unit test";
  auto a = open(), b = open(), slow = open();
  const int n = queue + static_cast<int>(bus::kSenderBacklog) + 40;
  std::vector<Frame> at_b;
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(a->send(seq(0x181, k)), SendStatus::kSent) << k;  // never refused, never blocking
    for (const Frame& f : drain(*b)) at_b.push_back(f);
  }
  EXPECT_EQ(run_error(at_b, 0x181, 0, n), "");
  EXPECT_EQ(a->counters().peer_lost, 40u);
  EXPECT_EQ(a->counters().sent, static_cast<std::uint64_t>(n));
  // Its own queue held the first frames; the backlog the last; the 40 in
  // between are the ones it lost.
  std::vector<Frame> at_slow;
  for (int round = 0; round < 2 * n && at_slow.size() < static_cast<std::size_t>(n - 40); ++round) {
    for (const Frame& f : drain(*slow)) at_slow.push_back(f);
    EXPECT_FALSE(a->wait(0));  // the sender, waiting for frames, passes on what it holds
  }
  std::vector<Frame> want = run_of(0x181, 0, queue);
  for (const Frame& f : run_of(0x181, queue + 40, n)) want.push_back(f);
  EXPECT_EQ(at_slow, want);
  // Caught up: the bus carries frames at once again.
  ASSERT_EQ(a->send(seq(0x181, n)), SendStatus::kSent);
  EXPECT_EQ(drain(*slow), std::vector<Frame>{seq(0x181, n)});
  EXPECT_EQ(drain(*b), std::vector<Frame>{seq(0x181, n)});
}

// A sender closed while a member still has frames of its to come (a tool
// that sends and exits, stewartd's last frames at a stop) delivers them
// while that member reads, before it goes.
TEST_F(BusTest, AClosingSenderDeliversWhatItStillHolds) {
  const int queue = receive_queue_frames();
  if (queue > 5000) GTEST_SKIP() << "net.unix.max_dgram_qlen is " << queue - 1 << ": too deep to fill in a unit test";
  auto a = open(), b = open();
  const int n = queue + 50;
  for (int k = 0; k < n; ++k) ASSERT_EQ(a->send(seq(0x181, k)), SendStatus::kSent);
  std::atomic<int> got{0};
  std::vector<Frame> at_b;
  // The reader runs on its own thread (b is used by it alone from here);
  // it gives up after 10 s (a bound for a hung test, not a timing claim).
  std::thread reader([&] {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (got.load() < n && std::chrono::steady_clock::now() < give_up) {
      Frame f;
      while (b->receive(f)) {
        at_b.push_back(f);
        got.store(static_cast<int>(at_b.size()));
      }
      b->wait(1'000'000);
    }
  });
  while (got.load() < queue) std::this_thread::yield();  // the reader is reading
  a.reset();
  reader.join();
  EXPECT_EQ(run_error(at_b, 0x181, 0, n), "");
}

TEST_F(BusTest, AHelloThatMetAFullQueueIsSentAgain) {
  const int queue = receive_queue_frames();
  if (queue + 3 > 32) GTEST_SKIP() << "net.unix.max_dgram_qlen is " << queue - 1 << ": more hellos fit than the peer table holds";
  const auto n = static_cast<std::uint32_t>(queue + 3);
  auto b = open();
  std::vector<std::unique_ptr<Transport>> others;
  for (std::uint32_t i = 0; i < n; ++i) others.push_back(open());  // b reads none of their hellos yet
  EXPECT_EQ(others.back()->counters().peers, n);
  Frame f;
  EXPECT_FALSE(b->receive(f));  // reads the hellos that fitted in its queue
  EXPECT_EQ(b->counters().peers, static_cast<std::uint32_t>(queue));
  for (auto& t : others) EXPECT_FALSE(t->receive(f));  // those that did not fit say hello again
  ASSERT_EQ(b->send(numbered(0x20, 1)), SendStatus::kSent);
  EXPECT_EQ(b->counters().peers, n);
  for (auto& t : others) EXPECT_EQ(drain(*t), std::vector<Frame>{numbered(0x20, 1)});
}

TEST_F(BusTest, ATransportThatOnlySendsReachesPeersThatCameLater) {
  auto sender = open();
  auto later = open();
  ASSERT_EQ(sender->send(numbered(0x30, 3)), SendStatus::kSent);  // no receive() in between
  EXPECT_EQ(drain(*later), std::vector<Frame>{numbered(0x30, 3)});
}

TEST_F(BusTest, WaitReportsAWaitingFrame) {
  auto a = open(), b = open();
  EXPECT_FALSE(b->wait(0));
  EXPECT_FALSE(b->wait(1'000'000));  // 1 ms, nothing there
  ASSERT_EQ(a->send(numbered(0x5, 5)), SendStatus::kSent);
  EXPECT_TRUE(b->wait(10'000'000'000));  // returns at once: the frame is waiting
  Frame f;
  EXPECT_TRUE(b->receive(f));
  EXPECT_GE(b->fd(), 0);
}

TEST_F(BusTest, InvalidFramesAreRefused) {
  auto a = open(), b = open();
  Frame f = Frame::make(0x800, {});  // 11-bit id out of range
  EXPECT_EQ(a->send(f), SendStatus::kFailed);
  EXPECT_EQ(a->counters().last_errno, EINVAL);
  f = Frame::make(0x100, {});
  f.len = 9;
  EXPECT_EQ(a->send(f), SendStatus::kFailed);
  EXPECT_EQ(a->counters().send_failed, 2u);
  Frame none;
  EXPECT_FALSE(b->receive(none));
}

TEST_F(BusTest, ThePeerTableHasAFixedCapacity) {
  std::vector<std::unique_ptr<Transport>> many;
  for (int i = 0; i < 34; ++i) many.push_back(open());
  EXPECT_EQ(many.back()->counters().peers, 32u);
  EXPECT_EQ(many.back()->counters().peer_overflow, 1u);
}

TEST_F(BusTest, OpenErrorsNameTheBusAndTheReason) {
  OpenResult r = open_transport("udp:");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("no directory after 'udp:'"), std::string::npos) << r.error;
  std::ofstream(dir_ / "file") << "x";
  r = open_transport("udp:" + (dir_ / "file").string());
  EXPECT_NE(r.error.find("is not a directory"), std::string::npos) << r.error;
  r = open_transport("udp:" + (dir_ / std::string(120, 'd')).string());
  EXPECT_NE(r.error.find("a Unix socket address holds"), std::string::npos) << r.error;
  r = open_transport("tcp:1.2.3.4");
  EXPECT_NE(r.error.find("unknown CAN transport 'tcp'"), std::string::npos) << r.error;
  r = open_transport("");
  EXPECT_NE(r.error.find("empty CAN bus name"), std::string::npos) << r.error;
  r = open_transport("socketcan:");
  EXPECT_NE(r.error.find("no interface name"), std::string::npos) << r.error;
}

TEST_F(BusTest, MissingParentDirectoriesAreCreated) {
  OpenResult r = open_transport("udp:" + (dir_ / "a" / "b" / "bus").string() + "/");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(std::filesystem::is_directory(dir_ / "a" / "b" / "bus"));
}

// The record format.
TEST(BusRecord, RoundTripsEveryKindOfFrame) {
  Frame ext = Frame::make(0x1FFFFFFF, {0, 1, 2, 3, 4, 5, 6, 7});
  ext.flags = Frame::kExtended;
  Frame rtr;
  rtr.id = 0x123;
  rtr.len = 8;
  rtr.flags = Frame::kRtr;
  Frame error;
  error.id = err::kBusOff | err::kController;
  error.len = 8;
  error.flags = Frame::kError;
  error.data[1] = err::kCtrlTxPassive;
  for (const Frame& f : {Frame::make(0, {}), Frame::make(0x7FF, {0xFF}), ext, rtr, error}) {
    const bus::Record r = bus::encode(f);
    Frame back;
    ASSERT_EQ(bus::decode(r.data(), r.size(), back), bus::Decoded::kFrame);
    EXPECT_EQ(back, f);
    EXPECT_EQ(back.data, f.data);
  }
  const bus::Record r = bus::encode(Frame::make(0x321, {0xAB, 0xCD}));
  EXPECT_EQ(r, (bus::Record{0x5C, 0x10, 2, 0, 0x21, 0x03, 0, 0, 0xAB, 0xCD, 0, 0, 0, 0, 0, 0}));
  const bus::Record hello = bus::encode_hello();
  Frame unused;
  EXPECT_EQ(bus::decode(hello.data(), hello.size(), unused), bus::Decoded::kHello);
}

TEST(BusRecord, RejectsWhatIsNotCanonical) {
  Frame out;
  bus::Record r = bus::encode(Frame::make(0x100, {1}));
  r[3] = 0x08;  // unknown flag
  EXPECT_EQ(bus::decode(r.data(), r.size(), out), bus::Decoded::kMalformed);
  r = bus::encode(Frame::make(0x100, {1}));
  r[1] = 0x12;  // unknown kind
  EXPECT_EQ(bus::decode(r.data(), r.size(), out), bus::Decoded::kMalformed);
  r = bus::encode_hello();
  r[4] = 1;
  EXPECT_EQ(bus::decode(r.data(), r.size(), out), bus::Decoded::kMalformed);
  Frame too_wide;
  too_wide.id = 0x20000000;
  too_wide.flags = Frame::kExtended;
  EXPECT_FALSE(bus::valid(too_wide));
}

}  // namespace
}  // namespace stewart::can::test
