// Single-thread semantics of the log ring: capacity, order, drop counting,
// and the sequence numbers the producer stamps.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "stewart/runtime/log_ring.hpp"

namespace stewart::runtime {
namespace {

LogRecord record(double t) {
  LogRecord r;
  r.t = t;
  r.cycle_us = t * 2.0;
  r.sequence = 999999;  // the ring must overwrite it
  return r;
}

TEST(LogRing, CapacityIsRoundedUpToAPowerOfTwo) {
  EXPECT_EQ(LogRing(8).capacity(), 8u);
  EXPECT_EQ(LogRing(9).capacity(), 16u);
  EXPECT_EQ(LogRing(0).capacity(), 2u);
  EXPECT_EQ(LogRing(65536).capacity(), 65536u);
}

TEST(LogRing, EmptyPopReturnsFalse) {
  LogRing ring(4);
  LogRecord out;
  EXPECT_FALSE(ring.pop(out));
  EXPECT_EQ(ring.size(), 0u);
}

TEST(LogRing, FullRingDropsAndCountsKeepingTheOldest) {
  LogRing ring(8);
  int accepted = 0;
  for (int i = 0; i < 20; ++i) accepted += ring.try_push(record(i)) ? 1 : 0;
  EXPECT_EQ(accepted, 8);
  EXPECT_EQ(ring.pushed(), 8u);
  EXPECT_EQ(ring.dropped(), 12u);
  EXPECT_EQ(ring.size(), 8u);
  LogRecord out;
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(ring.pop(out));
    EXPECT_EQ(out.t, i);  // the stored ones are the first eight, in order
    EXPECT_EQ(out.sequence, static_cast<std::uint64_t>(i));
  }
  EXPECT_FALSE(ring.pop(out));
}

TEST(LogRing, SequenceCountsDropsSoGapsShowThem) {
  LogRing ring(4);
  for (int i = 0; i < 6; ++i) ring.try_push(record(i));  // 0..3 stored, 4, 5 dropped
  LogRecord out;
  ASSERT_TRUE(ring.pop(out));
  ASSERT_TRUE(ring.pop(out));
  ring.try_push(record(6));  // sequence 6
  std::vector<std::uint64_t> seqs;
  while (ring.pop(out)) seqs.push_back(out.sequence);
  EXPECT_EQ(seqs, (std::vector<std::uint64_t>{2, 3, 6}));
  EXPECT_EQ(ring.pushed() + ring.dropped(), 7u);
}

TEST(LogRing, WrapsAroundManyTimesInOrder) {
  LogRing ring(16);
  std::array<LogRecord, 5> batch;
  std::uint64_t expect = 0;
  for (int round = 0; round < 1000; ++round) {
    for (int k = 0; k < 7; ++k) ASSERT_TRUE(ring.try_push(record(round * 7 + k)));
    std::size_t got = 0;
    while (std::size_t n = ring.pop_batch(batch)) {
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(batch[i].sequence, expect);
        EXPECT_EQ(batch[i].t, static_cast<double>(expect));
        EXPECT_EQ(batch[i].cycle_us, 2.0 * static_cast<double>(expect));
        ++expect;
      }
      got += n;
    }
    ASSERT_EQ(got, 7u);
  }
  EXPECT_EQ(ring.dropped(), 0u);
}

TEST(LogRing, PopBatchTakesAtMostWhatIsThere) {
  LogRing ring(8);
  for (int i = 0; i < 3; ++i) ring.try_push(record(i));
  std::array<LogRecord, 8> out;
  EXPECT_EQ(ring.pop_batch(out), 3u);
  EXPECT_EQ(ring.pop_batch(out), 0u);
  EXPECT_EQ(ring.pop_batch(std::span<LogRecord>()), 0u);
}

}  // namespace
}  // namespace stewart::runtime
