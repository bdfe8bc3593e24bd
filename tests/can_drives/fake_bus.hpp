// An in-process CAN bus for the master's tests: FakeTransport is the
// master's end; FakeDrives answers every frame the master sends at once (on
// the same thread), as CiA 402 drives with an object dictionary would, so
// boot and cycles run deterministically without sockets or threads. The
// cyclic path of both sides allocates nothing (fixed rings), so the
// allocation test can run on it.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "stewart/can/transport.hpp"
#include "stewart/canopen/canopen.hpp"
#include "stewart/canopen/cia402.hpp"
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
  void deliver(const Frame& f) noexcept {
    if (tail_ - head_ >= ring_.size()) return;  // overflow: dropped
    ring_[tail_ % ring_.size()] = f;
    ++tail_;
  }

  std::function<void(const Frame&)> on_send;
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

// Simulated CiA 402 drives on one FakeTransport.
class FakeDrives {
 public:
  struct Drive {
    std::uint8_t node = 1;
    bool silent = false;          // answers nothing (not there)
    bool heartbeats = true;       // sends heartbeats every heartbeat_every SYNCs
    int heartbeat_every = 20;
    std::map<std::uint32_t, std::uint32_t> od;  // (index << 8 | sub) -> value
    canopen::DrivePowerMachine power;
    bool operational = false;
    std::uint16_t rpdo_cw = 0;
    std::int16_t rpdo_torque = 0;
    bool have_rpdo = false;
    std::int32_t position_counts = 1000;
    std::int32_t velocity_counts = 0;
    std::int16_t torque_actual = 0;
    std::uint32_t syncs = 0;
    std::vector<std::uint16_t> controlwords;  // applied at each SYNC (reserved)
    bool fault_on_next_sync = false;
    std::uint16_t fault_code = 0;
  };

  explicit FakeDrives(FakeTransport& bus) : bus_(bus) {
    drives_.reserve(8);  // add() hands out references
    bus_.on_send = [this](const Frame& f) { on_frame(f); };
  }

  Drive& add(std::uint8_t node) {
    Drive d;
    d.node = node;
    auto& od = d.od;
    od[key(0x1000, 0)] = 0x00020192;  // CiA 402, servo
    od[key(0x6502, 0)] = canopen::supported_mode_bit(8) | canopen::supported_mode_bit(10);
    od[key(0x6076, 0)] = 10000;  // 10 N m in mN m
    od[key(0x6061, 0)] = 0;
    d.controlwords.reserve(200000);
    drives_.push_back(std::move(d));
    return drives_.back();
  }
  Drive& drive(std::uint8_t node) {
    for (auto& d : drives_)
      if (d.node == node) return d;
    return drives_.front();
  }
  // A drive fault: EMCY now, statusword fault from the next SYNC.
  void fault(std::uint8_t node, std::uint16_t code) {
    Drive& d = drive(node);
    d.power.fault();
    d.fault_code = code;
    canopen::Emcy e;
    e.code = code;
    e.error_register = 0x01;
    bus_.deliver(canopen::emcy(node, e));
  }
  std::vector<Drive>& all() { return drives_; }

  static std::uint32_t key(std::uint16_t index, std::uint8_t sub) { return (std::uint32_t{index} << 8) | sub; }

 private:
  void on_frame(const Frame& f) {
    if (f.id == canopen::kNmtId) {
      canopen::NmtCommand c{};
      std::uint8_t node = 0;
      if (!canopen::decode_nmt(f, c, node)) return;
      for (auto& d : drives_) {
        if (d.silent || (node != 0 && node != d.node)) continue;
        if (c == canopen::NmtCommand::kResetCommunication || c == canopen::NmtCommand::kResetNode) {
          d.operational = false;
          bus_.deliver(canopen::heartbeat(d.node, canopen::NmtState::kBootUp));
        } else if (c == canopen::NmtCommand::kStart) {
          d.operational = true;
        }
      }
      return;
    }
    if (canopen::is_sync(f)) {
      for (auto& d : drives_) on_sync(d);
      return;
    }
    const canopen::CobInfo ci = canopen::classify(f.id);
    for (auto& d : drives_) {
      if (d.silent || ci.node != d.node) continue;
      if (ci.kind == canopen::CobKind::kSdoRequest) on_sdo(d, f);
      if (ci.kind == canopen::CobKind::kRpdo && ci.pdo == 1 && d.operational && f.len >= 4) {
        d.rpdo_cw = static_cast<std::uint16_t>(canopen::get_le(f.data.data(), 2));
        d.rpdo_torque = static_cast<std::int16_t>(canopen::get_le(f.data.data() + 2, 2));
        d.have_rpdo = true;
      }
    }
  }

