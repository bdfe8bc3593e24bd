// An in-process CAN bus for the master's tests: FakeTransport is the
// master's end; SimDrives are the drives on it, which answer every frame the
// master sends at once (on the same thread), so boot and cycles run
// deterministically without sockets or threads. The cyclic path of both
// sides allocates nothing (fixed rings), so the allocation test can run on
// it.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "stewart/can/transport.hpp"
#include "stewart/canopen/canopen.hpp"
#include "stewart/canopen/cia402.hpp"
#include "stewart/drive_sim/drive.hpp"
#include "stewart/hal/actuators.hpp"

namespace stewart::test {

using can::Frame;

class FakeTransport final : public can::Transport {
 public:
  explicit FakeTransport(std::string name) : name_(std::move(name)) { log.reserve(4096); }
  const std::string& name() const noexcept override { return name_; }
  can::SendStatus send(const Frame& f) noexcept override {
    if (busy_left > 0) {
      --busy_left;
      ++c_.busy;
      ++busy_calls;
      return can::SendStatus::kBusy;
    }
    ++c_.sent;
    if (record && log.size() < log.capacity()) log.push_back(f);
    if (on_send) on_send(f);
    if (on_send && repeat_out && repeat_out(f)) on_send(f);  // the wire's copy, not the master's
    return can::SendStatus::kSent;
  }
  bool receive(Frame& out) noexcept override {
    if (head_ == tail_) return false;
    out = ring_[head_ % ring_.size()];
    ++head_;
    if (out.is_error())
      ++c_.error_frames;
    else
      ++c_.received;
    return true;
  }
  bool wait(std::int64_t) noexcept override { return head_ != tail_; }
  int fd() const noexcept override { return -1; }
  const can::TransportCounters& counters() const noexcept override { return c_; }

  // What the other nodes put on the wire for the master.
  void deliver(const Frame& sent) noexcept {
    Frame f = sent;
    if (rewrite_in) rewrite_in(f);
    for (int copies = repeat_in && repeat_in(f) ? 2 : 1; copies > 0; --copies) {
      if (tail_ - head_ >= ring_.size()) return;  // overflow: dropped
      ring_[tail_ % ring_.size()] = f;
      ++tail_;
    }
  }

  std::function<void(const Frame&)> on_send;
  // A bus that repeats frames (the user-space bus once did; on a real bus a
  // frame whose last bit a receiver saw corrupted is sent again, and the
  // others get it twice): a frame the master sends, or one the drives put
  // on the wire for it, arrives twice when the predicate says so.
  std::function<bool(const Frame&)> repeat_out, repeat_in;
  // Changes what a node sends before the master gets it: a test's stand-in
  // for what the drive model does not do (a drive's 0x60FD bits other than
  // its home switch, until SimulatedDrive has them).
  std::function<void(Frame&)> rewrite_in;
  std::vector<Frame> log;  // frames the master sent (while record)
  bool record = true;
  int busy_left = 0;       // the next sends fail with kBusy
  int busy_calls = 0;

 private:
  std::string name_;
  can::TransportCounters c_;
  std::array<Frame, 1024> ring_{};
  std::size_t head_ = 0, tail_ = 0;
};

// The drives on one FakeTransport: drive_sim::SimulatedDrive, the one model
// of a CiA 402 drive that stewart-drive-sim runs too (object dictionary, SDO
// server, NMT, PDO mapping and packing, heartbeat, EMCY, power machine,
// watchdog). Each frame the master sends reaches them at once, on the same
// thread; at a SYNC each drive applies its RPDOs, acts on a leg that stands
// where the test puts it (position, velocity: `sample`) and sends its TPDOs.
// Time is the master's FakeClock. Nothing allocates after add().
class SimDrives final : public drive_sim::FrameSink {
 public:
  SimDrives(FakeTransport& bus, const std::int64_t& clock_ns) : bus_(bus), clock_ns_(clock_ns) {
    drives_.reserve(8);
    bus_.on_send = [this](const Frame& f) { on_frame(f); };
  }

  // A drive at `node`, powered on long ago (its boot-up message unheard):
  // pre-operational, waiting for the master. `setup` changes its settings.
  drive_sim::SimulatedDrive& add(std::uint8_t node, const std::function<void(drive_sim::DriveSettings&)>& setup = {}) {
    drive_sim::DriveSettings s;
    s.node = node;
    s.scaling.zero_offset = 3.0;
    if (setup) setup(s);
    auto e = std::make_unique<Entry>(s, *this);
    e->controlwords.reserve(200000);
    muted_ = true;
    e->drive.power_on(now());
    muted_ = false;
    drives_.push_back(std::move(e));
    return drives_.back()->drive;
  }
  drive_sim::SimulatedDrive& drive(std::uint8_t node) { return entry(node).drive; }
  // The leg under the drive at `node` (its force is what the drive applies).
  sim::LegSample& sample(std::uint8_t node) { return entry(node).sample; }
  // The controlword each SYNC left applied, from the first RPDO on.
  std::vector<std::uint16_t>& controlwords(std::uint8_t node) { return entry(node).controlwords; }
  void for_each(const std::function<void(drive_sim::SimulatedDrive&, std::vector<std::uint16_t>&)>& f) {
    for (auto& e : drives_) f(e->drive, e->controlwords);
  }

  void send(const Frame& f) noexcept override {
    if (!muted_) bus_.deliver(f);
  }

 private:
  struct Entry {
    Entry(const drive_sim::DriveSettings& s, drive_sim::FrameSink& sink) : drive(s, sink) {
      sample.position = 3.0 + 1000 / s.scaling.counts_per_metre;  // 1000 counts
    }
    drive_sim::SimulatedDrive drive;
    sim::LegSample sample;
    std::vector<std::uint16_t> controlwords;
  };
  Entry& entry(std::uint8_t node) {
    for (auto& e : drives_)
      if (e->drive.node() == node) return *e;
    return *drives_.front();
  }
  double now() const noexcept { return static_cast<double>(clock_ns_) * 1e-9; }
  void on_frame(const Frame& f) noexcept {
    const double t = now();
    for (auto& e : drives_) e->drive.on_frame(f, t);
    if (!canopen::is_sync(f)) return;
    for (auto& e : drives_) {
      e->drive.on_sync(t);
      if (e->drive.counters().rpdos > 0 && e->controlwords.size() < e->controlwords.capacity())
        e->controlwords.push_back(e->drive.controlword());
      sim::LegSample s = e->sample;
      s.force = e->drive.actuator_force(s, t);
      e->drive.transmit(s, t);
    }
  }

  FakeTransport& bus_;
  const std::int64_t& clock_ns_;
  std::vector<std::unique_ptr<Entry>> drives_;
  bool muted_ = false;
};

class FakeClock final : public hal::Clock {
 public:
  std::int64_t now_ns() noexcept override { return now; }
  void sleep_until(std::int64_t d) noexcept override {
    if (d > now) now = d;
  }
  std::int64_t now = 1'000'000'000;
};

}  // namespace stewart::test
