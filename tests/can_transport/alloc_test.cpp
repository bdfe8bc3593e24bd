// The cyclic path allocates nothing: 10 000 send/receive pairs on the
// user-space bus, error frames and filtered frames included, with a member
// that never reads (its frames wait in the senders' backlogs, then are lost).
#include <gtest/gtest.h>

#include "bus_fixture.hpp"
#include "support/alloc_counter.hpp"

namespace stewart::can::test {
namespace {

TEST_F(BusTest, TenThousandSendReceivePairsAllocateNothing) {
  const Filter filters[] = {{0x180, 0x780}, {0x080, 0x7FF}};
  auto a = open(), b = open(filters), idle = open();  // (idle closes first: nothing lingers for it)
  ASSERT_TRUE(a && b && idle);
  Frame bus_off;
  bus_off.id = err::kBusOff;
  bus_off.len = 8;
  bus_off.flags = Frame::kError;
  Frame out;
  const long long before = stewart::test::allocations();
  int received = 0;
  for (int i = 0; i < 10'000; ++i) {
    const Frame f = Frame::make(0x181 + static_cast<std::uint32_t>(i % 4), {static_cast<std::uint8_t>(i), 2, 3, 4});
    if (a->send(f) != SendStatus::kSent) break;
    if (i % 100 == 0) {
      (void)a->send(Frame::make(0x601, {}));  // filtered at b
      (void)a->send(bus_off);
      (void)b->wait(0);
    }
    while (b->receive(out)) ++received;
    (void)b->send(Frame::make(0x081, {}));  // and back
    (void)a->receive(out);
  }
  const long long allocated = stewart::test::allocations() - before;
  EXPECT_EQ(allocated, 0);
  EXPECT_EQ(received, 10'000 + 100);
  EXPECT_EQ(b->counters().filtered, 100u);
  EXPECT_EQ(a->counters().received, 10'000u);
  EXPECT_GT(a->counters().peer_lost, 0u) << "the idle member fell behind the backlog";
  std::printf("10000 send/receive pairs: %lld allocations\n", allocated);
}

}  // namespace
}  // namespace stewart::can::test