  void on_sdo(Drive& d, const Frame& f) {
    const canopen::Sdo s = canopen::decode_sdo(f, false);
    const std::uint32_t k = key(s.index, s.sub);
    if (s.kind == canopen::SdoKind::kUploadRequest) {
      auto it = d.od.find(k);
      if (it == d.od.end()) {
        bus_.deliver(canopen::sdo_abort(d.node, s.index, s.sub, canopen::abort::kNoObject, true));
        return;
      }
      bus_.deliver(canopen::sdo_upload_reply(d.node, s.index, s.sub, it->second, 4));
    } else if (s.kind == canopen::SdoKind::kDownloadRequest) {
      if (auto it = abort_on.find(k); it != abort_on.end()) {
        bus_.deliver(canopen::sdo_abort(d.node, s.index, s.sub, it->second, true));
        return;
      }
      d.od[k] = s.value;
      if (s.index == 0x6060) d.od[key(0x6061, 0)] = s.value;
      bus_.deliver(canopen::sdo_download_reply(d.node, s.index, s.sub));
    }
  }

  std::uint32_t value_of(const Drive& d, std::uint32_t mapping) const {
    switch (mapping >> 16) {
      case 0x6041: return d.power.statusword();
      case 0x6064: return static_cast<std::uint32_t>(d.position_counts);
      case 0x606C: return static_cast<std::uint32_t>(d.velocity_counts);
      case 0x6077: return static_cast<std::uint32_t>(static_cast<std::uint16_t>(d.torque_actual));
      default: return 0;
    }
  }

  void send_tpdo(const Drive& d, int n) {
    const std::uint16_t comm = static_cast<std::uint16_t>(0x1800 + n - 1), map = static_cast<std::uint16_t>(0x1A00 + n - 1);
    auto cob = d.od.find(key(comm, 1));
    if (cob == d.od.end() || (cob->second & 0x80000000u) != 0) return;
    auto cnt = d.od.find(key(map, 0));
    if (cnt == d.od.end()) return;
    canopen::PdoMap m;
    std::array<std::int64_t, 8> v{};
    m.count = static_cast<std::uint8_t>(cnt->second);
    for (int i = 0; i < m.count; ++i) {
      const std::uint32_t e = d.od.find(key(map, static_cast<std::uint8_t>(i + 1)))->second;
      m.entry[static_cast<std::size_t>(i)] = canopen::decode_mapping(e);
      v[static_cast<std::size_t>(i)] = value_of(d, e);
    }
    Frame f;
    f.id = cob->second & 0x7FF;
    canopen::pdo_pack(m, std::span<const std::int64_t>(v.data(), m.count), f);
    bus_.deliver(f);
  }

  void on_sync(Drive& d) {
    if (d.silent || !d.operational) return;
    ++d.syncs;
    d.power.update();
    if (d.have_rpdo) {
      const bool was_fault = d.power.state() == canopen::PowerState::kFault;
      d.power.controlword(d.rpdo_cw);
      if (d.controlwords.size() < d.controlwords.capacity()) d.controlwords.push_back(d.rpdo_cw);
      if (was_fault && d.power.state() != canopen::PowerState::kFault) {
        bus_.deliver(canopen::emcy(d.node, canopen::Emcy{}));  // error reset
        d.fault_code = 0;
      }
    }
    d.torque_actual = d.power.torque_enabled() ? d.rpdo_torque : 0;
    send_tpdo(d, 1);
    send_tpdo(d, 2);
    if (d.heartbeats && d.heartbeat_every > 0 && d.syncs % static_cast<std::uint32_t>(d.heartbeat_every) == 0)
      bus_.deliver(canopen::heartbeat(d.node, canopen::NmtState::kOperational));
  }

 public:
  std::map<std::uint32_t, std::uint32_t> abort_on;  // downloads to these objects abort with this code

 private:
  FakeTransport& bus_;
  std::vector<Drive> drives_;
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
