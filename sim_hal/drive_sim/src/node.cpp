// The CiA 301 side every simulated node shares (see node.hpp).
#include "stewart/drive_sim/node.hpp"

#include <algorithm>
#include <cstring>

#include "stewart/canopen/cia402.hpp"

namespace stewart::drive_sim {

namespace co = canopen;
namespace ab = canopen::abort;
using can::Frame;

namespace {

constexpr std::uint32_t kInvalid = 0x80000000u;
constexpr std::uint32_t kExtended = 0x20000000u;
// Float sums of SYNC periods reach a deadline a hair late or early: a
// nanosecond of slack so a 100 ms timer on a 1 ms clock fires at the 100th.
constexpr double kSlack = 1e-9;

std::uint32_t size_mask(std::uint8_t size) noexcept { return size >= 4 ? 0xFFFFFFFFu : ((1u << (8 * size)) - 1u); }

// COB-IDs a PDO may not use (NMT, SYNC/EMCY range, SDO, NMT error control).
bool restricted_cob_id(std::uint32_t id) noexcept {
  return id <= 0x080 || (id >= 0x581 && id <= 0x5FF) || (id >= 0x601 && id <= 0x67F) || id >= 0x701;
}

bool is_pdo_object(std::uint16_t index) noexcept {
  const std::uint16_t base = index & 0xFF00;
  return (index & 0xFF) < SimulatedNode::kPdos && (base == 0x1400 || base == 0x1600 || base == 0x1800 || base == 0x1A00);
}

}  // namespace

SimulatedNode::SimulatedNode(const NodeSettings& settings, FrameSink& sink) noexcept : node_(settings), sink_(sink) {}

// ------------------------------------------------------------------ resets

void SimulatedNode::reset_communication(double now) noexcept {
  sync_cob_id_ = 0x80;
  sync_period_us_ = 0;
  consumer_ = 0;
  guard_time_ms_ = 0;
  life_time_factor_ = 0;
  guard_toggle_ = false;
  guard_armed_ = false;
  heartbeat_ms_ = node_.heartbeat_ms;
  for (int n = 0; n < kPdos; ++n) {
    Pdo& r = rpdo_[static_cast<std::size_t>(n)];
    Pdo& t = tpdo_[static_cast<std::size_t>(n)];
    r = Pdo{};
    t = Pdo{};
    r.cob_id = co::rpdo_id(n + 1, node_.node) | kInvalid;
    t.cob_id = co::tpdo_id(n + 1, node_.node) | kInvalid;
  }
  communication_defaults();
  for (auto* set : {&rpdo_, &tpdo_})
    for (Pdo& p : *set)
      for (int i = 0; i < p.map.count; ++i) {
        ObjInfo oi;
        co::PdoEntry e = co::decode_mapping(p.raw[static_cast<std::size_t>(i)]);
        if (info(e.index, e.sub, oi) == 0) e.is_signed = oi.is_signed;
        p.map.entry[static_cast<std::size_t>(i)] = e;
      }
  boot(now);
}

void SimulatedNode::boot(double now) noexcept {
  now_ = now;
  const co::NmtState before = nmt_;
  nmt_ = co::NmtState::kBootUp;
  upload_.active = false;
  if (node_.sends_boot_up && !boot_up_suppressed_) send(co::heartbeat(node_.node, co::NmtState::kBootUp));
  nmt_ = co::NmtState::kPreOperational;
  next_heartbeat_ = now + heartbeat_ms_ * 1e-3;
  master_armed_ = false;
  master_lost_ = false;
  on_nmt_change(before);
}

// ------------------------------------------------------------------ frames in

void SimulatedNode::on_frame(const Frame& f, double now) noexcept {
  const std::uint8_t node = node_.node;
  if (co::is_guard_request(f, node)) {
    // Node guarding: answered only while the node's heartbeat is off (CiA
    // 301: a node uses one of the two); each request rearms life guarding.
    now_ = now;
    ++counters_.received;
    if (heartbeat_ms_ != 0 || nmt_ == co::NmtState::kBootUp) return;
    send(co::guard_reply(node, nmt_, guard_toggle_));
    guard_toggle_ = !guard_toggle_;
    guard_seen_ = now;
    guard_armed_ = true;
    if (master_lost_) {
      master_lost_ = false;
      on_master_back();
    }
    return;
  }
  if ((f.flags & (Frame::kError | Frame::kExtended | Frame::kRtr)) != 0 || f.id > 0x7FF) return;
  now_ = now;
  if (f.id == co::kNmtId) {
    co::NmtCommand c{};
    std::uint8_t to = 0;
    if (co::decode_nmt(f, c, to) && (to == 0 || to == node)) {
      ++counters_.received;
      on_nmt(c, now);
    }
    return;
  }
  if (f.id == co::sdo_request_id(node)) {
    ++counters_.received;
    on_sdo(f, now);
    return;
  }
  if (nmt_ == co::NmtState::kOperational) {
    for (Pdo& p : rpdo_) {
      if (!p.valid() || f.id != (p.cob_id & 0x7FF)) continue;
      ++counters_.received;
      ++counters_.rpdos;
      last_rpdo_ = now;
      p.frame = f;
      if (p.event_driven()) {
        unpack_and_apply(p);  // event-driven RPDO: applied on reception
      } else {
        p.pending = true;
      }
      return;
    }
  }
  const std::uint32_t watched = (consumer_ >> 16) & 0xFF;
  if (watched != 0 && (consumer_ & 0xFFFF) != 0 && f.id == co::heartbeat_id(static_cast<std::uint8_t>(watched))) {
    std::uint8_t from = 0;
    co::NmtState s{};
    if (!co::decode_heartbeat(f, from, s)) return;
    ++counters_.received;
    master_seen_ = now;
    master_armed_ = true;
    if (master_lost_) {
      master_lost_ = false;
      on_master_back();
    }
  }
}

void SimulatedNode::on_nmt(co::NmtCommand c, double now) noexcept {
  const co::NmtState before = nmt_;
  switch (c) {
    case co::NmtCommand::kStart:
      if (nmt_ == co::NmtState::kPreOperational || nmt_ == co::NmtState::kStopped) nmt_ = co::NmtState::kOperational;
      break;
    case co::NmtCommand::kStop: nmt_ = co::NmtState::kStopped; break;
    case co::NmtCommand::kEnterPreOperational: nmt_ = co::NmtState::kPreOperational; break;
    case co::NmtCommand::kResetNode:
      reset_application();
      reset_communication(now);
      return;
    case co::NmtCommand::kResetCommunication: reset_communication(now); return;
  }
  if (nmt_ != co::NmtState::kOperational)
    for (Pdo& p : rpdo_) p.pending = false;
  // Entering operational: every event-driven TPDO goes out at once (its
  // first value), then on change and at its event timer.
  if (nmt_ == co::NmtState::kOperational && before != co::NmtState::kOperational)
    for (Pdo& p : tpdo_) p.sent = false;
  if (nmt_ != before) on_nmt_change(before);
}

void SimulatedNode::on_sdo(const Frame& f, double now) noexcept {
  // CiA 301: no SDO in "stopped" (only NMT and heartbeat).
  if (nmt_ == co::NmtState::kStopped || f.len != 8) return;
  ++counters_.sdo_requests;
  const co::Sdo s = co::decode_sdo(f, false);
  const std::uint8_t node = node_.node;
  const auto index = static_cast<std::uint16_t>(co::get_le(&f.data[1], 2));
  const std::uint8_t sub = f.data[3];
  std::uint32_t code = 0;
  const std::uint32_t key = (std::uint32_t{index} << 8) | sub;
  const std::uint32_t any_sub = (std::uint32_t{index} << 8) | kAnySub;
  for (const Refusal& r : refusals_)
    if (r.code != 0 && (r.key == key || r.key == any_sub) && (s.kind == co::SdoKind::kUploadRequest || s.kind == co::SdoKind::kDownloadRequest)) {
      ++counters_.sdo_aborts;
      send(co::sdo_abort(node, index, sub, r.code, true));
      return;
    }
  if (s.kind != co::SdoKind::kUploadSegmentRequest) upload_.active = false;  // anything else ends it
  if (s.kind == co::SdoKind::kUploadSegmentRequest) {
    if (!upload_.active) {
      code = ab::kBadCommand;  // no upload in progress
    } else if (s.toggle != upload_.toggle) {
      upload_.active = false;
      code = ab::kToggle;
    } else {
      const std::size_t n = std::min<std::size_t>(7, upload_.length - upload_.offset);
      const bool last = upload_.offset + n == upload_.length;
      send(co::sdo_upload_segment(node, upload_.toggle,
                                  std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(upload_.data) + upload_.offset, n),
                                  last));
      upload_.offset += n;
      upload_.toggle = !upload_.toggle;
      upload_.active = !last;
      return;
    }
    ++counters_.sdo_aborts;
    send(co::sdo_abort(node, upload_.index, upload_.sub, code, true));
    return;
  }
  if (s.kind == co::SdoKind::kUploadRequest) {
    if (const char* text = string_object(s.index)) {
      const std::size_t n = std::strlen(text);
      if (s.sub != 0) {
        code = ab::kNoSubindex;
      } else if (n <= 4) {
        std::uint32_t v = 0;
        for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(text[i])) << (8 * i);
        send(co::sdo_upload_reply(node, s.index, s.sub, v, static_cast<std::uint8_t>(n == 0 ? 1 : n)));
        return;
      } else {
        upload_ = Upload{true, s.index, s.sub, text, n, 0, false};
        send(co::sdo_upload_reply_segmented(node, s.index, s.sub, static_cast<std::uint32_t>(n)));
        return;
      }
      ++counters_.sdo_aborts;
      send(co::sdo_abort(node, index, sub, code, true));
      return;
    }
  }
  switch (s.kind) {
    case co::SdoKind::kUploadRequest: {
      std::uint32_t value = 0;
      std::uint8_t size = 0;
      code = read_object(s.index, s.sub, value, size);
      if (code == 0) {
        send(co::sdo_upload_reply(node, s.index, s.sub, value, size));
        return;
      }
      break;
    }
    case co::SdoKind::kDownloadRequest:
      code = write_object(s.index, s.sub, s.value, s.size, now);
      if (code == 0) {
        send(co::sdo_download_reply(node, s.index, s.sub));
        return;
      }
      break;
    case co::SdoKind::kAbort: return;  // the client gave up; nothing in progress here
    default: code = ab::kBadCommand; break;  // segmented downloads (no object takes one), block transfers, unknown specifiers
  }
  ++counters_.sdo_aborts;
  send(co::sdo_abort(node, index, sub, code, true));
}

