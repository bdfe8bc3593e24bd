// A test peer for the master's safety-line tests: a minimal CiA 401 generic
// I/O module on a FakeTransport, written from docs/can-backend.md ("Safety
// lines") and the issue-25 protocol, not a model of a product. It stands in
// until sim_hal's simulated CiA 401 module is there for these tests (the
// master's tests may then run against that one; this one stays small on
// purpose). What it does: NMT (boot-up after reset communication, start,
// stop), an expedited SDO server with only the objects the protocol names
// (0x1000, 0x1016 sub 1, 0x1017, 0x6000, 0x6200, TPDO1 0x1800/0x1A00, RPDO1
// 0x1400/0x1600: a module without TPDO2..4 and RPDO2..4, so the master's
// disabling of them is answered "no object"), its heartbeat, TPDO1
// event-driven (type 254: on a change, on entering operational, and every
// event timer period), RPDO1 applied at the SYNC (type 1), and its watch on
// the master's heartbeat (late: every output 0). Time is the master's
// FakeClock, read whenever the master sends a frame (every cycle sends one).
// Nothing allocates after construction but the SDO log during the boot.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "fake_bus.hpp"

namespace stewart::test {

class IoModulePeer {
 public:
  IoModulePeer(FakeTransport& bus, const std::int64_t& clock_ns, std::uint8_t node, int groups_in = 1, int groups_out = 1)
      : bus_(bus), clock_ns_(clock_ns), node_(node), groups_in_(groups_in), groups_out_(groups_out) {
    log.reserve(256);
    in.fill(0xFF);  // normally closed circuits, healthy
    auto before = bus_.on_send;  // the drives on the same bus keep getting every frame
    bus_.on_send = [this, before](const Frame& f) {
      if (before) before(f);
      on_frame(f);
    };
    reset_communication(false);  // powered on long ago: its boot-up message unheard
  }

  // Sets one input line; an operational module sends its TPDO1 on the change.
  void set_input(int group, int bit, bool level) {
    std::uint8_t& g = in[static_cast<std::size_t>(group - 1)];
    const std::uint8_t before = g;
    g = level ? static_cast<std::uint8_t>(g | (1u << bit)) : static_cast<std::uint8_t>(g & ~(1u << bit));
    if (g != before) send_tpdo(now_ms());
  }
  std::uint8_t output(int group) const { return out[static_cast<std::size_t>(group - 1)]; }

  std::array<std::uint8_t, 8> in{}, out{};
  std::uint32_t device_type = 0x000F0191;  // CiA 401, digital inputs and outputs
  bool silent = false;       // sends nothing (unplugged, or dead); still listens
  bool tpdo_stopped = false;  // sends no TPDO1 (heartbeats go on)
  std::vector<std::string> log;  // the SDO requests it got: "R 1000:0", "W 1800:2=FE", with " -> ABORT" when it refused
  int tpdos = 0;
  canopen::NmtState nmt = canopen::NmtState::kPreOperational;

 private:
  struct Pdo {
    std::uint32_t cob = 0;
    std::uint8_t type = 254;
    std::uint16_t inhibit = 0, event_ms = 0;
    std::uint8_t count = 0;
    std::array<std::uint32_t, 8> map{};
    bool valid() const { return (cob & 0x80000000u) == 0; }
  };

  double now_ms() const { return static_cast<double>(clock_ns_) * 1e-6; }
  void put(const Frame& f) {
    if (!silent) bus_.deliver(f);
  }

  void reset_communication(bool boot_up = true) {
    producer_ms_ = 0;
    consumer_ = 0;
    tpdo_ = Pdo{canopen::tpdo_id(1, node_), 254, 0, 0, static_cast<std::uint8_t>(groups_in_), {}};
    for (int g = 0; g < groups_in_; ++g) tpdo_.map[static_cast<std::size_t>(g)] = 0x60000008u | static_cast<std::uint32_t>((g + 1) << 8);
    rpdo_ = Pdo{canopen::rpdo_id(1, node_), 255, 0, 0, static_cast<std::uint8_t>(groups_out_), {}};
    for (int g = 0; g < groups_out_; ++g) rpdo_.map[static_cast<std::size_t>(g)] = 0x62000008u | static_cast<std::uint32_t>((g + 1) << 8);
    nmt = canopen::NmtState::kPreOperational;
    watching_ = false;
    if (boot_up) put(canopen::heartbeat(node_, canopen::NmtState::kBootUp));
    last_hb_ms_ = now_ms();
  }

