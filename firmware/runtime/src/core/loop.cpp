// The fixed-rate loop (see loop.hpp).
#include "stewart/runtime/loop.hpp"

#include <cmath>

#include "stewart/runtime/monotonic.hpp"

namespace stewart::runtime {

Loop::Loop(Runtime& rt, hal::Clock& clock, const RuntimeConfig& cfg, CycleObserver* observer, Maintenance* maintenance) noexcept
    : rt_(rt),
      clock_(clock),
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / cfg.loop.rate_hz))),
      overrun_limit_(cfg.watchdog.overrun_consecutive),
      overrun_fault_ns_(static_cast<std::int64_t>(cfg.watchdog.overrun_max_periods * 1e9 / cfg.loop.rate_hz)),
      observer_(observer),
      maintenance_(maintenance) {}

const LoopStats& Loop::run(std::atomic<bool>& stop, std::uint64_t max_cycles) noexcept {
  std::int64_t deadline = clock_.now_ns();
  bool park_requested = false;
  for (;;) {
    const std::int64_t w0 = monotonic_ns();
    rt_.cycle(deadline);
    const double work_us = static_cast<double>(monotonic_ns() - w0) * 1e-3;
    if (work_us > stats_.worst_cycle_us) stats_.worst_cycle_us = work_us;
    ++stats_.cycles;
    rt_.note_timing(work_us, static_cast<std::uint32_t>(stats_.overruns));
    if (observer_ != nullptr) observer_->on_cycle(rt_, rt_.record());

    if (stop.load(std::memory_order_acquire) && !park_requested) {
      // SIGINT/SIGTERM: park first, then leave.
      rt_.post(OperatorCommand::kPark);
      park_requested = true;
    }
    // Leave only at rest: parked, or holding after the drives' own stop.
    const bool at_rest = rt_.at_rest();
    if (park_requested && at_rest) break;
    if (rt_.script_done() && at_rest) break;
    if (max_cycles != 0 && stats_.cycles >= max_cycles) break;
    if (maintenance_ != nullptr && !park_requested && !stop.load(std::memory_order_acquire) && maintenance_->wanted(rt_)) {
      maintenance_->run(rt_);
      ++stats_.maintenance_windows;
      stats_.consecutive = 0;
      deadline = clock_.now_ns();  // the grid starts afresh: the window is no overrun
      continue;
    }

    // Next deadline on the fixed grid; a late cycle skips the deadlines it missed.
    deadline += period_ns_;
    const std::int64_t now = clock_.now_ns();
    if (now > deadline) {
      const std::int64_t late = now - deadline;
      ++stats_.overruns;
      ++stats_.consecutive;
      if (late > stats_.worst_overrun_ns) stats_.worst_overrun_ns = late;
      const std::int64_t skipped = late / period_ns_ + 1;
      stats_.missed_deadlines += static_cast<std::uint64_t>(skipped);
      deadline += skipped * period_ns_;
      if (stats_.consecutive >= overrun_limit_ || late > overrun_fault_ns_)
        rt_.raise(Fault::kLoopOverrun, -1, static_cast<std::uint32_t>(late / 1000), now);
    } else {
      stats_.consecutive = 0;
    }
    clock_.sleep_until(deadline);
  }
  return stats_;
}

}  // namespace stewart::runtime
