// Wake-up latency of this machine, measured the way the control loop sleeps:
// a bare loop on absolute CLOCK_MONOTONIC deadlines, latency = actual wake -
// deadline (what cyclictest measures). stewartd --measure-latency runs it
// before a platform is connected, to tell whether a rate is safe here.
#pragma once

#include <cstdint>
#include <string>

namespace stewart::runtime {

struct LatencyStats {
  bool ok = false;
  std::string error;          // why not, when !ok (bad arguments, priority refused)
  double rate_hz = 0.0;       // requested loop rate
  std::uint64_t cycles = 0;   // wake-ups measured
  std::uint64_t missed = 0;   // deadlines skipped because a wake-up came more than one period late
  int priority = 0;           // SCHED_FIFO priority the loop ran at; 0 = unchanged
  double min_us = 0.0;        // wake-up latency [us]
  double avg_us = 0.0;
  double p99_us = 0.0;        // 99th percentile (nearest rank)
  double max_us = 0.0;
};

// Runs `cycles` wake-ups at rate_hz on the calling thread. priority 1..99
// switches the thread to SCHED_FIFO for the measurement (restored after);
// 0 leaves scheduling alone. Allocates its sample buffer before the loop.
LatencyStats measure_latency(double rate_hz, std::uint64_t cycles, int priority /*0 = don't change*/);

// Exactly one line, no newline: "latency_us min=2.1 avg=4.3 p99=9.8 max=31.0".
// When !stats.ok: "latency_us error=<text>".
std::string format_latency(const LatencyStats& stats);

}  // namespace stewart::runtime