  void on_frame(const Frame& f) {
    const double now = now_ms();
    tick(now);
    canopen::NmtCommand c{};
    std::uint8_t to = 0;
    if (canopen::decode_nmt(f, c, to)) {
      if (to != 0 && to != node_) return;
      if (c == canopen::NmtCommand::kResetCommunication || c == canopen::NmtCommand::kResetNode) reset_communication();
      if (c == canopen::NmtCommand::kStart) {
        nmt = canopen::NmtState::kOperational;
        send_tpdo(now);
      }
      if (c == canopen::NmtCommand::kStop) nmt = canopen::NmtState::kStopped;
      if (c == canopen::NmtCommand::kEnterPreOperational) nmt = canopen::NmtState::kPreOperational;
      return;
    }
    if (canopen::is_sync(f)) {
      if (have_rpdo_) apply_rpdo();
      return;
    }
    std::uint8_t from = 0;
    canopen::NmtState s{};
    if (consumer_ != 0 && canopen::decode_heartbeat(f, from, s) && from == (consumer_ >> 16)) {
      last_master_ms_ = now;
      watching_ = true;
      return;
    }
    if (f.id == canopen::rpdo_id(1, node_) && nmt == canopen::NmtState::kOperational && rpdo_.valid()) {
      rpdo_frame_ = f;
      have_rpdo_ = true;
      if (rpdo_.type >= 254) apply_rpdo();
      return;
    }
    if (f.id == canopen::sdo_request_id(node_) && nmt != canopen::NmtState::kStopped) serve(canopen::decode_sdo(f, false));
  }

  void tick(double now) {
    if (producer_ms_ != 0 && now - last_hb_ms_ >= producer_ms_) {
      last_hb_ms_ = now;
      put(canopen::heartbeat(node_, nmt));
    }
    if (watching_ && now - last_master_ms_ > (consumer_ & 0xFFFF)) {
      watching_ = false;
      out.fill(0);  // the master is gone: outputs off
    }
    if (tpdo_.event_ms != 0 && now - last_tpdo_ms_ >= tpdo_.event_ms) send_tpdo(now);
  }

  void send_tpdo(double now) {
    if (nmt != canopen::NmtState::kOperational || !tpdo_.valid() || tpdo_.count == 0 || tpdo_stopped) return;
    last_tpdo_ms_ = now;
    Frame f;
    f.id = tpdo_.cob & 0x7FF;
    f.len = tpdo_.count;
    for (int k = 0; k < tpdo_.count; ++k) f.data[static_cast<std::size_t>(k)] = in[((tpdo_.map[static_cast<std::size_t>(k)] >> 8) & 0xFF) - 1];
    ++tpdos;
    put(f);
  }

  void apply_rpdo() {
    have_rpdo_ = false;
    if (rpdo_frame_.len < rpdo_.count) return;
    for (int k = 0; k < rpdo_.count; ++k)
      out[((rpdo_.map[static_cast<std::size_t>(k)] >> 8) & 0xFF) - 1] = rpdo_frame_.data[static_cast<std::size_t>(k)];
  }

  // An object's value and size, 0 or an abort code.
  std::uint32_t object(std::uint16_t index, std::uint8_t sub, std::uint32_t*& value, std::uint8_t& size) {
    std::uint32_t& ro = ro_;
    const bool group_sub = sub >= 1 && sub <= 8;
    size = 1;
    switch (index) {
      case 0x1000: ro = device_type; value = &ro; size = 4; return sub == 0 ? 0 : canopen::abort::kNoSubindex;
      case 0x1017: value = &producer_ms_; size = 2; return sub == 0 ? 0 : canopen::abort::kNoSubindex;
      case 0x1016:
        if (sub == 0) { ro = 1; value = &ro; return 0; }
        value = &consumer_; size = 4; return sub == 1 ? 0 : canopen::abort::kNoSubindex;
      case 0x6000:
      case 0x6200: {
        const int groups = index == 0x6000 ? groups_in_ : groups_out_;
        if (sub == 0) { ro = static_cast<std::uint32_t>(groups); value = &ro; return 0; }
        if (!group_sub || sub > groups) return canopen::abort::kNoSubindex;
        scratch_ = (index == 0x6000 ? in : out)[static_cast<std::size_t>(sub - 1)];
        value = &scratch_;
        return 0;
      }
      default: break;
    }
    Pdo* p = index == 0x1800 || index == 0x1A00 ? &tpdo_ : index == 0x1400 || index == 0x1600 ? &rpdo_ : nullptr;
    if (p == nullptr) return canopen::abort::kNoObject;
    if (index == 0x1A00 || index == 0x1600) {
      if (sub == 0) { scratch_ = p->count; value = &scratch_; return 0; }
      if (!group_sub) return canopen::abort::kNoSubindex;
      value = &p->map[static_cast<std::size_t>(sub - 1)]; size = 4; return 0;
    }
    switch (sub) {
      case 1: value = &p->cob; size = 4; return 0;
      case 2: scratch_ = p->type; value = &scratch_; return 0;
      case 3: if (index == 0x1400) break; scratch_ = p->inhibit; value = &scratch_; size = 2; return 0;
      case 5: if (index == 0x1400) break; scratch_ = p->event_ms; value = &scratch_; size = 2; return 0;
      default: break;
    }
    return canopen::abort::kNoSubindex;
  }