// ------------------------------------------------------------------ object dictionary

std::uint32_t SimulatedNode::info(std::uint16_t index, std::uint8_t sub, ObjInfo& o) const noexcept {
  auto single = [&](std::uint8_t size, bool rw, std::uint8_t map) -> std::uint32_t {
    if (sub != 0) return ab::kNoSubindex;
    o = ObjInfo{size, rw, map, false};
    return 0;
  };
  switch (index) {
    case co::od::kDeviceType: return single(4, false, 0);
    case co::od::kErrorRegister: return single(1, false, 2);
    case co::od::kSyncCobId: return single(4, true, 0);
    case co::od::kSyncPeriod: return single(4, true, 0);
    case co::od::kConsumerHeartbeat:
      if (sub > 1) return ab::kNoSubindex;
      o = sub == 0 ? ObjInfo{1, false, 0, false} : ObjInfo{4, true, 0, false};
      return 0;
    case co::od::kProducerHeartbeat: return single(2, true, 0);
    case co::od::kGuardTime: return single(2, true, 0);
    case co::od::kLifeTimeFactor: return single(1, true, 0);
    case co::od::kIdentity:
      if (sub > 4) return ab::kNoSubindex;
      o = sub == 0 ? ObjInfo{1, false, 0, false} : ObjInfo{4, false, 0, false};
      return 0;
    default: break;
  }
  if (!is_pdo_object(index)) return (index >= 0x1000 && index < 0x2000) ? ab::kNoObject : app_info(index, sub, o);
  const std::uint16_t base = index & 0xFF00;
  if (base == 0x1400 || base == 0x1800) {
    const bool tpdo = base == 0x1800;
    switch (sub) {
      case 0: o = ObjInfo{1, false, 0, false}; return 0;
      case 1: o = ObjInfo{4, true, 0, false}; return 0;
      case 2: o = ObjInfo{1, true, 0, false}; return 0;
      case 3:
      case 5:
        if (!tpdo) return ab::kNoSubindex;
        o = ObjInfo{2, true, 0, false};
        return 0;
      default: return ab::kNoSubindex;
    }
  }
  if (sub == 0) {
    o = ObjInfo{1, true, 0, false};
    return 0;
  }
  if (sub <= co::PdoMap::kMaxEntries) {
    o = ObjInfo{4, true, 0, false};
    return 0;
  }
  return ab::kNoSubindex;
}

