// The host interface of the firmware, put together: a UDP socket and its
// receiver thread (PacketFilter -> SpscRing), the loop-side reference source
// (the ring drained into the Interpolator once per cycle), the loop's
// snapshot (Seqlock) and the telemetry thread that sends it. Threads are not
// real-time; the loop side (on_cycle, the source's sample) never allocates,
// locks or blocks.
//
// Commands never travel with the setpoints: a full ring drops setpoints
// (counted queue-full), never a command. engage, park, reset, stop go from
// the receiver thread straight into the runtime's mailbox (Runtime::post: a
// lock-free set of bits, so none is lost), which the next cycle takes, stop
// first, then park, reset, engage: a stop is taken by the first cycle that
// starts after it was received, however many setpoints came with it.
// inhibit: setpoints are still checked and counted but ignored; the
// reference holds the last pose played (no setpoint timeout, no park) until
// resume. The receiver thread (the one producer of every protocol's
// setpoints) keeps inhibit and resume in an atomic word the loop reads each
// cycle, and stamps each setpoint with the resumes before it: they keep
// their exact arrival order with the setpoints of every protocol and are
// never lost (HostReference::deliver).
//
// Several protocols ([host] protocol = ["stewart", "string"]) listen at once,
// each on its own port (or serial device). Setpoints come from one at a time:
// the protocol whose setpoint is newest within [watchdog] reference_timeout
// drives; another's setpoints meanwhile are rejected and counted
// (not_driving()), and so is an engage that rides on one of them (a
// first-frame engage). Commands are taken from every protocol: an operator
// may engage, park or stop whatever streams, and a stop is never refused.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "stewart/cueing/washout.hpp"
#include "stewart/host/filter.hpp"
#include "stewart/host/handover.hpp"
#include "stewart/host/interpolator.hpp"
#include "stewart/host/moog_filter.hpp"
#include "stewart/host/string_filter.hpp"
#include "stewart/runtime/log_record.hpp"
#include "stewart/runtime/runtime.hpp"

namespace stewart::host {

using NowFn = std::int64_t (*)() noexcept;

// The reference source and the hand-over from the receiver thread. Usable
// without sockets: a test delivers setpoints as a receive path would.
class HostReference final : public runtime::ReferenceSource {
 public:
  HostReference(const runtime::RuntimeConfig& cfg, NowFn now) noexcept;

  // ---- Receiver side: one thread, the only one that delivers.
  // What deliver() did with a setpoint and/or command a receive path accepted.
  struct Delivery {
    bool setpoint = false;     // pushed into the ring for the loop
    bool queue_full = false;   // a setpoint the ring had no room for: dropped (its command was still taken)
    bool not_driving = false;  // a setpoint of a protocol while another drove: dropped and counted
    bool ignored = false;      // a setpoint while inhibited: dropped and counted
    bool command = false;      // a command handed on: to rt's mailbox, or inhibit/resume to the loop side
  };
  // The setpoint to the ring, the command to its mailbox, whatever the ring
  // holds: engage, park, reset, stop are posted to `rt` at once.
  Delivery deliver(const Setpoint& s, runtime::Runtime& rt) noexcept;
  // The newest inhibit or resume received (any thread).
  bool inhibit_requested() const noexcept { return (inhibit_word_.load(std::memory_order_acquire) & 1u) != 0; }

  // ---- Loop side.
  bool sample(double t, trajectory::PoseSample& out) noexcept override;
  bool finished(double) const noexcept override { return false; }
  // Loop thread, once per cycle: every setpoint in the ring into the
  // interpolator (or the washout's cue), then the newest inhibit state.
  void drain() noexcept;
  bool inhibited() const noexcept { return inhibited_; }
  bool streaming() const noexcept { return interp_.streaming(now_()); }
  const Interpolator& interpolator() const noexcept { return interp_; }

  // ---- Counters (any thread).
  std::uint64_t ignored_inhibited() const noexcept { return ignored_.load(std::memory_order_relaxed); }
  // Setpoints of a protocol that arrived while another one drove.
  std::uint64_t not_driving(Origin o) const noexcept { return at(not_driving_, o); }
  // Setpoints of a protocol dropped for a full ring.
  std::uint64_t queue_full(Origin o) const noexcept { return at(queue_full_, o); }
  // Commands of a protocol handed on (posted to the runtime, or inhibit/resume).
  std::uint64_t commands_posted(Origin o) const noexcept { return at(posted_, o); }

 private:
  using PerOrigin = std::array<std::atomic<std::uint64_t>, kOrigins>;
  static std::uint64_t at(const PerOrigin& a, Origin o) noexcept {
    return a[static_cast<std::size_t>(o)].load(std::memory_order_relaxed);
  }
  static void bump(PerOrigin& a, std::size_t o) noexcept { a[o].fetch_add(1, std::memory_order_relaxed); }
  bool sample_cue(trajectory::PoseSample& out) noexcept;

  NowFn now_;
  SpscRing<Setpoint, 256> ring_;
  std::int64_t cue_timeout_ns_ = 0;

  // Receiver side. Which protocol drives: the origin of the newest setpoint
  // taken, and when; restart_: it changed, and no setpoint of the new one
  // has reached the ring yet (the next that does carries new_driver).
  std::uint8_t driver_ = 0;
  bool have_driver_ = false;
  bool restart_ = false;
  std::int64_t driver_arrival_ns_ = 0;
  bool rx_inhibited_ = false;
  std::uint64_t rx_resumes_ = 0;  // 63 bits in the word: never wraps
  // rx_resumes_ << 1 | rx_inhibited_, stored before any later setpoint is
  // pushed: the loop, reading it after the ring, never sees a setpoint newer
  // than the word.
  std::atomic<std::uint64_t> inhibit_word_{0};

