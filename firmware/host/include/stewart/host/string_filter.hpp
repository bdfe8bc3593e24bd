// The output-string mode's receive path ([host] protocol "string",
// [host.string]): bytes in (a UDP datagram, or what a serial port read),
// each complete frame out as the same Setpoint the other protocols make, for
// the same ring and interpolator.
//
// Each axis K drives its target linearly: min_K at raw 0, max_K at full
// scale (2^bits - 1). DOF targets are offsets about neutral (the others stay
// at neutral); leg targets are lengths, turned into a pose by forward
// kinematics from the last pose. A pose outside the envelope ([limits] pose
// box, the soft leg limits) is scaled toward neutral along its own direction
// and counted, never rejected (a stream never stutters). Frames carry no
// time or velocity: each is stamped with its arrival and played through the
// interpolator's delay. With engage = "first-frame", the first frame of a
// stream (after a silence of [watchdog] reference_timeout) also carries an
// engage. On UDP a datagram is one frame (the parser restarts at each one);
// on a serial port frames are found in the byte stream by their literals.
// Allocation-free and noexcept after construction.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <span>

#include "stewart/host/filter.hpp"
#include "stewart/host/output_string.hpp"
#include "stewart/model/platform.hpp"
#include "stewart/runtime/config.hpp"

namespace stewart::host {

struct StringCounters {
  std::atomic<std::uint64_t> received{0};           // datagrams, or bytes on a serial port
  std::atomic<std::uint64_t> accepted_setpoints{0};  // frames turned into setpoints
  std::atomic<std::uint64_t> scaled{0};              // of them, brought into the envelope
  std::atomic<std::uint64_t> engages{0};             // engages sent with a stream's first frame
  std::atomic<std::uint64_t> not_allowed{0};         // datagrams from a source outside [host] allow
  std::atomic<std::uint64_t> no_frame{0};            // datagrams without one whole frame
  std::atomic<std::uint64_t> no_pose{0};             // leg lengths without a pose (forward kinematics failed)
};

class StringFilter {
 public:
  explicit StringFilter(const runtime::RuntimeConfig& cfg) noexcept;

  // One UDP datagram from IPv4 `source` (host byte order): true when it held
  // a frame, whose setpoint is then in `out` (the last one, if several).
  bool datagram(std::span<const std::uint8_t> bytes, std::uint32_t source, std::int64_t arrival_ns, Setpoint& out) noexcept;
  // One byte of a serial stream: true when it completed a frame.
  bool byte(std::uint8_t b, std::int64_t arrival_ns, Setpoint& out) noexcept;

  const StringCounters& counters() const noexcept { return counters_; }
  std::uint64_t dropped() const noexcept { return parser_.dropped(); }  // partial frames given up on
  std::uint64_t rejected() const noexcept {
    return counters_.not_allowed.load(std::memory_order_relaxed) + counters_.no_frame.load(std::memory_order_relaxed) +
           counters_.no_pose.load(std::memory_order_relaxed) + parser_.dropped();
  }

 private:
  bool frame(const std::array<std::uint32_t, 6>& raw, std::int64_t arrival_ns, Setpoint& out) noexcept;

  OutputFormat format_;
  OutputStringParser parser_;
  std::array<int, 6> target_{};  // per axis: 0..5 (a DOF or a leg), -1 none
  bool legs_mode_ = false;
  std::array<double, 6> min_{}, max_{};
  double full_scale_ = 1.0;
  bool engage_first_frame_ = false;
  AllowList allow_;
  Geometry geometry_;
  cueing::Envelope envelope_;
  Pose neutral_, last_pose_;
  std::int64_t stream_timeout_ns_;
  std::int64_t newest_arrival_ns_ = 0;
  bool have_setpoint_ = false;
  StringCounters counters_;
};

}  // namespace stewart::host