std::uint32_t SimulatedNode::read_object(std::uint16_t index, std::uint8_t sub, std::uint32_t& value, std::uint8_t& size) const noexcept {
  ObjInfo o;
  if (const std::uint32_t code = info(index, sub, o); code != 0) return code;
  size = o.size;
  std::uint32_t v = 0;
  switch (index) {
    case co::od::kDeviceType: v = node_.device_type; break;
    case co::od::kErrorRegister: v = error_register(); break;
    case co::od::kSyncCobId: v = sync_cob_id_; break;
    case co::od::kSyncPeriod: v = sync_period_us_; break;
    case co::od::kConsumerHeartbeat: v = sub == 0 ? 1u : consumer_; break;
    case co::od::kProducerHeartbeat: v = heartbeat_ms_; break;
    case co::od::kGuardTime: v = guard_time_ms_; break;
    case co::od::kLifeTimeFactor: v = life_time_factor_; break;
    case co::od::kIdentity:
      switch (sub) {
        case 0: v = 4; break;
        case 1: v = node_.vendor_id; break;
        case 2: v = node_.product_code; break;
        case 3: v = node_.revision; break;
        default: v = node_.node; break;  // serial number
      }
      break;
    default:
      if (is_pdo_object(index)) {
        const std::uint16_t base = index & 0xFF00;
        const Pdo& p = (base == 0x1400 || base == 0x1600) ? rpdo_[index & 0xFF] : tpdo_[index & 0xFF];
        if (base == 0x1400 || base == 0x1800) {
          switch (sub) {
            case 0: v = base == 0x1400 ? 2u : 5u; break;
            case 1: v = p.cob_id; break;
            case 2: v = p.type; break;
            case 3: v = p.inhibit; break;
            default: v = p.event_timer; break;
          }
        } else {
          v = sub == 0 ? p.map.count : p.raw[static_cast<std::size_t>(sub - 1)];
        }
      } else {
        v = app_read(index, sub);
      }
      break;
  }
  value = v & size_mask(size);
  return 0;
}

