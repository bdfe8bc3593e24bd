// The one wrapper of CLOCK_MONOTONIC: the time every part of the firmware
// and its tools stamps and waits on (the control loop, the simulated plant's
// wall-clock pacing, the CAN master's timeouts, the drive simulator, the host
// client). Absolute-deadline sleeps (clock_nanosleep TIMER_ABSTIME), so a late
// wake-up never shifts the following deadlines.
#pragma once

#include <cstdint>

namespace stewart {

// CLOCK_MONOTONIC in nanoseconds.
std::int64_t monotonic_ns() noexcept;

// Sleeps until the absolute CLOCK_MONOTONIC time deadline_ns [ns]. Returns at
// or after the deadline, never before: a signal (EINTR) resumes the same
// absolute sleep. A deadline in the past returns at once.
void sleep_until_monotonic_ns(std::int64_t deadline_ns) noexcept;

}  // namespace stewart
