// The loop's time base on real hardware: CLOCK_MONOTONIC, and absolute-deadline
// sleeps (clock_nanosleep TIMER_ABSTIME), so a late wake-up never shifts the
// following deadlines (the loop advances its next-wake time by one period,
// after ros2_control's sleeping policies).
#pragma once

#include <cstdint>

#include "stewart/hal/actuators.hpp"

namespace stewart::runtime {

// CLOCK_MONOTONIC in nanoseconds.
std::int64_t monotonic_ns() noexcept;

// Sleeps until the absolute CLOCK_MONOTONIC time deadline_ns [ns]. Returns at
// or after the deadline, never before: a signal (EINTR) resumes the same
// absolute sleep. A deadline in the past returns at once.
void sleep_until_monotonic_ns(std::int64_t deadline_ns) noexcept;

class MonotonicClock final : public hal::Clock {
 public:
  std::int64_t now_ns() noexcept override { return monotonic_ns(); }
  void sleep_until(std::int64_t deadline_ns) noexcept override { sleep_until_monotonic_ns(deadline_ns); }
};

}  // namespace stewart::runtime
