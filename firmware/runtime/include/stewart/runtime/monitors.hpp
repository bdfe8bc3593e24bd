// Watchdogs on the loop's own behaviour, which no check of a single sample
// can see: a leg that does not follow its reference (following error: a
// seized leg, a brake that did not release) and a leg whose commanded force
// is in a limit cycle (oscillation: a destabilised loop, e.g. a drive whose
// torque scaling is wrong, or too much delay for the gains). Runtime::cycle
// feeds them once per cycle, after the forces are final, while it drives the
// legs (ENGAGING once the drives are enabled, ENGAGED, PARKING, SAFE_STOP);
// any other cycle resets them, and so does an engage.
//
// Both latch a hard fault that goes to FAULT_HOLD (the drives' own quick
// stop, Runtime::controllable()): after either the loop itself cannot be
// trusted to bring the platform to rest. An unstable loop would go on
// oscillating through a safe stop's closed-loop deceleration, and a seized
// leg cannot follow the synchronised path of a safe stop.
//
// Following error ([watchdog] following_error, following_time): a leg whose
// |dq| (the runtime's dq of the cycle, the one its log record holds: the
// reference leg length minus the measured one) stays above following_error
// for longer than following_time. The code is |dq| in µm when it trips.
// Defaults: following_error = 10 mm + 1 m/s x the feedback delay (the
// runtime's dq of a leg moving at 1 m/s lags by d periods of delayed
// feedback), following_time = max(0.1 s, 50 + d periods). The tuned law
// tracks the paper trajectory within ~0.5 mm (3–8 mm with payload 1.6 and
// the delays of today's law); a 50 ms loop stall, the worst ordinary
// transient in the fault matrix, gives 19 mm for about 20 ms. A leg seized
// at full speed trips ~0.13 s after it seized (10 mm at 0.3–0.5 m/s, then
// following_time).
//
// Oscillation ([watchdog] oscillation_force, oscillation_min_hz,
// oscillation_time): a turning-point counter with hysteresis on each leg's
// commanded force. A reversal is counted when the force has come back from
// its running extreme by at least 2 x oscillation_force (a swing whose
// amplitude, half its peak-to-peak, reaches oscillation_force); the leg is
// in a limit cycle once reversals follow each other, none more than
// 1 / (2 oscillation_min_hz) after the last, for oscillation_time and at
// least kMinReversals of them (4 periods). The code is the chain's mean
// swing amplitude [N] in its low 16 bits and its frequency [Hz] in the high
// 16. Why this measure and not the RMS of the cycle-to-cycle change:
//   - sensor noise: 2 µm of position noise gives force steps of ~40–500 N RMS
//     per cycle; white force noise of 500 N RMS (a swing of 4 kN is 11 of its
//     standard deviations) never moves the force back by 4 kN, whereas it
//     reverses the sign of the cycle-to-cycle change on more than half the
//     cycles, more often than a real limit cycle does (~22 % of the cycles
//     at 111 Hz and 1 kHz): "reversing on most cycles" would trip on noise.
//   - a smooth force (engage, the trajectory, a safe stop's deceleration)
//     reverses at the motion's frequency, a few hertz at most: the reference
//     limiter's jerk limit (500 m/s^3) keeps a reference-driven force of
//     2 kN amplitude below ~12 Hz; a step to the force limit, a corner of the
//     trajectory or a force at its limit are one or two reversals, and their
//     ringing dies out within a few (at most 0.07 s of chain in every
//     ordinary run measured, at any amplitude down to 250 N).
//   - the RMS of the cycle-to-cycle change weighs frequency (a 5 kN cycle at
//     50 Hz has the cycle-to-cycle RMS of 1.1 kN at 1 kHz) and a single step
//     to the limit raises a 0.2 s window's RMS to 1.2–2.4 kN; the swing
//     amplitude does neither.
// How fast: oscillation_time after the first reversal of full amplitude, or
// 4 periods if that is longer. The limit cycles of today's default law, with
// too much gain or delay, are at rate / (3..5) without delay, rate / (8..11)
// with one cycle, rate / 20 with three (111 Hz at 1 kHz with one cycle, the
// CAN backend's), with swings of 5–17 kN: a chain starts within 10–30 ms of
// the onset and trips oscillation_time later. Defaults: oscillation_force =
// 2 kN (or the force limit, if lower), oscillation_min_hz = min(20 Hz, rate / (10 (d + 1))) (half the
// slowest limit cycle measured; not above 20 Hz, where a reference-driven
// force cannot swing by 2 kN), oscillation_time = 0.2 s.
//
// All of it is allocation-, lock- and throw-free, O(1) per leg and cycle.
#pragma once

#include <array>
#include <cstdint>

#include "stewart/model/types.hpp"
#include "stewart/runtime/config.hpp"
#include "stewart/runtime/faults.hpp"

namespace stewart::runtime {

// What a monitor latched this cycle (fault kNone: nothing).
struct MonitorTrip {
  Fault fault = Fault::kNone;
  int leg = -1;
  std::uint32_t code = 0;
  explicit operator bool() const noexcept { return fault != Fault::kNone; }
};

class FollowingErrorMonitor {
 public:
  FollowingErrorMonitor(double error, double time) noexcept;
  void reset() noexcept;
  // dq: each leg's reference minus measured length [m], at loop time now_ns.
  MonitorTrip update(const LegVec& dq, std::int64_t now_ns) noexcept;

 private:
  double error_;
  std::int64_t time_ns_;
  std::array<std::int64_t, kLegs> since_ns_{};  // first cycle above; -1 = within
};

class OscillationMonitor {
 public:
  static constexpr int kMinReversals = 8;  // 4 periods

  OscillationMonitor(double force, double min_hz, double time) noexcept;
  void reset() noexcept;
  // force: each leg's commanded force this cycle [N], at loop time now_ns.
  MonitorTrip update(const LegVec& force, std::int64_t now_ns) noexcept;

 private:
  struct Leg {
    bool started = false;
    int dir = 0;        // +1 rising (hi is the running peak), -1 falling (lo the running trough), 0 no swing yet
    double hi = 0.0;    // running maximum since the last trough
    double lo = 0.0;    // running minimum since the last peak
    int reversals = 0;  // in the current chain; 0 = no chain
    std::int64_t chain_start_ns = 0;
    std::int64_t last_ns = 0;  // the chain's last reversal
    double swing_sum = 0.0;    // peak-to-peak of the chain's swings, summed [N]
  };
  double swing_;              // 2 x oscillation_force: the hysteresis [N]
  std::int64_t max_gap_ns_;   // 1 / (2 oscillation_min_hz)
  std::int64_t time_ns_;
  std::array<Leg, kLegs> leg_{};
};

// Both monitors, as the runtime runs them.
class Monitors {
 public:
  explicit Monitors(const WatchdogConfig& w) noexcept;
  void reset() noexcept;
  // Once per cycle, after the forces are final. driving: the runtime wrote
  // forces this cycle; any other cycle resets both monitors.
  MonitorTrip update(bool driving, const LegVec& dq, const LegVec& force, std::int64_t now_ns) noexcept;

 private:
  FollowingErrorMonitor following_;
  OscillationMonitor oscillation_;
};

}  // namespace stewart::runtime
