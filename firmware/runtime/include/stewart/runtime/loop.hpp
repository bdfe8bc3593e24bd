// The fixed-rate loop around Runtime::cycle(): absolute deadlines on the HAL
// Clock (clock_nanosleep(TIMER_ABSTIME) on hardware, simulated time in the
// sim backend), overruns counted with their size, and the loop watchdog: N
// consecutive overruns, or one longer than a configured multiple of the
// period, latch kLoopOverrun.
#pragma once

#include <atomic>
#include <cstdint>

#include "stewart/hal/actuators.hpp"
#include "stewart/runtime/runtime.hpp"

namespace stewart::runtime {

// Called once per cycle from the loop thread, after the cycle: must be
// allocation-free and non-blocking (push a log record, kick a watchdog).
class CycleObserver {
 public:
  virtual ~CycleObserver() = default;
  virtual void on_cycle(const Runtime& rt, const LogRecord& rec) noexcept = 0;
};

// A maintenance window: work that takes the drives off the runtime for a
// while (the holding-brake test at a park), run on the loop's thread between
// two cycles, off the cyclic path (it may allocate, block on SDO, write
// files). wanted() is asked after every cycle (allocation-free, non-
// blocking); run() keeps the backend's contracts itself (a command every
// cycle while the drives are enabled), and the watchdogs, the log and the
// telemetry fed. The loop then starts its deadlines afresh: the window's
// time is no overrun.
class Maintenance {
 public:
  virtual ~Maintenance() = default;
  virtual bool wanted(const Runtime& rt) noexcept = 0;
  virtual void run(Runtime& rt) = 0;
};

struct LoopStats {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;            // cycles that finished after the next deadline
  std::uint64_t missed_deadlines = 0;    // deadlines skipped because of overruns
  std::int64_t worst_overrun_ns = 0;
  std::uint32_t consecutive = 0;         // current run of overruns
  double worst_cycle_us = 0.0;           // longest cycle's work [µs], measured on CLOCK_MONOTONIC
  std::uint64_t maintenance_windows = 0;  // Maintenance::run() calls
};

class Loop {
 public:
  Loop(Runtime& rt, hal::Clock& clock, const RuntimeConfig& cfg, CycleObserver* observer = nullptr,
       Maintenance* maintenance = nullptr) noexcept;

  // Runs cycles until `stop` is set and the platform is parked (a stop
  // request parks first), the scripted run is done, or `max_cycles` cycles
  // have run (0 = no limit). Returns the stats.
  const LoopStats& run(std::atomic<bool>& stop, std::uint64_t max_cycles = 0) noexcept;

  const LoopStats& stats() const noexcept { return stats_; }

 private:
  Runtime& rt_;
  hal::Clock& clock_;
  std::int64_t period_ns_;
  std::uint32_t overrun_limit_;
  std::int64_t overrun_fault_ns_;
  CycleObserver* observer_;
  Maintenance* maintenance_;
  LoopStats stats_;
};

}  // namespace stewart::runtime
