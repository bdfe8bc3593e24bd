// Host setpoints -> the loop's reference. Setpoints arrive at the host's rate
// (30-1000 Hz) with network jitter; the loop samples them every cycle.
// Playback runs a fixed delay behind the newest setpoint, on the host's own
// timestamps (so network jitter does not become pose jitter):
//   host_play = now - offset - delay
// where offset (local arrival - host time) tracks the fastest delivery seen
// (a late packet pulls it up only slowly; an earlier one resets it). Between
// two setpoints: cubic Hermite when both carry a velocity, else linear. Past
// the newest: extrapolated with its velocity (or the last slope), decaying
// linearly to rest over max_extrapolation, then held there; once the newest setpoint is older than `timeout`
// ([watchdog] reference_timeout) there is no sample, and the runtime holds,
// then parks after reference_park_after.
// Allocation-free, noexcept; time enters as now_ns (no clock inside).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "stewart/host/filter.hpp"
#include "stewart/trajectory/trajectory.hpp"

namespace stewart::host {

struct InterpolatorOptions {
  std::int64_t delay_ns = 40'000'000;
  std::int64_t max_extrapolation_ns = 50'000'000;
  std::int64_t timeout_ns = 100'000'000;
  // [host] latency = "low": play at the newest setpoint (no delay) and
  // extrapolate with its velocity, held for 1.5 host periods (the spacing of
  // the last two setpoints) before the decay begins: the next setpoint is
  // due by then. Costs a small correction at each setpoint (the host path's
  // curvature over one period), which the limiter smooths.
  bool low_latency = false;
  // [host] latency = "auto": "low" for a stream whose first setpoint carries
  // a velocity (our protocol's hosts), "smooth" (delay_ns) for one of poses
  // only (Moog frames, output strings), decided once per stream.
  bool auto_latency = false;
};

class Interpolator {
 public:
  // Enough for 1000 Hz setpoints over a delay of up to 0.25 s; older ones
  // are dropped first when it is full.
  static constexpr std::size_t kCapacity = 256;

  explicit Interpolator(const InterpolatorOptions& o = {}) noexcept
      : opt_(o), low_(o.low_latency), delay_ns_(o.low_latency ? 0 : o.delay_ns) {}

  // A setpoint with a pose (in host-time order, as the filter guarantees).
  void push(const Setpoint& s) noexcept;
  // The reference at local time now_ns; false when there is none.
  bool sample(std::int64_t now_ns, trajectory::PoseSample& out) noexcept;
  void clear() noexcept {
    n_ = 0;
    have_prev_ = false;
  }
  // A setpoint arrived within the timeout.
  bool streaming(std::int64_t now_ns) const noexcept { return n_ > 0 && now_ns - newest().arrival_ns <= opt_.timeout_ns; }
  std::size_t size() const noexcept { return n_; }
  std::int64_t offset_ns() const noexcept { return offset_ns_; }
  std::uint64_t extrapolated() const noexcept { return extrapolated_; }  // samples past the newest setpoint
  std::uint64_t held() const noexcept { return held_; }                  // samples past the extrapolation limit
  bool low_latency() const noexcept { return low_; }                      // the current stream's mode

 private:
  const Setpoint& at(std::size_t i) const noexcept { return buf_[(first_ + i) % kCapacity]; }
  const Setpoint& newest() const noexcept { return at(n_ - 1); }

  InterpolatorOptions opt_;
  bool low_ = false;            // this stream played at the newest setpoint
  std::int64_t delay_ns_ = 0;   // this stream's playback delay
  std::array<Setpoint, kCapacity> buf_{};
  std::size_t first_ = 0, n_ = 0;
  Setpoint prev_{};  // the last setpoint dropped behind the playback time (slope for extrapolation)
  bool have_prev_ = false;
  std::int64_t offset_ns_ = 0;
  std::uint64_t extrapolated_ = 0, held_ = 0;
};

}  // namespace stewart::host