  // The CiA 301 rules the master's writes must follow here.
  std::uint32_t store(std::uint16_t index, std::uint8_t sub, std::uint32_t v) {
    std::uint32_t* slot = nullptr;
    std::uint8_t size = 0;
    if (const std::uint32_t code = object(index, sub, slot, size); code != 0) return code;
    if (index == 0x1000 || index == 0x6000 || (index == 0x6200 && sub == 0) || (index == 0x1016 && sub == 0))
      return canopen::abort::kReadOnly;
    if (index == 0x6200) {
      out[static_cast<std::size_t>(sub - 1)] = static_cast<std::uint8_t>(v);
      return 0;
    }
    if (index == 0x1017 || index == 0x1016) {
      *slot = v;
      return 0;
    }
    const bool tx = index == 0x1800 || index == 0x1A00;
    Pdo& p = tx ? tpdo_ : rpdo_;
    if (nmt == canopen::NmtState::kOperational) return canopen::abort::kDeviceState;
    if (index == 0x1A00 || index == 0x1600) {
      if (p.valid()) return canopen::abort::kDeviceState;  // mapping only while the PDO is invalid
      if (sub == 0) {
        if (v > 8) return canopen::abort::kValueRange;
        for (std::uint32_t k = 0; k < v; ++k) {
          const std::uint32_t e = p.map[k];
          const int s = static_cast<int>((e >> 8) & 0xFF);
          if ((e >> 16) != (tx ? 0x6000u : 0x6200u) || (e & 0xFF) != 8 || s < 1 || s > (tx ? groups_in_ : groups_out_))
            return canopen::abort::kCannotMap;
        }
        p.count = static_cast<std::uint8_t>(v);
        return 0;
      }
      if (p.count != 0) return canopen::abort::kDeviceState;  // an entry only while the count is 0
      p.map[static_cast<std::size_t>(sub - 1)] = v;
      return 0;
    }
    switch (sub) {
      case 1:
        if (p.valid() && (v & 0x80000000u) == 0 && (v & 0x7FF) != (p.cob & 0x7FF)) return canopen::abort::kValueRange;
        p.cob = v;
        return 0;
      case 2:
        if (v > 240 && v != 254 && v != 255) return canopen::abort::kValueRange;
        p.type = static_cast<std::uint8_t>(v);
        return 0;
      case 3:
        if (p.valid()) return canopen::abort::kDeviceState;
        p.inhibit = static_cast<std::uint16_t>(v);
        return 0;
      default: p.event_ms = static_cast<std::uint16_t>(v); return 0;
    }
  }

  void serve(const canopen::Sdo& s) {
    char buf[48];
    std::uint32_t code = 0;
    Frame reply;
    if (s.kind == canopen::SdoKind::kUploadRequest) {
      std::snprintf(buf, sizeof buf, "R %04X:%u", s.index, s.sub);
      std::uint32_t* v = nullptr;
      std::uint8_t size = 0;
      code = object(s.index, s.sub, v, size);
      if (code == 0) reply = canopen::sdo_upload_reply(node_, s.index, s.sub, *v, size);
    } else if (s.kind == canopen::SdoKind::kDownloadRequest) {
      std::snprintf(buf, sizeof buf, "W %04X:%u=%X", s.index, s.sub, s.value);
      code = store(s.index, s.sub, s.value);
      if (code == 0) reply = canopen::sdo_download_reply(node_, s.index, s.sub);
    } else {
      std::snprintf(buf, sizeof buf, "? %04X:%u", s.index, s.sub);
      code = canopen::abort::kBadCommand;
    }
    std::string line = buf;
    if (code != 0) {
      std::snprintf(buf, sizeof buf, " -> ABORT %08X", code);
      line += buf;
      reply = canopen::sdo_abort(node_, s.index, s.sub, code, true);
    }
    if (log.size() < log.capacity()) log.push_back(line);
    put(reply);
  }

  FakeTransport& bus_;
  const std::int64_t& clock_ns_;
  std::uint8_t node_;
  int groups_in_, groups_out_;
  std::uint32_t producer_ms_ = 0, consumer_ = 0, scratch_ = 0, ro_ = 0;
  double last_hb_ms_ = 0, last_master_ms_ = 0, last_tpdo_ms_ = 0;
  bool watching_ = false;
  Pdo tpdo_, rpdo_;
  Frame rpdo_frame_;
  bool have_rpdo_ = false;
};

}  // namespace stewart::test
