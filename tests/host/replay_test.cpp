// The replay window's edge cases: first packet, duplicates, the window's
// edge, reordering inside it, large jumps, size 1 and the maximum size.
#include <gtest/gtest.h>

#include "stewart/host/replay.hpp"

namespace stewart::host {
namespace {

bool accept(ReplayWindow& w, std::uint64_t s) {
  if (!w.check(s)) return false;
  w.update(s);
  return true;
}

TEST(ReplayWindow, AcceptsEachNumberOnce) {
  ReplayWindow w(64);
  EXPECT_TRUE(accept(w, 100));
  EXPECT_FALSE(accept(w, 100));
  EXPECT_TRUE(accept(w, 101));
  EXPECT_FALSE(accept(w, 101));
  EXPECT_FALSE(accept(w, 100));
}

TEST(ReplayWindow, ReorderedInsideTheWindowOnceThenNever) {
  ReplayWindow w(64);
  EXPECT_TRUE(accept(w, 1000));
  EXPECT_TRUE(accept(w, 1005));
  EXPECT_TRUE(accept(w, 1003));
  EXPECT_FALSE(accept(w, 1003));
  EXPECT_TRUE(accept(w, 1001));
  EXPECT_FALSE(accept(w, 1005));
}

TEST(ReplayWindow, EdgeOfTheWindow) {
  ReplayWindow w(64);
  EXPECT_TRUE(accept(w, 200));
  EXPECT_TRUE(w.check(200 - 63));   // the oldest number the window still knows
  EXPECT_FALSE(w.check(200 - 64));  // too old to tell: refused
  EXPECT_TRUE(accept(w, 137));
  EXPECT_FALSE(accept(w, 137));
  EXPECT_TRUE(accept(w, 201));
  EXPECT_FALSE(w.check(137));  // slid out
}

TEST(ReplayWindow, CheckDoesNotMoveTheWindow) {
  ReplayWindow w(16);
  EXPECT_TRUE(accept(w, 10));
  EXPECT_TRUE(w.check(1'000'000));  // a forged packet is only checked, never recorded
  EXPECT_TRUE(accept(w, 11));
  EXPECT_EQ(w.newest(), 11u);
}

TEST(ReplayWindow, LargeJumpForgetsEverythingBehind) {
  ReplayWindow w(1024);
  for (std::uint64_t s = 1; s <= 1024; ++s) EXPECT_TRUE(accept(w, s));
  EXPECT_TRUE(accept(w, 1'000'000));
  EXPECT_FALSE(w.check(1024));
  EXPECT_TRUE(accept(w, 1'000'000 - 1023));
  EXPECT_FALSE(accept(w, 1'000'000 - 1023));
  // Bits reused modulo the size were cleared when the window slid.
  EXPECT_TRUE(accept(w, 1'000'000 - 1));
}

TEST(ReplayWindow, SizeOneAcceptsOnlyIncreasing) {
  ReplayWindow w(1);
  EXPECT_TRUE(accept(w, 5));
  EXPECT_FALSE(accept(w, 4));
  EXPECT_FALSE(accept(w, 5));
  EXPECT_TRUE(accept(w, 7));
}

TEST(ReplayWindow, ZeroAndTheLargestNumber) {
  ReplayWindow w(64);
  EXPECT_TRUE(accept(w, 0));
  EXPECT_FALSE(accept(w, 0));
  EXPECT_TRUE(accept(w, ~std::uint64_t{0}));
  EXPECT_FALSE(accept(w, ~std::uint64_t{0}));
  EXPECT_FALSE(w.check(0));
}

TEST(ReplayWindow, SizeIsClamped) {
  EXPECT_EQ(ReplayWindow(0).size(), 1u);
  EXPECT_EQ(ReplayWindow(5000).size(), ReplayWindow::kMaxSize);
}

}  // namespace
}  // namespace stewart::host
