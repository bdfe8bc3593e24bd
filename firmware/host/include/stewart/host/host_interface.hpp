// The host interface of the firmware, put together: a UDP socket and its
// receiver thread (PacketFilter -> SpscRing), the loop-side reference source
// (the ring drained into the Interpolator once per cycle; commands posted to
// the runtime), the loop's snapshot (Seqlock) and the telemetry thread that
// sends it. Threads are not real-time; the loop side (on_cycle, the source's
// sample) never allocates, locks or blocks.
//
// Commands: engage, park, reset, stop are the runtime's OperatorCommands (at
// most one posted per cycle, in arrival order). inhibit: setpoints are still
// checked and counted but ignored; the reference holds the last pose played
// (no setpoint timeout, no park) until resume.
//
// Several protocols ([host] protocol = ["stewart", "string"]) listen at once,
// each on its own port (or serial device). Setpoints come from one at a time:
// the protocol whose setpoint is newest within [watchdog] reference_timeout
// drives; another's setpoints meanwhile are rejected and counted
// (not_driving()). Commands are taken from every protocol: an operator may
// engage, park or stop whatever streams, and a stop is never refused.
#pragma once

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

// The loop-side half: the ReferenceSource, fed from the ring. Usable without
// sockets (tests push into ring() directly).
class HostReference final : public runtime::ReferenceSource {
 public:
  HostReference(const runtime::RuntimeConfig& cfg, NowFn now) noexcept;

  bool sample(double t, trajectory::PoseSample& out) noexcept override;
  bool finished(double) const noexcept override { return false; }

  // Loop thread: takes setpoints from the ring into the interpolator, up to
  // and including the first command, which is returned (kNone if none).
  Command drain() noexcept;
  SpscRing<Setpoint, 256>& ring() noexcept { return ring_; }
  bool inhibited() const noexcept { return inhibited_; }
  bool streaming() const noexcept { return interp_.streaming(now_()); }
  std::uint64_t ignored_inhibited() const noexcept { return ignored_.load(std::memory_order_relaxed); }
  const Interpolator& interpolator() const noexcept { return interp_; }
  // Setpoints of a protocol that arrived while another one drove.
  std::uint64_t not_driving(Origin o) const noexcept {
    return not_driving_[static_cast<std::size_t>(o)].load(std::memory_order_relaxed);
  }

 private:
  bool sample_cue(trajectory::PoseSample& out) noexcept;

  NowFn now_;
  SpscRing<Setpoint, 256> ring_;
  Interpolator interp_;
  // MDA frames (a cue, not a pose): the on-board washout, stepped once per
  // sample() on the newest cue held, its output scaled into the envelope.
  cueing::Washout washout_;
  cueing::Envelope envelope_;
  Geometry geometry_;
  Setpoint cue_;
  bool mda_ = false;
  std::int64_t cue_timeout_ns_ = 0;
  bool inhibited_ = false;
  bool have_hold_ = false;
  trajectory::PoseSample hold_;
  std::atomic<std::uint64_t> ignored_{0};
  // Which protocol drives: the origin of the newest setpoint taken, and when.
  std::uint8_t driver_ = 0;
  bool have_driver_ = false;
  std::int64_t driver_arrival_ns_ = 0;
  std::array<std::atomic<std::uint64_t>, kOrigins> not_driving_{};
};

// What the loop publishes every cycle for the telemetry thread.
struct LoopSnapshot {
  std::int64_t time_ns = 0;
  std::uint32_t overruns = 0;
  std::uint8_t state = 0, fault = 0, flags = 0;
  std::int8_t fault_leg = -1;
  std::array<double, 6> pose{}, pose_ref{}, q{}, tau{}, dq{}, eps{};
  double max_abs_dq_engaged = 0.0;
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
  // What listens where: "udp 127.0.0.1:7410 (stewart), serial /dev/ttyUSB0 (string)".
  std::string listening() const;
  runtime::ReferenceSource& source() noexcept { return reference_; }

  void on_cycle(runtime::Runtime& rt, const runtime::LogRecord& rec) noexcept;
  void start();
  void stop();
  std::string summary() const;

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
  std::atomic<std::uint64_t> commands_posted_{0};
  std::thread rx_thread_, tx_thread_;
};

}  // namespace stewart::host
