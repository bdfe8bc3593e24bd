// The receive path without the socket: one datagram and its source in, an
// accepted packet or a counted rejection out. Order of the checks (cheapest
// and unauthenticated first; nothing from an unauthenticated packet changes
// any state):
//   allow-list -> structure (decode_host_packet) -> HMAC tag -> replay window
//   -> values: finite, velocity bound, pose box, leg limits (IK) -> timestamp order
// Each sender (the id in the authenticated header) has its own replay window,
// so a command from stewartctl does not cut a simulator's stream; up to
// kSenders are remembered, the least recently heard one is forgotten first.
// A window records a sequence number once its tag verified (so a replayed
// packet is "replayed" whatever its content). Every outcome is
// counted by reason in atomics the telemetry thread reads.
// process() never allocates, throws or blocks; it runs on the receiver thread.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <span>

#include "stewart/cueing/washout.hpp"
#include "stewart/host/packet.hpp"
#include "stewart/host/replay.hpp"
#include "stewart/model/platform.hpp"
#include "stewart/runtime/config.hpp"

namespace stewart::host {

// What the loop gets from the receiver (trivially copyable, for SpscRing).
struct Setpoint {
  std::int64_t host_time_ns = 0;
  std::int64_t arrival_ns = 0;   // receiver's monotonic clock
  std::array<double, 6> pose{};
  std::array<double, 6> velocity{};
  bool has_pose = false;
  bool has_velocity = false;
  // A motion-cueing input instead of a pose (the Moog protocol's MDA mode):
  // specific force x, y, z [m/s^2] and angular rate x, y, z [rad/s] in the
  // vehicle's axes, for the on-board washout (HostReference).
  bool has_cue = false;
  std::array<double, 6> cue{};
  bool new_stream = false;       // first setpoint after a gap, or after the host's clock restarted
  // What the receive path asks for besides: it goes to the command mailboxes
  // (HostReference::deliver), never into the setpoint ring.
  Command command = Command::kNone;
  std::uint8_t origin = 0;       // the protocol it came in on (host::Origin)
  // Stamped by HostReference::deliver for the loop side: the resumes from
  // inhibit before it, and that its protocol took over from another (the
  // interpolator starts afresh: another host's clock).
  std::uint64_t resumes = 0;
  bool new_driver = false;
};

// The protocols a HostInterface listens on at once ([host] protocol).
enum class Origin : std::uint8_t { kStewart = 0, kMoog = 1, kString = 2 };
inline constexpr std::size_t kOrigins = 3;
inline const char* to_string(Origin o) noexcept {
  return o == Origin::kStewart ? "stewart" : o == Origin::kMoog ? "moog" : "string";
}

struct FilterCounters {
  std::array<std::atomic<std::uint64_t>, kRejectSlots> rejected{};  // [0] total
  std::atomic<std::uint64_t> accepted_setpoints{0};
  std::atomic<std::uint64_t> accepted_commands{0};
  std::atomic<std::uint64_t> received{0};
};

// [host] allow, as every protocol's receive path checks it: a fixed table
// (the loader caps the list at 32), empty = any source.
class AllowList {
 public:
  explicit AllowList(const std::vector<runtime::HostAllow>& allow) noexcept;
  bool allows(std::uint32_t source) const noexcept;

 private:
  bool any_;
  std::array<runtime::HostAllow, 32> allow_{};
  std::size_t n_ = 0;
};

// The envelope the host's poses are brought into ([limits] pose box, the
// soft leg limits, about neutral), and the bringing: toward neutral along
// the pose's own direction (stewart/cueing/washout.hpp), never axis by axis.
cueing::Envelope host_envelope(const runtime::RuntimeConfig& cfg) noexcept;
// True when `pose` was outside and is now scaled into `e`.
bool scale_pose_into_envelope(const Geometry& g, const cueing::Envelope& e, Pose& pose) noexcept;

class PacketFilter {
 public:
  // `mac` verifies tags when non-null (it must outlive the filter); with a
  // null mac, tags are not checked (only allowed when auth is not required).
  // Start-up: copies what it needs from cfg.
  PacketFilter(const runtime::RuntimeConfig& cfg, Mac* mac) noexcept;

  // One datagram from IPv4 `source` (host byte order) received at arrival_ns.
  // kNone: `out` holds the accepted setpoint and/or command.
  Reject process(std::span<const std::uint8_t> datagram, std::uint32_t source, std::int64_t arrival_ns,
                 Setpoint& out) noexcept;
  // The caller could not hand an accepted packet's setpoint on (counted as
  // kQueueFull; its command, if any, was still taken).
  void count_dropped() noexcept { count(Reject::kQueueFull); }

  const FilterCounters& counters() const noexcept { return counters_; }
  std::uint64_t rejected(Reject r) const noexcept {
    return counters_.rejected[static_cast<std::size_t>(r)].load(std::memory_order_relaxed);
  }
  std::uint64_t rejected_total() const noexcept { return counters_.rejected[0].load(std::memory_order_relaxed); }

 private:
  Reject check_values(const HostPacket& p) const noexcept;
  Reject count(Reject r) noexcept;

  Mac* mac_;
  AllowList allow_;
  struct SenderWindow {
    std::uint32_t sender = 0;
    bool used = false;
    std::uint64_t last_heard = 0;
    ReplayWindow window;
  };
  static constexpr std::size_t kSenders = 8;
  SenderWindow& window_of(std::uint32_t sender) noexcept;
  std::array<SenderWindow, kSenders> senders_{};
  std::uint32_t window_size_;
  std::uint64_t heard_ = 0;
  Geometry geometry_;
  LegLimits legs_;
  Vec6 pose_min_, pose_max_, velocity_max_;
  std::int64_t stream_timeout_ns_;
  std::int64_t newest_host_ns_ = 0;
  std::int64_t newest_arrival_ns_ = 0;
  bool have_setpoint_ = false;
  FilterCounters counters_;
};

}  // namespace stewart::host
