// MonotonicClock: sleeps end at or after the absolute deadline, also when
// signals interrupt the sleep.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/time.h>

#include <atomic>

#include "stewart/runtime/monotonic.hpp"

namespace {

using stewart::runtime::MonotonicClock;

TEST(MonotonicClock, NeverWakesBeforeTheDeadline) {
  MonotonicClock clock;
  const std::int64_t offsets_ns[] = {1, 1000, 50'000, 250'000, 1'000'000, 3'000'000};
  for (int round = 0; round < 20; ++round) {
    for (const auto off : offsets_ns) {
      const std::int64_t deadline = clock.now_ns() + off;
      clock.sleep_until(deadline);
      EXPECT_GE(clock.now_ns(), deadline) << "offset " << off << " ns";
    }
  }
}

TEST(MonotonicClock, PastDeadlineReturnsAtOnce) {
  MonotonicClock clock;
  const std::int64_t t0 = clock.now_ns();
  clock.sleep_until(t0 - 1'000'000'000);
  clock.sleep_until(0);
  EXPECT_LT(clock.now_ns() - t0, 50'000'000);
}

TEST(MonotonicClock, IsMonotonic) {
  MonotonicClock clock;
  std::int64_t last = clock.now_ns();
  for (int i = 0; i < 100000; ++i) {
    const std::int64_t t = clock.now_ns();
    ASSERT_GE(t, last);
    last = t;
  }
}

std::atomic<int> g_signals{0};
void on_alarm(int) { g_signals.fetch_add(1); }

TEST(MonotonicClock, SignalsDoNotCutTheSleepShort) {
  // No SA_RESTART: clock_nanosleep returns EINTR on every signal.
  struct sigaction sa {};
  sa.sa_handler = on_alarm;
  sigemptyset(&sa.sa_mask);
  struct sigaction old {};
  ASSERT_EQ(sigaction(SIGALRM, &sa, &old), 0);
  itimerval every{{0, 500}, {0, 500}};
  ASSERT_EQ(setitimer(ITIMER_REAL, &every, nullptr), 0);

  MonotonicClock clock;
  const std::int64_t deadline = clock.now_ns() + 30'000'000;
  clock.sleep_until(deadline);
  const std::int64_t woke = clock.now_ns();

  itimerval off{};
  setitimer(ITIMER_REAL, &off, nullptr);
  sigaction(SIGALRM, &old, nullptr);
  EXPECT_GT(g_signals.load(), 3) << "the signals did not interrupt the sleep: the test proves nothing";
  EXPECT_GE(woke, deadline);
}

}  // namespace