std::uint32_t SimulatedNode::write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size, double now) noexcept {
  now_ = now;
  ObjInfo o;
  if (const std::uint32_t code = info(index, sub, o); code != 0) return code;
  if (!o.writable) return ab::kReadOnly;
  if (size != 0 && size != o.size) return ab::kLengthMismatch;
  value &= size_mask(o.size);
  switch (index) {
    case co::od::kSyncCobId:
      // This node consumes SYNC on 0x080 and never produces it.
      if ((value & 0x40000000u) != 0 || (value & kExtended) != 0 || (value & 0x7FF) != co::kSyncId) return ab::kValueRange;
      sync_cob_id_ = value;
      return 0;
    case co::od::kSyncPeriod: sync_period_us_ = value; return 0;
    case co::od::kConsumerHeartbeat: {
      const std::uint32_t watched = (value >> 16) & 0xFF;
      if ((value >> 24) != 0 || watched > co::kMaxNode) return ab::kValueRange;
      consumer_ = value;
      master_armed_ = false;
      master_lost_ = false;
      return 0;
    }
    case co::od::kGuardTime:
      guard_time_ms_ = static_cast<std::uint16_t>(value);
      guard_armed_ = false;
      return 0;
    case co::od::kLifeTimeFactor:
      life_time_factor_ = static_cast<std::uint8_t>(value);
      guard_armed_ = false;
      return 0;
    case co::od::kProducerHeartbeat:
      heartbeat_ms_ = static_cast<std::uint16_t>(value);
      next_heartbeat_ = now + heartbeat_ms_ * 1e-3;
      return 0;
    default: break;
  }
  if (!is_pdo_object(index)) return app_write(index, sub, value, now);
  // PDO parameters: changed in pre-operational only.
  if (nmt_ == co::NmtState::kOperational) return ab::kDeviceState;
  const std::uint16_t base = index & 0xFF00;
  const int n = (index & 0xFF) | ((base == 0x1600 || base == 0x1A00) ? 0x100 : 0);
  return write_pdo(base == 0x1400 || base == 0x1600, n, sub, value);
}

