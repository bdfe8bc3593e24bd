#include "stewart/host/moog_filter.hpp"

#include "stewart/cueing/washout.hpp"
#include "stewart/model/kinematics.hpp"

namespace stewart::host {

using moog::Mcw;
using MReject = moog::Reject;

MoogFilter::MoogFilter(const runtime::RuntimeConfig& cfg) noexcept
    : allow_(cfg.host.allow_parsed),
      geometry_(cfg.platform.geometry),
      envelope_(host_envelope(cfg)),
      neutral_(cfg.platform.neutral),
      last_pose_(cfg.platform.neutral),
      stream_timeout_ns_(static_cast<std::int64_t>(cfg.watchdog.reference_timeout * 1e9)) {}

MReject MoogFilter::count(MReject r) noexcept {
  if (r != MReject::kNone) {
    counters_.rejected[0].fetch_add(1, std::memory_order_relaxed);
    counters_.rejected[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed);
    latched_.fetch_or(moog::kFaultInvalidFrame, std::memory_order_relaxed);
  }
  return r;
}

MReject MoogFilter::process(std::span<const std::uint8_t> datagram, std::uint32_t source, std::int64_t arrival_ns,
                           Setpoint& out) noexcept {
  counters_.received.fetch_add(1, std::memory_order_relaxed);
  if (!allow_.allows(source)) return count(MReject::kSourceNotAllowed);
  moog::CommandFrame f;
  if (const MReject r = moog::decode_command(datagram, f); r != MReject::kNone) return count(r);
  out = Setpoint{};
  out.arrival_ns = arrival_ns;
  out.host_time_ns = arrival_ns;  // the frames carry no time of their own
  auto command = [&](Command c) {
    out.command = c;
    counters_.accepted_commands.fetch_add(1, std::memory_order_relaxed);
    return MReject::kNone;
  };
  switch (static_cast<Mcw>(f.mcw)) {
    case Mcw::kEngage: return command(Command::kEngage);
    case Mcw::kPark: return command(Command::kPark);
    case Mcw::kReset:
      latched_.store(0, std::memory_order_relaxed);
      return command(Command::kReset);
    case Mcw::kDisable: return command(Command::kStop);
    case Mcw::kInhibit: return command(Command::kInhibit);
    case Mcw::kStart: return command(Command::kResume);
    case Mcw::kDofMode: mode_ = moog::CommandMode::kDof; return MReject::kNone;
    case Mcw::kLengthMode: mode_ = moog::CommandMode::kLength; return MReject::kNone;
    case Mcw::kMdaMode: mode_ = moog::CommandMode::kMda; return MReject::kNone;
    case Mcw::kLowLimitEnable:
    case Mcw::kLowLimitDisable:
      counters_.ignored.fetch_add(1, std::memory_order_relaxed);
      return MReject::kNone;
    case Mcw::kNewPosition: break;
  }
  if (mode_ == moog::CommandMode::kMda) {
    // What the occupant should feel: played through the on-board washout.
    out.has_cue = true;
    for (std::size_t i = 0; i < 6; ++i) out.cue[i] = static_cast<double>(f.word[i]);
    out.new_stream = !have_setpoint_ || arrival_ns - newest_arrival_ns_ > stream_timeout_ns_;
    newest_arrival_ns_ = arrival_ns;
    have_setpoint_ = true;
    counters_.accepted_setpoints.fetch_add(1, std::memory_order_relaxed);
    return MReject::kNone;
  }
  Pose pose;
  if (mode_ == moog::CommandMode::kLength) {
    LegVec l;
    for (int i = 0; i < kLegs; ++i) l[i] = static_cast<double>(f.word[static_cast<std::size_t>(i)]);
    const FkResult fk = forward_kinematics(geometry_, l, last_pose_);
    if (!fk.ok()) return count(MReject::kNoPose);
    pose = fk.pose;
  } else {
    pose = moog::dof_to_pose(f.word, neutral_);
  }
  // Into the envelope, toward neutral along the frame's own direction.
  if (scale_pose_into_envelope(geometry_, envelope_, pose)) {
    counters_.scaled.fetch_add(1, std::memory_order_relaxed);
    latched_.fetch_or(moog::kFaultCommandRange, std::memory_order_relaxed);
  }
  out.has_pose = true;
  out.new_stream = !have_setpoint_ || arrival_ns - newest_arrival_ns_ > stream_timeout_ns_;
  for (int i = 0; i < 3; ++i) {
    out.pose[static_cast<std::size_t>(i)] = pose.position[i];
    out.pose[static_cast<std::size_t>(i + 3)] = pose.angles[i];
  }
  newest_arrival_ns_ = arrival_ns;
  have_setpoint_ = true;
  last_pose_ = pose;
  counters_.accepted_setpoints.fetch_add(1, std::memory_order_relaxed);
  return MReject::kNone;
}

}  // namespace stewart::host
