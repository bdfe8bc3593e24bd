// The Moog 6DOF2000E mode's receive path (stewart/host/moog.hpp): one
// datagram in, a counted rejection or what it asks for out, as the same
// Setpoint the native protocol's PacketFilter makes, for the same ring and
// interpolator. Checks in order: the allow list, the structure
// (decode_command), then the command word:
//   NEW_POSITION  a pose setpoint in the mode the host selected: DOF (words
//                 about neutral, moog::dof_to_pose), LENGTH (six leg lengths,
//                 forward kinematics from the last pose), MDA (specific force
//                 and angular rate: a cue for the on-board washout, which the
//                 loop side runs, HostReference). A pose outside
//                 the envelope ([limits] pose box, the soft leg limits) is
//                 scaled toward neutral along its own direction, not
//                 rejected (a stream never stutters), and the command-range
//                 bit (0x0200) is latched until RESET.
//   DOF_MODE, LENGTH_MODE, MDA_MODE  select how NEW_POSITION's words read.
//   ENGAGE, PARK, RESET, INHIBIT, START (resume)  the runtime's commands;
//   DISABLE       an operator stop (the base cannot be disabled while it
//                 moves: it stops synchronously and parks);
//   LOW_LIM_ENABLE / LOW_LIM_DISABLE  accepted, no effect (our limits stay).
// The frames carry no time or velocity: each is stamped with its arrival
// time and played through the interpolator's delay like a native setpoint
// without velocity. Pure apart from the counters; allocation-free, noexcept.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <span>

#include "stewart/host/filter.hpp"
#include "stewart/host/moog.hpp"
#include "stewart/model/platform.hpp"
#include "stewart/runtime/config.hpp"

namespace stewart::host {

struct MoogCounters {
  std::array<std::atomic<std::uint64_t>, moog::kRejectSlots> rejected{};  // [0] total
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> accepted_setpoints{0};
  std::atomic<std::uint64_t> accepted_commands{0};
  std::atomic<std::uint64_t> scaled{0};   // setpoints brought into the envelope
  std::atomic<std::uint64_t> ignored{0};  // LOW_LIM_ENABLE / LOW_LIM_DISABLE
};

class MoogFilter {
 public:
  explicit MoogFilter(const runtime::RuntimeConfig& cfg) noexcept;

  // One datagram from IPv4 `source` (host byte order) received at
  // arrival_ns. kNone: `out` holds the setpoint and/or command (neither for
  // a mode word or LOW_LIM_*).
  moog::Reject process(std::span<const std::uint8_t> datagram, std::uint32_t source, std::int64_t arrival_ns,
                       Setpoint& out) noexcept;

  moog::CommandMode mode() const noexcept { return mode_; }
  // The latched bits this receive path owns: 0x0200 command range, 0x0100
  // invalid frame (a rejected datagram); RESET clears them.
  std::uint32_t latched_faults() const noexcept { return latched_.load(std::memory_order_relaxed); }
  const MoogCounters& counters() const noexcept { return counters_; }
  std::uint64_t rejected(moog::Reject r) const noexcept {
    return counters_.rejected[static_cast<std::size_t>(r)].load(std::memory_order_relaxed);
  }

 private:
  moog::Reject count(moog::Reject r) noexcept;

  AllowList allow_;
  Geometry geometry_;
  cueing::Envelope envelope_;
  Pose neutral_, last_pose_;
  std::int64_t stream_timeout_ns_;
  std::int64_t newest_arrival_ns_ = 0;
  bool have_setpoint_ = false;
  moog::CommandMode mode_ = moog::CommandMode::kDof;
  std::atomic<std::uint32_t> latched_{0};
  MoogCounters counters_;
};

}  // namespace stewart::host
