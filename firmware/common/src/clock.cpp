#include "stewart/common/clock.hpp"

#include <cerrno>
#include <ctime>

namespace stewart {

namespace {
constexpr std::int64_t kNsPerS = 1'000'000'000;
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void sleep_until_monotonic_ns(std::int64_t deadline_ns) noexcept {
  if (deadline_ns < 0) return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerS);
  // An absolute sleep can simply be restarted after a signal: the deadline
  // does not move, unlike a relative sleep's remainder.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace stewart