  // Loop side.
  Interpolator interp_;
  // MDA frames (a cue, not a pose): the on-board washout, stepped once per
  // sample() on the newest cue held, its output scaled into the envelope.
  cueing::Washout washout_;
  cueing::Envelope envelope_;
  Geometry geometry_;
  Setpoint cue_;
  bool mda_ = false;
  bool inhibited_ = false;
  std::uint64_t resumes_ = 0;  // the resumes applied
  bool have_hold_ = false;
  trajectory::PoseSample hold_;

  std::atomic<std::uint64_t> ignored_{0};
  PerOrigin not_driving_{}, queue_full_{}, posted_{};
};

// What the loop publishes every cycle for the telemetry thread.
struct LoopSnapshot {
  std::int64_t time_ns = 0;
  std::uint32_t overruns = 0;
  std::uint8_t state = 0, fault = 0, flags = 0;
  std::int8_t fault_leg = -1;
  std::array<double, 6> pose{}, pose_ref{}, q{}, tau{}, dq{}, eps{};
  double max_abs_dq_engaged = 0.0;
  double cycle_us = 0.0, worst_cycle_us = 0.0;
  // The runtime's refusals of operator commands (LogRecord's).
  std::uint32_t refusals = 0;
  std::uint8_t refusal = 0, refused_command = 0;
  std::int8_t refusal_leg = -1;
  std::uint32_t refusal_code = 0;
  // The safety lines (LogRecord's masks) and how many are configured.
  std::uint32_t safety_open = 0, safety_unknown = 0, safety_outputs = 0;
  std::uint8_t safety_inputs = 0, safety_output_count = 0;
};

class HostInterface {
 public:
  // Start-up: builds the MACs and the socket (bound here, so a bad address or
  // a port in use is an error before anything is enabled). error() says why
  // it cannot run.
  HostInterface(const runtime::RuntimeConfig& cfg, NowFn now);
  ~HostInterface();
  HostInterface(const HostInterface&) = delete;
  HostInterface& operator=(const HostInterface&) = delete;

  const std::string& error() const noexcept { return error_; }
  // The UDP port the first protocol listed listens on (0 for a serial one).
  std::uint16_t bound_port() const noexcept { return bound_port_; }
  // The UDP port protocol `o` listens on (0: not listed, or on a serial port).
  std::uint16_t port(Origin o) const noexcept { return udp_port_[static_cast<std::size_t>(o)]; }
  // What listens where: "udp 127.0.0.1:7410 (stewart), serial /dev/ttyUSB0 (string)".
  std::string listening() const;
  runtime::ReferenceSource& source() noexcept { return reference_; }
  const HostReference& reference() const noexcept { return reference_; }

  // Loop thread, after each cycle: the setpoints received into the
  // reference, the snapshot for telemetry.
  void on_cycle(const runtime::Runtime& rt, const runtime::LogRecord& rec) noexcept;
  // The receiver thread posts the commands it receives to `rt`, which must
  // outlive stop(); the telemetry thread starts too.
  void start(runtime::Runtime& rt);
  void stop();
  std::string summary() const;
  // Commands a protocol's receive path accepted (the string protocol's: its
  // first-frame engages), and of them those handed on.
  std::uint64_t commands_accepted(Origin o) const noexcept;
  std::uint64_t commands_posted(Origin o) const noexcept { return reference_.commands_posted(o); }

  // Telemetry as it would be sent now (also used by the telemetry thread).
  Telemetry telemetry() const noexcept;

 private:
  void receive_loop();
  void telemetry_loop();
  // [host] protocol = "moog": the status datagram a Moog base answers every
  // command datagram with, from the loop's snapshot and the receive path.
  void reply_moog(std::uint32_t ip, std::uint16_t port) noexcept;
  void receive_udp(Origin o, std::uint8_t* buf, std::size_t cap) noexcept;
  void receive_serial() noexcept;
  bool open_udp(Origin o, const std::string& bind, std::uint16_t port, const std::string& source);
  bool open_serial(const std::string& device, std::uint32_t baud);
  std::string summary_stewart() const;
  std::string summary_moog() const;
  std::string summary_string() const;

  runtime::HostConfig hcfg_;
  NowFn now_;
  std::unique_ptr<Mac> rx_mac_, tx_mac_;
  std::unique_ptr<PacketFilter> filter_;
  std::unique_ptr<MoogFilter> moog_;      // "moog" listed
  std::unique_ptr<StringFilter> string_;  // "string" listed
  HostReference reference_;
  Pose neutral_;
  std::atomic<std::uint64_t> moog_replies_{0};
  Seqlock<LoopSnapshot> snapshot_;
  std::array<int, kOrigins> udp_fd_{-1, -1, -1};  // per protocol; -1 = not on UDP
  std::array<std::uint16_t, kOrigins> udp_port_{};
  int serial_fd_ = -1;                            // "string" on a serial port
  std::string serial_device_;
  int fd_ = -1;  // the socket telemetry goes out on (stewart's, else the first)
  std::uint16_t bound_port_ = 0;
  std::string error_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> reply_to_{0};  // ip << 16 | port of the newest accepted packet's source; 0 = none
  std::atomic<std::uint64_t> telemetry_sent_{0};
  std::atomic<std::uint64_t> telemetry_seq_{0};
  runtime::Runtime* runtime_ = nullptr;  // set by start(), before the receiver thread
  double worst_cycle_us_ = 0.0;          // loop side
  std::thread rx_thread_, tx_thread_;
};

}  // namespace stewart::host
