// The loop's time base on real hardware: stewart/common/clock.hpp's
// CLOCK_MONOTONIC as a hal::Clock; the loop advances its next-wake time by
// one period (after ros2_control's sleeping policies), the sleep is to an
// absolute deadline.
#pragma once

#include <cstdint>

#include "stewart/common/clock.hpp"
#include "stewart/hal/actuators.hpp"

namespace stewart::runtime {

class MonotonicClock final : public hal::Clock {
 public:
  std::int64_t now_ns() noexcept override { return monotonic_ns(); }
  void sleep_until(std::int64_t deadline_ns) noexcept override { sleep_until_monotonic_ns(deadline_ns); }
};

}  // namespace stewart::runtime
