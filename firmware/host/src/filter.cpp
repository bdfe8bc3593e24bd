// The receive path's checks (see filter.hpp).
#include "stewart/host/filter.hpp"

#include <cmath>

#include "stewart/model/kinematics.hpp"

namespace stewart::host {

namespace {
// A host clock that jumps back by more than this has restarted: a new stream.
constexpr std::int64_t kClockRestartNs = 1'000'000'000;
}  // namespace

PacketFilter::PacketFilter(const runtime::RuntimeConfig& cfg, Mac* mac) noexcept
    : mac_(mac),
      allow_(cfg.host.allow_parsed),
      window_size_(cfg.host.replay_window),
      geometry_(cfg.platform.geometry),
      legs_(cfg.platform.limits),
      pose_min_(cfg.limits.pose_min),
      pose_max_(cfg.limits.pose_max),
      velocity_max_(cfg.limits.velocity * cfg.host.max_velocity_ratio),
      stream_timeout_ns_(static_cast<std::int64_t>(cfg.watchdog.reference_timeout * 1e9)) {}

AllowList::AllowList(const std::vector<runtime::HostAllow>& allow) noexcept : any_(allow.empty()) {
  for (const runtime::HostAllow& a : allow) {
    if (n_ == allow_.size()) break;  // the loader caps the list
    allow_[n_++] = a;
  }
}

bool AllowList::allows(std::uint32_t source) const noexcept {
  if (any_) return true;
  for (std::size_t i = 0; i < n_; ++i)
    if (allow_[i].matches(source)) return true;
  return false;
}

cueing::Envelope host_envelope(const runtime::RuntimeConfig& cfg) noexcept {
  cueing::Envelope e;
  e.neutral = cfg.platform.neutral;
  e.pose_min = cfg.limits.pose_min;
  e.pose_max = cfg.limits.pose_max;
  e.leg_min = cfg.platform.limits.soft_min;
  e.leg_max = cfg.platform.limits.soft_max;
  return e;
}

bool scale_pose_into_envelope(const Geometry& g, const cueing::Envelope& e, Pose& pose) noexcept {
  cueing::CuePose c;
  c.offset << pose.position - e.neutral.position, pose.angles - e.neutral.angles;
  if (!(cueing::scale_into_envelope(g, e, c) < 1.0)) return false;
  pose.position = e.neutral.position + c.offset.head<3>();
  pose.angles = e.neutral.angles + c.offset.tail<3>();
  return true;
}

PacketFilter::SenderWindow& PacketFilter::window_of(std::uint32_t sender) noexcept {
  SenderWindow* oldest = &senders_[0];
  for (SenderWindow& w : senders_) {
    if (w.used && w.sender == sender) return w;
    if (!w.used || (oldest->used && w.last_heard < oldest->last_heard)) oldest = &w;
  }
  *oldest = SenderWindow{sender, true, 0, ReplayWindow(window_size_)};
  return *oldest;
}

Reject PacketFilter::count(Reject r) noexcept {
  if (r != Reject::kNone) {
    counters_.rejected[0].fetch_add(1, std::memory_order_relaxed);
    counters_.rejected[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed);
  }
  return r;
}

Reject PacketFilter::check_values(const HostPacket& p) const noexcept {
  if (p.host_time_ns < 0) return Reject::kNonFinite;
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!std::isfinite(p.pose[k]) || !std::isfinite(p.velocity[k]) || !std::isfinite(p.cue[k])) return Reject::kNonFinite;
  }
  if (p.has_cue()) {
    for (std::size_t k = 0; k < 6; ++k)
      if (std::abs(p.cue[k]) > (k < 3 ? kMaxCueForce : kMaxCueRate)) return Reject::kOutsidePoseBox;
    return Reject::kNone;
  }
  if (!p.has_pose()) return Reject::kNone;
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (std::abs(p.velocity[k]) > velocity_max_(i)) return Reject::kVelocity;
  }
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (p.pose[k] < pose_min_(i) || p.pose[k] > pose_max_(i)) return Reject::kOutsidePoseBox;
  }
  Vec6 x;
  for (int i = 0; i < 6; ++i) x(i) = p.pose[static_cast<std::size_t>(i)];
  const LegVec q = leg_lengths(geometry_, Pose::from_vec(x));
  for (int i = 0; i < kLegs; ++i) {
    if (!(q[i] >= legs_.soft_min && q[i] <= legs_.soft_max)) return Reject::kOutsideLegLimits;
  }
  return Reject::kNone;
}

Reject PacketFilter::process(std::span<const std::uint8_t> datagram, std::uint32_t source, std::int64_t arrival_ns,
                             Setpoint& out) noexcept {
  counters_.received.fetch_add(1, std::memory_order_relaxed);
  if (!allow_.allows(source)) return count(Reject::kSourceNotAllowed);
  HostPacket p;
  if (const Reject r = decode_host_packet(datagram, p); r != Reject::kNone) return count(r);
  if (mac_ != nullptr) {
    const std::size_t body = datagram.size() - kTagBytes;
    std::array<std::uint8_t, kTagBytes> want{};
    if (!mac_->compute(datagram.first(body), want) || !tags_equal(want, p.tag)) return count(Reject::kBadTag);
  }
  SenderWindow& w = window_of(p.sender);
  w.last_heard = ++heard_;
  if (!w.window.check(p.sequence)) return count(Reject::kReplayed);
  w.window.update(p.sequence);
  if (const Reject r = check_values(p); r != Reject::kNone) return count(r);

  out = Setpoint{};
  out.command = p.command;
  out.arrival_ns = arrival_ns;
  out.host_time_ns = p.host_time_ns;
  if (p.has_pose() || p.has_cue()) {
    const bool lost = !have_setpoint_ || arrival_ns - newest_arrival_ns_ > stream_timeout_ns_;
    const bool restarted = have_setpoint_ && p.host_time_ns < newest_host_ns_ - kClockRestartNs;
    if (!lost && !restarted && p.host_time_ns <= newest_host_ns_) return count(Reject::kStale);
    out.new_stream = lost || restarted;
    out.has_pose = p.has_pose();
    out.has_velocity = p.has_velocity();
    out.has_cue = p.has_cue();
    out.pose = p.pose;
    out.velocity = p.velocity;
    out.cue = p.cue;
    newest_host_ns_ = p.host_time_ns;
    newest_arrival_ns_ = arrival_ns;
    have_setpoint_ = true;
    counters_.accepted_setpoints.fetch_add(1, std::memory_order_relaxed);
  }
  if (p.command != Command::kNone) counters_.accepted_commands.fetch_add(1, std::memory_order_relaxed);
  return Reject::kNone;
}

}  // namespace stewart::host
