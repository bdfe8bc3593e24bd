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
// Defaults (config.hpp): following_error = 10 mm + 5 m/s x (d + 1)
// periods (20 mm at 1 kHz with one cycle of delay, 90 mm at 250 Hz with
// three: the derived gains track the paper trajectory within 1.3 mm and
// up to 50 mm there; the runtime compares each sample with the reference of
// its own instant, so the delay itself adds nothing), following_time =
// max(0.1 s, 50 + d periods). A 50 ms loop stall,
// the worst ordinary transient in the fault matrix, gives 19 mm for less
// than 36 ms. A leg seized at full speed (0.38 m/s) trips 0.13 s after it
// seized, at |dq| = 50 mm; in PARKING (0.07 m/s) after 0.3 s.
//
// Oscillation ([watchdog] oscillation_force, oscillation_min_hz,
// oscillation_time): a turning-point counter with hysteresis on each leg's
// commanded force. A reversal is counted when the force has come back from
// its running extreme by at least 2 x oscillation_force (a swing whose
// amplitude, half its peak-to-peak, reaches oscillation_force); the leg is
// in a limit cycle once reversals follow each other, none more than
// 1 / (2 oscillation_min_hz) after the last, for oscillation_time and at
// least kMinReversals of them (8: about 4 periods). The code is the chain's mean
// swing amplitude [N] in its low 16 bits and its frequency [Hz] in the high
// 16. Why this measure and not the RMS of the cycle-to-cycle change:
//   - sensor noise: 2 µm of position noise gives force steps of 40-500 N RMS
//     per cycle; white force noise of 500 N RMS (a swing of 4 kN is 11 of its
//     standard deviations) never moves the force back by 4 kN, whereas it
//     reverses the sign of the cycle-to-cycle change on more than half the
//     cycles, more often than a real limit cycle does (~22 % of the cycles
//     at 111 Hz and 1 kHz): "reversing on most cycles" would trip on noise.
//   - a smooth force (engage, the trajectory, a safe stop's deceleration)
//     reverses at the motion's frequency, a few hertz: the reference
//     limiter (10 m/s^2, 500 m/s^3; ~250 kg per leg) lets a reference-driven
//     force swing by 2 kN only below ~10 Hz. A step to the force limit, a
//     corner of the trajectory or a force at its limit are one or two
//     reversals, and their ringing dies out within a few: at most 0.07 s of
//     chain (never 8 reversals) in every ordinary run measured, at any
//     amplitude down to 250 N (sim, 250-2000 Hz, 2 µm noise, payload 0.8 and
//     1.6, where today's law is stable; the fault matrix's stall, overrun
//     and stop rows).
//   - the RMS of the cycle-to-cycle change weighs frequency (a 5 kN cycle at
//     50 Hz has the cycle-to-cycle RMS of 1.1 kN at 1 kHz) and a single step
//     to the limit raises a 0.2 s window's RMS to 1.2-2.4 kN; the swing
//     amplitude does neither.
// White force noise trips it only from ~1.5 kN RMS steps per cycle on (three
// times the 500 N above; the sim's 2 µm noise gives 40-100 N).
// How fast: oscillation_time after the first reversal of full amplitude, or
// 8 reversals if that is longer. The limit cycles of today's default law
// (with too much gain, the `gain` injection, or too much delay) are at
// rate / (3..5) without delay, rate / (8..11) with one cycle and about
// rate / 20 with three (111 Hz at 1 kHz with one cycle: the CAN backend's),
// except 10 Hz at 500 Hz with three cycles, with swings of 2-17 kN: a chain
// starts within 10-30 ms of the onset and trips oscillation_time later
// (0.2-0.23 s after a `gain` injection at 1 kHz). The leg named is the one
// whose commanded force swings most when its chain trips: when the whole
// platform oscillates (the CAN backend's twist of legs 1, 3, 5 against 2, 4,
// 6) it need not be the leg whose drive is at fault; a drive that makes too
// much force is commanded smaller swings than its neighbours.
// Defaults: oscillation_force = 2 kN (or the force limit, if lower),
// oscillation_min_hz = min(20 Hz, rate / (10 (d + 1))) (at most half the
// frequency of each limit cycle above but the 10 Hz one, which it misses;
// never above 20 Hz; below ~10 Hz it would start to count strong motion
// cues), oscillation_time = 0.2 s.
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
