// The following-error and oscillation monitors (see monitors.hpp).
#include "stewart/runtime/monitors.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::runtime {

namespace {
std::size_t idx(int i) { return static_cast<std::size_t>(i); }
std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
std::uint32_t clamp_u16(double x) {
  return static_cast<std::uint32_t>(std::clamp(std::lround(x), 0L, 0xFFFFL));
}
}  // namespace

// ------------------------------------------------------------------ following error

FollowingErrorMonitor::FollowingErrorMonitor(double error, double time) noexcept
    : error_(error), time_ns_(to_ns(time)) {
  reset();
}

void FollowingErrorMonitor::reset() noexcept { since_ns_.fill(-1); }

MonitorTrip FollowingErrorMonitor::update(const LegVec& dq, std::int64_t now_ns) noexcept {
  MonitorTrip trip;
  double worst = 0.0;
  for (int i = 0; i < kLegs; ++i) {
    const double e = std::abs(dq[i]);
    std::int64_t& since = since_ns_[idx(i)];
    if (!(e > error_)) {  // within (a non-finite dq is the feedback checks' business)
      since = -1;
      continue;
    }
    if (since < 0) since = now_ns;
    if (now_ns - since > time_ns_ && e > worst) {
      worst = e;
      trip = MonitorTrip{Fault::kFollowingError, i, static_cast<std::uint32_t>(std::llround(std::min(e * 1e6, 4.0e9)))};
    }
  }
  return trip;
}

// ------------------------------------------------------------------ oscillation

OscillationMonitor::OscillationMonitor(double force, double min_hz, double time) noexcept
    : swing_(2.0 * force), max_gap_ns_(to_ns(0.5 / min_hz)), time_ns_(to_ns(time)) {}

void OscillationMonitor::reset() noexcept { leg_.fill(Leg{}); }

MonitorTrip OscillationMonitor::update(const LegVec& force, std::int64_t now_ns) noexcept {
  MonitorTrip trip;
  double worst = 0.0;
  for (int i = 0; i < kLegs; ++i) {
    Leg& s = leg_[idx(i)];
    const double x = force[i];
    if (!std::isfinite(x)) continue;
    if (!s.started) {
      s = Leg{};
      s.started = true;
      s.hi = s.lo = x;
      continue;
    }
    // Turning points with hysteresis: a reversal is confirmed once the force
    // has come back from its running extreme by a whole swing.
    double swing = -1.0;  // the peak-to-peak of a swing just confirmed
    if (s.dir == 0) {
      s.hi = std::max(s.hi, x);
      s.lo = std::min(s.lo, x);
      if (s.hi - s.lo >= swing_) {
        swing = s.hi - s.lo;
        s.dir = x >= s.hi ? 1 : -1;
      }
    } else if (s.dir > 0) {
      if (x > s.hi) {
        s.hi = x;
      } else if (s.hi - x >= swing_) {
        swing = s.hi - s.lo;
        s.dir = -1;
        s.lo = x;
      }
    } else {
      if (x < s.lo) {
        s.lo = x;
      } else if (x - s.lo >= swing_) {
        swing = s.hi - s.lo;
        s.dir = 1;
        s.hi = x;
      }
    }
    // A chain of reversals breaks when the next one is late.
    if (s.reversals > 0 && now_ns - s.last_ns > max_gap_ns_) s.reversals = 0;
    if (swing < 0.0) continue;
    if (s.reversals == 0) {
      s.chain_start_ns = now_ns;
      s.swing_sum = 0.0;
    }
    ++s.reversals;
    s.swing_sum += swing;
    s.last_ns = now_ns;
    const std::int64_t span = now_ns - s.chain_start_ns;
    if (s.reversals >= kMinReversals && span >= time_ns_) {
      const double amplitude = s.swing_sum / (2.0 * s.reversals);
      if (amplitude > worst) {
        worst = amplitude;
        const double hz = (s.reversals - 1) / (2.0 * static_cast<double>(span) * 1e-9);
        trip = MonitorTrip{Fault::kOscillation, i, clamp_u16(amplitude) | (clamp_u16(hz) << 16)};
      }
    }
  }
  return trip;
}

// ------------------------------------------------------------------ both

Monitors::Monitors(const WatchdogConfig& w) noexcept
    : following_(w.following_error, w.following_time),
      oscillation_(w.oscillation_force, w.oscillation_min_hz, w.oscillation_time) {}

void Monitors::reset() noexcept {
  following_.reset();
  oscillation_.reset();
}

MonitorTrip Monitors::update(bool driving, const LegVec& dq, const LegVec& force, std::int64_t now_ns) noexcept {
  if (!driving) {
    reset();
    return {};
  }
  const MonitorTrip f = following_.update(dq, now_ns);
  const MonitorTrip o = oscillation_.update(force, now_ns);
  return f ? f : o;
}

}  // namespace stewart::runtime