std::uint32_t SimulatedNode::check_entry(std::uint32_t mapping, bool rpdo) const noexcept {
  const co::PdoEntry e = co::decode_mapping(mapping);
  ObjInfo o;
  if (info(e.index, e.sub, o) != 0) return ab::kCannotMap;
  if (o.map != (rpdo ? 1 : 2) || e.bits != 8 * o.size) return ab::kCannotMap;
  return 0;
}

// n: PDO number 0..3, plus 0x100 for the mapping object.
std::uint32_t SimulatedNode::write_pdo(bool rpdo, int n, std::uint8_t sub, std::uint32_t value) noexcept {
  const bool mapping = (n & 0x100) != 0;
  Pdo& p = rpdo ? rpdo_[static_cast<std::size_t>(n & 0xFF)] : tpdo_[static_cast<std::size_t>(n & 0xFF)];
  if (!mapping) {
    switch (sub) {
      case 1: {
        if ((value & kExtended) != 0) return ab::kValueRange;  // 11-bit identifiers only
        const bool valid = (value & kInvalid) == 0;
        const std::uint32_t id = value & 0x7FF;
        if (valid && restricted_cob_id(id)) return ab::kValueRange;
        // CiA 301: the identifier of a valid PDO cannot change; make it invalid first.
        if (valid && p.valid() && id != (p.cob_id & 0x7FF)) return ab::kValueRange;
        p.cob_id = value;
        p.syncs = 0;
        p.pending = false;
        p.sent = false;
        return 0;
      }
      case 2:
        if (value > 240 && value != 254 && value != 255) return ab::kValueRange;
        p.type = static_cast<std::uint8_t>(value);
        p.syncs = 0;
        return 0;
      case 3:
        if (p.valid()) return ab::kDeviceState;  // inhibit time: only while the PDO is invalid
        p.inhibit = static_cast<std::uint16_t>(value);
        return 0;
      default: p.event_timer = static_cast<std::uint16_t>(value); return 0;
    }
  }
  // Mapping: only while the PDO is invalid (COB-ID bit 31 set).
  if (p.valid()) return ab::kDeviceState;
  if (sub == 0) {
    if (value > co::PdoMap::kMaxEntries) return ab::kValueRange;
    int bits = 0;
    for (std::uint32_t i = 0; i < value; ++i) {
      if (const std::uint32_t code = check_entry(p.raw[i], rpdo); code != 0) return code;
      bits += static_cast<int>(p.raw[i] & 0xFF);
    }
    if (bits > 64) return ab::kPdoTooLong;
    p.map = co::PdoMap{};
    p.map.count = static_cast<std::uint8_t>(value);
    for (std::uint32_t i = 0; i < value; ++i) {
      co::PdoEntry e = co::decode_mapping(p.raw[i]);
      ObjInfo o;
      if (info(e.index, e.sub, o) == 0) e.is_signed = o.is_signed;
      p.map.entry[i] = e;
    }
    return 0;
  }
  // An entry: only while the count is 0 (the re-mapping sequence).
  if (p.map.count != 0) return ab::kDeviceState;
  if (value != 0)
    if (const std::uint32_t code = check_entry(value, rpdo); code != 0) return code;
  p.raw[static_cast<std::size_t>(sub - 1)] = value;
  return 0;
}

const char* SimulatedNode::string_object(std::uint16_t index) const noexcept {
  switch (index) {
    case co::od::kDeviceName: return node_.device_name;
    case co::od::kHardwareVersion: return node_.hardware_version;
    case co::od::kSoftwareVersion: return node_.software_version;
    default: return nullptr;
  }
}

void SimulatedNode::refuse_object(std::uint16_t index, std::uint8_t sub, std::uint32_t abort_code) noexcept {
  const std::uint32_t key = (std::uint32_t{index} << 8) | sub;
  for (Refusal& r : refusals_)
    if (r.code != 0 && r.key == key) {
      r.code = abort_code;
      return;
    }
  for (Refusal& r : refusals_)
    if (r.code == 0) {
      r = Refusal{key, abort_code};
      return;
    }
}

// ------------------------------------------------------------------ PDOs

void SimulatedNode::unpack_and_apply(Pdo& p) noexcept {
  std::array<std::int64_t, co::PdoMap::kMaxEntries> values{};
  if (!co::pdo_unpack(p.map, p.frame, values)) {
    ++counters_.rpdo_length_errors;
    return;
  }
  apply_rpdo(p.map, std::span<const std::int64_t>(values.data(), p.map.count));
}

bool SimulatedNode::sync_received(double now) noexcept {
  now_ = now;
  ++counters_.syncs;
  ++counters_.received;
  bool applied = false;
  if (nmt_ == co::NmtState::kOperational)
    for (Pdo& p : rpdo_)
      if (p.pending) {
        p.pending = false;
        applied = true;
        unpack_and_apply(p);
      }
  return applied;
}

bool SimulatedNode::tpdo_frame(const Pdo& p, Frame& f) const noexcept {
  std::array<std::int64_t, co::PdoMap::kMaxEntries> values{};
  for (int i = 0; i < p.map.count; ++i) {
    const co::PdoEntry& e = p.map.entry[static_cast<std::size_t>(i)];
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    read_object(e.index, e.sub, v, size);
    values[static_cast<std::size_t>(i)] = v;
  }
  if (!co::pdo_pack(p.map, values, f)) return false;
  f.id = p.cob_id & 0x7FF;
  return true;
}

void SimulatedNode::transmit_tpdos(double now, bool at_sync) noexcept {
  now_ = now;
  if (nmt_ != co::NmtState::kOperational) return;
  for (Pdo& p : tpdo_) {
    if (!p.valid()) continue;
    if (!p.event_driven()) {
      // Synchronous: type n every n-th SYNC (type 0, acyclic, at every one).
      if (!at_sync) continue;
      if (p.type >= 1) {
        if (++p.syncs < p.type) continue;
        p.syncs = 0;
      }
      Frame f;
      if (tpdo_frame(p, f)) send_tpdo(f);
      continue;
    }
    // Event-driven: a change once the inhibit time since the last one has
    // passed, or the event timer with nothing changed; the first at once.
    Frame f;
    if (!tpdo_frame(p, f)) continue;
    const double since = now - p.sent_at + kSlack;
    const bool changed = !p.sent || f != p.frame;
    const bool due = !p.sent || (changed && since >= p.inhibit * 1e-4) || (p.event_timer != 0 && since >= p.event_timer * 1e-3);
    if (!due) continue;
    p.frame = f;
    p.sent = true;
    p.sent_at = now;
    send_tpdo(f);
  }
}

// ------------------------------------------------------------------ timers

void SimulatedNode::tick_communication(double now) noexcept {
  now_ = now;
  const std::uint32_t hb_ms = consumer_ & 0xFFFF;
  if (hb_ms != 0 && master_armed_ && !master_lost_ && now - master_seen_ > hb_ms * 1e-3) {
    master_lost_ = true;
    on_master_lost(now);
  }
  const double life = guard_time_ms_ * 1e-3 * life_time_factor_;
  if (life > 0.0 && guard_armed_ && !master_lost_ && now - guard_seen_ > life) {
    master_lost_ = true;
    on_master_lost(now);  // life guard error
  }
  if (heartbeat_ms_ != 0 && now >= next_heartbeat_) {
    const double period = heartbeat_ms_ * 1e-3;
    next_heartbeat_ += period;
    if (next_heartbeat_ <= now) next_heartbeat_ = now + period;
    if (heartbeat_stopped_) {
      ++counters_.suppressed;
    } else {
      send(co::heartbeat(node_.node, nmt_));
    }
  }
  transmit_tpdos(now, false);
}

// ------------------------------------------------------------------ frames out

void SimulatedNode::send(const Frame& f) noexcept {
  if (silent_ || bus_off_) {
    ++counters_.suppressed;
    return;
  }
  ++counters_.sent;
  sink_.send(f);
}

void SimulatedNode::send_emcy(std::uint16_t code) noexcept {
  if (nmt_ == co::NmtState::kStopped) return;  // CiA 301: no EMCY in "stopped"
  ++counters_.emcys;
  co::Emcy e;
  e.code = code;
  e.error_register = error_register();
  send(co::emcy(node_.node, e));
}

}  // namespace stewart::drive_sim
