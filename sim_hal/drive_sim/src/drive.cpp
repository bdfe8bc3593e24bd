// One simulated CiA 402 drive (see drive.hpp).
#include "stewart/drive_sim/drive.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <span>
#include <limits>
#include <numbers>

namespace stewart::drive_sim {

namespace co = canopen;
namespace ab = canopen::abort;
using can::Frame;

namespace {

constexpr std::uint32_t kInvalid = 0x80000000u;
constexpr std::uint32_t kExtended = 0x20000000u;

std::int16_t saturate_i16(double x) noexcept {
  if (!std::isfinite(x)) return 0;
  const double r = std::round(x);
  if (r >= 32767.0) return 32767;
  if (r <= -32768.0) return -32768;
  return static_cast<std::int16_t>(r);
}

std::uint32_t size_mask(std::uint8_t size) noexcept { return size >= 4 ? 0xFFFFFFFFu : ((1u << (8 * size)) - 1u); }

// COB-IDs a PDO may not use (NMT, SYNC/EMCY range, SDO, NMT error control).
bool restricted_cob_id(std::uint32_t id) noexcept {
  return id <= 0x080 || (id >= 0x581 && id <= 0x5FF) || (id >= 0x601 && id <= 0x67F) || id >= 0x701;
}

}  // namespace

SimulatedDrive::SimulatedDrive(const DriveSettings& settings, FrameSink& sink) noexcept
    : settings_(settings), sink_(sink), mech_(settings.brake_capacity, settings.brake_engage_delay) {
  reset_application();
  // Communication objects at their defaults, without the boot-up message
  // (power_on() sends it).
  sync_cob_id_ = 0x80;
  max_torque_ = static_cast<std::uint16_t>(settings_.scaling.max_torque_permille);
}

// ------------------------------------------------------------------ resets

void SimulatedDrive::reset_application() noexcept {
  machine_ = co::DrivePowerMachine{};
  machine_.update();  // not ready to switch on -> switch on disabled
  mode_ = 0;
  target_torque_ = 0;
  quick_stop_option_ = 6;
  max_torque_ = static_cast<std::uint16_t>(settings_.scaling.max_torque_permille);
  user_data_ = {};
  comm_stop_ = false;
  quick_stop_deceleration_ = 0;  // its own: the hold stops the leg at once
  mech_.set_quick_stop_deceleration(0.0);
  homing_ = Homing::kIdle;
  homing_method_ = 0;
  homing_speed_ = {};
  homing_acceleration_ = 0;
  home_offset_ = 0;
  homing_bit_ = homing_start_ = false;
  // The encoder: an incremental one starts counting from 0 where the leg is.
  encoder_shift_ = 0;
  encoder_unset_ = settings_.incremental_encoder;
  if (persistent_ && fault_code_ != 0) {
    machine_.fault();
    machine_.update();
  } else {
    fault_code_ = 0;
    persistent_ = false;
  }
}

void SimulatedDrive::reset_communication(double now) noexcept {
  const std::uint32_t node = settings_.node;
  sync_cob_id_ = 0x80;
  sync_period_us_ = 0;
  consumer_ = 0;
  guard_time_ms_ = 0;
  life_time_factor_ = 0;
  guard_toggle_ = false;
  guard_armed_ = false;
  heartbeat_ms_ = settings_.heartbeat_ms;
  for (int n = 0; n < kPdos; ++n) {
    Pdo& r = rpdo_[static_cast<std::size_t>(n)];
    Pdo& t = tpdo_[static_cast<std::size_t>(n)];
    r = Pdo{};
    t = Pdo{};
    r.cob_id = co::rpdo_id(n + 1, settings_.node) | kInvalid;
    t.cob_id = co::tpdo_id(n + 1, settings_.node) | kInvalid;
  }
  // The mapping of docs/can-backend.md, so a master that does not re-map still works.
  rpdo_[0].cob_id = 0x200 + node;
  rpdo_[0].raw[0] = 0x60400010;
  rpdo_[0].raw[1] = 0x60710010;
  rpdo_[0].map.count = 2;
  tpdo_[0].cob_id = 0x180 + node;
  tpdo_[0].raw[0] = 0x60410010;
  tpdo_[0].raw[1] = 0x60640020;
  tpdo_[0].raw[2] = 0x60770010;
  tpdo_[0].map.count = 3;
  tpdo_[1].cob_id = (0x280 + node) | kInvalid;  // velocity: only when the master maps it (velocity_pdo)
  tpdo_[1].raw[0] = 0x606C0020;
  tpdo_[1].map.count = 1;
  for (auto* set : {&rpdo_, &tpdo_})
    for (Pdo& p : *set)
      for (int i = 0; i < p.map.count; ++i) {
        ObjInfo oi;
        co::PdoEntry e = co::decode_mapping(p.raw[static_cast<std::size_t>(i)]);
        if (info(e.index, e.sub, oi) == 0) e.is_signed = oi.is_signed;
        p.map.entry[static_cast<std::size_t>(i)] = e;
      }
  comm_error_ = false;
  delayed_count_ = 0;
  delayed_head_ = 0;
  boot(now);
}

void SimulatedDrive::boot(double now) noexcept {
  now_ = now;
  nmt_ = co::NmtState::kBootUp;
  if (settings_.sends_boot_up && !boot_up_suppressed_) send(co::heartbeat(settings_.node, co::NmtState::kBootUp));
  nmt_ = co::NmtState::kPreOperational;
  next_heartbeat_ = now + heartbeat_ms_ * 1e-3;
  master_armed_ = false;
  master_lost_ = false;
}

void SimulatedDrive::power_on(double now) noexcept {
  persistent_ = false;
  fault_code_ = 0;
  reset_application();
  reset_communication(now);
}

// ------------------------------------------------------------------ frames in

void SimulatedDrive::on_frame(const Frame& f, double now) noexcept {
  const std::uint8_t node = settings_.node;
  if (co::is_guard_request(f, node)) {
    // Node guarding: answered only while the drive's heartbeat is off (CiA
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
      comm_error_ = false;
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
      if (p.type >= 254) {
        apply_rpdo(p);  // event-driven RPDO: applied on reception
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
      comm_error_ = false;
    }
  }
}

void SimulatedDrive::on_nmt(co::NmtCommand c, double now) noexcept {
  switch (c) {
    case co::NmtCommand::kStart:
      if (nmt_ == co::NmtState::kPreOperational || nmt_ == co::NmtState::kStopped) nmt_ = co::NmtState::kOperational;
      break;
    case co::NmtCommand::kStop: nmt_ = co::NmtState::kStopped; break;
    case co::NmtCommand::kEnterPreOperational: nmt_ = co::NmtState::kPreOperational; break;
    case co::NmtCommand::kResetNode:
      reset_application();
      reset_communication(now);
      break;
    case co::NmtCommand::kResetCommunication: reset_communication(now); break;
  }
  if (nmt_ != co::NmtState::kOperational)
    for (Pdo& p : rpdo_) p.pending = false;
}

void SimulatedDrive::on_sdo(const Frame& f, double now) noexcept {
  // CiA 301: no SDO in "stopped" (only NMT and heartbeat).
  if (nmt_ == co::NmtState::kStopped || f.len != 8) return;
  ++counters_.sdo_requests;
  const co::Sdo s = co::decode_sdo(f, false);
  const std::uint8_t node = settings_.node;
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

std::uint32_t SimulatedDrive::info(std::uint16_t index, std::uint8_t sub, ObjInfo& o) const noexcept {
  auto single = [&](std::uint8_t size, bool rw, std::uint8_t map, bool is_signed) -> std::uint32_t {
    if (sub != 0) return ab::kNoSubindex;
    o = ObjInfo{size, rw, map, is_signed};
    return 0;
  };
  switch (index) {
    case co::od::kDeviceType: return single(4, false, 0, false);
    case co::od::kErrorRegister: return single(1, false, 2, false);
    case co::od::kSyncCobId: return single(4, true, 0, false);
    case co::od::kSyncPeriod: return single(4, true, 0, false);
    case co::od::kConsumerHeartbeat:
      if (sub > 1) return ab::kNoSubindex;
      o = sub == 0 ? ObjInfo{1, false, 0, false} : ObjInfo{4, true, 0, false};
      return 0;
    case co::od::kProducerHeartbeat: return single(2, true, 0, false);
    case co::od::kGuardTime: return single(2, true, 0, false);
    case co::od::kLifeTimeFactor: return single(1, true, 0, false);
    case co::od::kIdentity:
      if (sub > 4) return ab::kNoSubindex;
      o = sub == 0 ? ObjInfo{1, false, 0, false} : ObjInfo{4, false, 0, false};
      return 0;
    case co::od::kErrorCode: return single(2, false, 2, false);
    case co::od::kControlword: return single(2, true, 1, false);
    case co::od::kStatusword: return single(2, false, 2, false);
    case co::od::kModesOfOperation: return single(1, true, 1, true);
    case co::od::kModesDisplay: return single(1, false, 2, true);
    case co::od::kQuickStopOption: return single(2, true, 0, true);
    case co::od::kAbortConnectionOption: return single(2, true, 0, true);
    case co::od::kPositionActual: return single(4, false, 2, true);
    case co::od::kVelocityActual: return single(4, false, 2, true);
    case co::od::kTargetTorque: return single(2, true, 1, true);
    case co::od::kMaxTorque: return single(2, true, 1, false);
    case co::od::kRatedTorque: return single(4, false, 0, false);
    case co::od::kTorqueActual: return single(2, false, 2, true);
    case co::od::kSupportedModes: return single(4, false, 0, false);
    case co::od::kQuickStopDeceleration: return single(4, true, 0, false);
    case co::od::kHomeOffset: return single(4, true, 0, true);
    case co::od::kHomingMethod: return single(1, true, 0, true);
    case co::od::kHomingSpeeds:
      if (sub > 2) return ab::kNoSubindex;
      o = sub == 0 ? ObjInfo{1, false, 0, false} : ObjInfo{4, true, 0, false};
      return 0;
    case co::od::kHomingAcceleration: return single(4, true, 0, false);
    case co::od::kDigitalInputs: return single(4, false, 2, false);
    case kUserData:
      if (sub > user_data_.size()) return ab::kNoSubindex;
      o = sub == 0 ? ObjInfo{1, false, 0, false} : ObjInfo{4, true, 0, false};
      return 0;
    default: break;
  }
  const std::uint16_t base = index & 0xFF00;
  if ((index & 0xFF) >= kPdos || (base != 0x1400 && base != 0x1600 && base != 0x1800 && base != 0x1A00)) return ab::kNoObject;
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

std::uint32_t SimulatedDrive::read_object(std::uint16_t index, std::uint8_t sub, std::uint32_t& value, std::uint8_t& size) const noexcept {
  ObjInfo o;
  if (const std::uint32_t code = info(index, sub, o); code != 0) return code;
  size = o.size;
  std::uint32_t v = 0;
  switch (index) {
    case co::od::kDeviceType: v = settings_.device_type; break;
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
        case 1: v = settings_.vendor_id; break;
        case 2: v = settings_.product_code; break;
        case 3: v = settings_.revision; break;
        default: v = settings_.node; break;  // serial number
      }
      break;
    case co::od::kErrorCode: v = fault_code_; break;
    case co::od::kControlword: v = machine_.last_controlword(); break;
    case co::od::kStatusword: v = statusword(); break;
    case co::od::kModesOfOperation:
    case co::od::kModesDisplay: v = static_cast<std::uint8_t>(mode_); break;
    case co::od::kQuickStopOption: v = static_cast<std::uint16_t>(quick_stop_option_); break;
    case co::od::kAbortConnectionOption: v = 3; break;
    case co::od::kPositionActual: v = static_cast<std::uint32_t>(position_counts_); break;
    case co::od::kVelocityActual: v = static_cast<std::uint32_t>(velocity_counts_); break;
    case co::od::kTargetTorque: v = static_cast<std::uint16_t>(target_torque_); break;
    case co::od::kMaxTorque: v = max_torque_; break;
    case co::od::kRatedTorque: v = static_cast<std::uint32_t>(std::llround(settings_.scaling.rated_torque * 1000.0)); break;
    case co::od::kTorqueActual: v = static_cast<std::uint16_t>(torque_actual_); break;
    case co::od::kSupportedModes: v = settings_.supported_modes; break;
    case co::od::kQuickStopDeceleration: v = quick_stop_deceleration_; break;
    case co::od::kHomeOffset: v = static_cast<std::uint32_t>(home_offset_); break;
    case co::od::kHomingMethod: v = static_cast<std::uint8_t>(homing_method_); break;
    case co::od::kHomingSpeeds: v = sub == 0 ? 2u : homing_speed_[sub - 1u]; break;
    case co::od::kHomingAcceleration: v = homing_acceleration_; break;
    case co::od::kDigitalInputs: v = last_switch_ ? co::kDigitalInputHomeSwitch : 0u; break;
    case kUserData: v = sub == 0 ? static_cast<std::uint32_t>(user_data_.size()) : user_data_[sub - 1u]; break;
    default: {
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
      break;
    }
  }
  value = v & size_mask(size);
  return 0;
}

std::uint32_t SimulatedDrive::write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size, double now) noexcept {
  now_ = now;
  ObjInfo o;
  if (const std::uint32_t code = info(index, sub, o); code != 0) return code;
  if (!o.writable) return ab::kReadOnly;
  if (size != 0 && size != o.size) return ab::kLengthMismatch;
  value &= size_mask(o.size);
  switch (index) {
    case co::od::kSyncCobId:
      // This drive consumes SYNC on 0x080 and never produces it.
      if ((value & 0x40000000u) != 0 || (value & kExtended) != 0 || (value & 0x7FF) != co::kSyncId) return ab::kValueRange;
      sync_cob_id_ = value;
      return 0;
    case co::od::kSyncPeriod: sync_period_us_ = value; return 0;
    case co::od::kQuickStopOption: {
      // This drive's quick stop holds the position and stays in "quick stop
      // active" (the power machine's): option 5 or 6 only.
      const auto option = static_cast<std::int16_t>(value);
      if (option != 5 && option != 6) return ab::kValueRange;
      quick_stop_option_ = option;
      return 0;
    }
    case co::od::kAbortConnectionOption:
      // This drive's reaction to a lost master is a quick stop (then the
      // brake after comm_stop_hold): 3 only.
      return static_cast<std::int16_t>(value) == 3 ? 0 : ab::kValueRange;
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
    case co::od::kControlword: apply_controlword(static_cast<std::uint16_t>(value)); return 0;
    case co::od::kModesOfOperation: {
      const auto m = static_cast<std::int8_t>(value);
      if (m != co::kModeCst && m != co::kModeHoming) return ab::kValueRange;  // CST and homing are implemented
      if (machine_.state() == co::PowerState::kOperationEnabled && mode_ != m) return ab::kDeviceState;
      mode_ = m;
      return 0;
    }
    case co::od::kQuickStopDeceleration:
      quick_stop_deceleration_ = value;
      mech_.set_quick_stop_deceleration(settings_.scaling.count_rate_to_mps(static_cast<double>(value)));
      return 0;
    case co::od::kHomeOffset: home_offset_ = static_cast<std::int32_t>(value); return 0;
    case co::od::kHomingMethod: {
      const auto m = static_cast<std::int8_t>(value);
      if (m != co::kHomingSwitchAbove && m != co::kHomingSwitchBelow && m != co::kHomingHere) return ab::kValueRange;
      if (homing_ == Homing::kRunning) return ab::kDeviceState;
      homing_method_ = m;
      return 0;
    }
    case co::od::kHomingSpeeds: homing_speed_[sub - 1u] = value; return 0;
    case co::od::kHomingAcceleration: homing_acceleration_ = value; return 0;
    case co::od::kTargetTorque: target_torque_ = static_cast<std::int16_t>(static_cast<std::uint16_t>(value)); return 0;
    case co::od::kMaxTorque: max_torque_ = static_cast<std::uint16_t>(value); return 0;
    case kUserData: user_data_[sub - 1u] = value; return 0;
    default: break;
  }
  // PDO parameters: changed in pre-operational only.
  if (nmt_ == co::NmtState::kOperational) return ab::kDeviceState;
  const std::uint16_t base = index & 0xFF00;
  const int n = (index & 0xFF) | ((base == 0x1600 || base == 0x1A00) ? 0x100 : 0);
  return write_pdo(base == 0x1400 || base == 0x1600, n, sub, value);
}

std::uint32_t SimulatedDrive::check_entry(std::uint32_t mapping, bool rpdo) const noexcept {
  const co::PdoEntry e = co::decode_mapping(mapping);
  ObjInfo o;
  if (info(e.index, e.sub, o) != 0) return ab::kCannotMap;
  if (o.map != (rpdo ? 1 : 2) || e.bits != 8 * o.size) return ab::kCannotMap;
  return 0;
}

// n: PDO number 0..3, plus 0x100 for the mapping object.
std::uint32_t SimulatedDrive::write_pdo(bool rpdo, int n, std::uint8_t sub, std::uint32_t value) noexcept {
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

// ------------------------------------------------------------------ power machine

std::uint16_t SimulatedDrive::statusword() const noexcept {
  std::uint16_t sw = machine_.statusword();
  if (mode_ != co::kModeCst) sw = static_cast<std::uint16_t>(sw & ~co::statusword::kTorqueFollowed);
  if (mode_ == co::kModeHoming) {
    if (homing_ == Homing::kAttained) sw |= co::statusword::kHomingAttained;
    if (homing_ == Homing::kError) sw |= co::statusword::kHomingError;
    if (homing_ != Homing::kRunning) sw |= co::statusword::kTargetReached;
  }
  if (comm_error_) sw |= co::statusword::kWarning;
  return sw;
}

void SimulatedDrive::apply_controlword(std::uint16_t cw) noexcept {
  if (comm_stop_) return;  // stopping on its own after a communication loss
  if (persistent_ && fault_code_ != 0) cw = static_cast<std::uint16_t>(cw & ~co::controlword::kFaultReset);
  const co::PowerState before = machine_.state();
  // A slow drive (enable_delay()): "enable operation" from "switched on"
  // takes effect only after the delay (a brake to release, a slow power
  // stage); until then it stays switched on.
  if (enable_delay_ > 0.0 && before == co::PowerState::kSwitchedOn && (cw & 0x008F) == co::controlword::kEnableOperation) {
    if (enable_asked_at_ < 0.0) enable_asked_at_ = now_;
    if (now_ - enable_asked_at_ < enable_delay_) return;
  } else {
    enable_asked_at_ = -1.0;
  }
  machine_.controlword(cw);
  after_power_change(before);
  // Homing: bit 4's rising edge in operation enabled starts it, 0 stops it.
  const bool bit4 = (cw & co::controlword::kHomingStart) != 0;
  if (mode_ == co::kModeHoming && machine_.state() == co::PowerState::kOperationEnabled) {
    if (bit4 && !homing_bit_) homing_start_ = true;
    if (!bit4 && homing_ == Homing::kRunning) homing_ = Homing::kIdle;
  }
  homing_bit_ = bit4;
}

void SimulatedDrive::after_power_change(co::PowerState before) noexcept {
  const co::PowerState now_state = machine_.state();
  if (before == co::PowerState::kFault && now_state != co::PowerState::kFault) {
    fault_code_ = 0;
    comm_error_ = false;
    send_emcy(0x0000);  // error reset
  }
  if (now_state != co::PowerState::kOperationEnabled && homing_ == Homing::kRunning) homing_ = Homing::kIdle;  // interrupted
  if (now_state == co::PowerState::kOperationEnabled && before != co::PowerState::kOperationEnabled) {
    enabled_at_ = now_;
    watchdog_tripped_ = false;
  }
}

const char* SimulatedDrive::string_object(std::uint16_t index) const noexcept {
  switch (index) {
    case 0x1008: return settings_.device_name;
    case 0x1009: return settings_.hardware_version;
    case 0x100A: return settings_.software_version;
    default: return nullptr;
  }
}

void SimulatedDrive::refuse_object(std::uint16_t index, std::uint8_t sub, std::uint32_t abort_code) noexcept {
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

void SimulatedDrive::raise_fault(std::uint16_t code, bool persistent) noexcept {
  fault_code_ = code == 0 ? 0x1000 : code;  // 0x1000: generic error
  persistent_ = persistent;
  comm_stop_ = false;
  machine_.fault();
  send_emcy(fault_code_);
}

Mechanics SimulatedDrive::mechanics() const noexcept {
  switch (machine_.state()) {
    case co::PowerState::kOperationEnabled:
      // CST follows the target torque; homing makes its own (homing_force());
      // any other mode, and homing done or not started, holds the position.
      return mode_ == co::kModeCst || (mode_ == co::kModeHoming && homing_ == Homing::kRunning) ? Mechanics::kTorque
                                                                                                 : Mechanics::kHold;
    case co::PowerState::kQuickStopActive: return Mechanics::kHold;
    // A fault reaction turns the power stage off at once; every other
    // state was reached by a disable, which the drive sequences with its brake.
    case co::PowerState::kFault:
    case co::PowerState::kFaultReactionActive: return Mechanics::kOff;
    default: return Mechanics::kBrake;
  }
}

double SimulatedDrive::sync_period() const noexcept {
  return sync_period_us_ != 0 ? static_cast<double>(sync_period_us_) * 1e-6 : settings_.sync_period;
}

std::uint8_t SimulatedDrive::error_register() const noexcept {
  std::uint8_t r = 0;
  if (fault_code_ != 0) {
    r |= 0x01;
    switch (fault_code_ >> 12) {
      case 0x2: r |= 0x02; break;  // current
      case 0x3: r |= 0x04; break;  // voltage
      case 0x4: r |= 0x08; break;  // temperature
      case 0x8: r |= 0x10; break;  // communication
      case 0x6: r |= 0x20; break;  // device profile
      case 0xF: r |= 0x80; break;  // manufacturer
      default: break;
    }
  }
  if (comm_error_) r |= 0x11;
  return r;
}

// ------------------------------------------------------------------ cyclic

void SimulatedDrive::apply_rpdo(const Pdo& p) noexcept {
  std::array<std::int64_t, co::PdoMap::kMaxEntries> values{};
  if (!co::pdo_unpack(p.map, p.frame, values)) {
    ++counters_.rpdo_length_errors;
    return;
  }
  for (int i = 0; i < p.map.count; ++i) {
    const co::PdoEntry& e = p.map.entry[static_cast<std::size_t>(i)];
    const auto v = static_cast<std::uint32_t>(values[static_cast<std::size_t>(i)]);
    switch (e.index) {
      case co::od::kControlword: apply_controlword(static_cast<std::uint16_t>(v)); break;
      case co::od::kTargetTorque: target_torque_ = static_cast<std::int16_t>(static_cast<std::uint16_t>(v)); break;
      case co::od::kMaxTorque: max_torque_ = static_cast<std::uint16_t>(v); break;
      case co::od::kModesOfOperation:
        if (static_cast<std::int8_t>(v) == co::kModeCst) mode_ = co::kModeCst;
        break;
      default: break;
    }
  }
}

void SimulatedDrive::on_sync(double now) noexcept {
  now_ = now;
  ++counters_.syncs;
  ++counters_.received;
  last_sync_ = now;
  rpdo_applied_ = false;
  if (nmt_ == co::NmtState::kOperational)
    for (Pdo& p : rpdo_)
      if (p.pending) {
        p.pending = false;
        rpdo_applied_ = true;
        apply_rpdo(p);
      }
  tick(now);
}

void SimulatedDrive::tick(double now) noexcept {
  now_ = now;
  const co::PowerState before = machine_.state();
  machine_.update();
  after_power_change(before);
  if (comm_stop_ && now >= comm_stop_until_) {
    comm_stop_ = false;
    const co::PowerState b = machine_.state();
    if (b == co::PowerState::kQuickStopActive) {
      machine_.controlword(co::controlword::kDisableVoltage);  // quick stop done -> switch on disabled
      after_power_change(b);
    }
  }
  check_watchdog(now);
  const std::uint32_t hb_ms = consumer_ & 0xFFFF;
  if (hb_ms != 0 && master_armed_ && !master_lost_ && now - master_seen_ > hb_ms * 1e-3) {
    master_lost_ = true;
    comm_loss(0x8130, now);
  }
  const double life = guard_time_ms_ * 1e-3 * life_time_factor_;
  if (life > 0.0 && guard_armed_ && !master_lost_ && now - guard_seen_ > life) {
    master_lost_ = true;
    comm_loss(0x8130, now);  // life guard error
  }
  if (heartbeat_ms_ != 0 && now >= next_heartbeat_) {
    const double period = heartbeat_ms_ * 1e-3;
    next_heartbeat_ += period;
    if (next_heartbeat_ <= now) next_heartbeat_ = now + period;
    if (heartbeat_stopped_) {
      ++counters_.suppressed;
    } else {
      send(co::heartbeat(settings_.node, nmt_));
    }
  }
}

void SimulatedDrive::check_watchdog(double now) noexcept {
  if (machine_.state() != co::PowerState::kOperationEnabled || watchdog_tripped_) return;
  // Trips at the N-th SYNC without an RPDO (half a period of slack for jitter).
  const double limit = (settings_.watchdog_periods - 0.5) * sync_period();
  const double sync_age = now - std::max(last_sync_, enabled_at_);
  const double rpdo_age = now - std::max(last_rpdo_, enabled_at_);
  if (sync_age > limit || rpdo_age > limit) {
    watchdog_tripped_ = true;
    comm_loss(0x8250, now);
  }
}

void SimulatedDrive::comm_loss(std::uint16_t code, double now) noexcept {
  comm_error_ = true;
  send_emcy(code);
  const co::PowerState s = machine_.state();
  if (s == co::PowerState::kOperationEnabled) {
    machine_.controlword(co::controlword::kQuickStop);
    comm_stop_ = true;
    comm_stop_until_ = now + settings_.comm_stop_hold;
  } else if (s == co::PowerState::kSwitchedOn || s == co::PowerState::kReadyToSwitchOn) {
    machine_.controlword(co::controlword::kDisableVoltage);
  }
}

void SimulatedDrive::seize(double position) noexcept { mech_.seize(position); }

// ------------------------------------------------------------------ homing

void SimulatedDrive::start_homing(const LegSample& s) noexcept {
  homing_from_ = homing_target_ = s.position;
  homing_v_ = 0.0;
  homing_ff_ = s.force;  // the load it holds now
  if (homing_method_ == co::kHomingHere) {
    set_home(s.position);
    homing_ = Homing::kAttained;
    return;
  }
  if (homing_method_ != co::kHomingSwitchAbove && homing_method_ != co::kHomingSwitchBelow) {
    homing_ = Homing::kError;  // no method written
    return;
  }
  // 19: a switch active above the home position: up while it is off, down
  // while it is on; 21 the other way round. Home is where it changes.
  homing_switch_at_start_ = home_switch_on(s.position);
  const bool up = homing_method_ == co::kHomingSwitchAbove ? !homing_switch_at_start_ : homing_switch_at_start_;
  homing_dir_ = up ? 1.0 : -1.0;
  homing_ = Homing::kRunning;
}

void SimulatedDrive::step_homing(const LegSample& s) noexcept {
  if (home_switch_on(s.position) != homing_switch_at_start_) {
    set_home(s.position);
    homing_ = Homing::kAttained;
    return;
  }
  const double period = sync_period();
  const double speed = settings_.scaling.count_rate_to_mps(static_cast<double>(homing_speed_[0]));
  const double acc = homing_acceleration_ > 0 ? settings_.scaling.count_rate_to_mps(static_cast<double>(homing_acceleration_)) : 1e9;
  homing_v_ = std::min(speed, homing_v_ + acc * period);
  homing_target_ += homing_dir_ * homing_v_ * period;
  if (std::abs(homing_target_ - s.position) > kHomingLag || std::abs(homing_target_ - homing_from_) > kHomingTravel)
    homing_ = Homing::kError;  // stalled at its force limit, or no edge within its travel: it holds where it is
}

double SimulatedDrive::homing_force(const LegSample& s) const noexcept {
  const double limit = max_torque_ * settings_.scaling.newtons_per_permille();
  const double f = homing_ff_ + sim::DriveMechanics::kHoldStiffness * (homing_target_ - s.position) -
                   sim::DriveMechanics::kHoldDamping * (s.velocity - homing_dir_ * homing_v_);
  return std::clamp(f, -limit, limit);
}

void SimulatedDrive::set_home(double position) noexcept {
  encoder_shift_ = static_cast<std::int64_t>(home_offset_) - settings_.scaling.metres_to_counts(position);
  encoder_unset_ = false;
}

double SimulatedDrive::actuator_force(const LegSample& s, double now) noexcept {
  if (homing_start_) {
    homing_start_ = false;
    if (mode_ == co::kModeHoming && machine_.state() == co::PowerState::kOperationEnabled) start_homing(s);
  }
  if (homing_ == Homing::kRunning) step_homing(s);
  const Mechanics m = mechanics();
  double command = 0.0;
  if (m == Mechanics::kTorque && mode_ == co::kModeHoming) {
    command = homing_force(s);
  } else if (m == Mechanics::kTorque) {
    const int limit = max_torque_;
    const int p = std::clamp(static_cast<int>(target_torque_), -limit, limit);
    command = torque_factor_ * p * settings_.scaling.newtons_per_permille();
  }
  return mech_.force(m, command, s, now);
}

void SimulatedDrive::transmit(const LegSample& s, double now) noexcept {
  now_ = now;
  const DriveScaling& k = settings_.scaling;
  if (encoder_unset_) {
    encoder_unset_ = false;
    encoder_shift_ = -static_cast<std::int64_t>(k.metres_to_counts(s.position));
  }
  if (drift_rate_ != 0.0 && !drift_started_) {
    drift_started_ = true;
    drift_since_ = now;
  }
  const double drift = drift_rate_ != 0.0 ? drift_rate_ * (now - drift_since_) : 0.0;
  position_counts_ = static_cast<std::int32_t>(std::clamp<std::int64_t>(k.metres_to_counts(s.position + glitch_ + drift) + encoder_shift_,
                                                                        INT32_MIN, INT32_MAX));
  last_switch_ = home_switch_on(s.position);
  glitch_ = 0.0;
  velocity_counts_ = k.mps_to_count_rate(s.velocity);
  torque_actual_ = saturate_i16(s.force / k.newtons_per_permille());
  if (nmt_ != co::NmtState::kOperational) return;
  // TPDOs held back by the delay knob whose time has come go first, in order.
  while (delayed_count_ > 0 && delayed_[static_cast<std::size_t>(delayed_head_)].release <= counters_.syncs) {
    send(delayed_[static_cast<std::size_t>(delayed_head_)].f);
    delayed_head_ = (delayed_head_ + 1) % kMaxDelayedFrames;
    --delayed_count_;
  }
  for (Pdo& p : tpdo_) {
    if (!p.valid()) continue;
    if (p.type >= 1 && p.type <= 240) {
      if (++p.syncs < p.type) continue;
      p.syncs = 0;
    }
    std::array<std::int64_t, co::PdoMap::kMaxEntries> values{};
    for (int i = 0; i < p.map.count; ++i) {
      const co::PdoEntry& e = p.map.entry[static_cast<std::size_t>(i)];
      std::uint32_t v = 0;
      std::uint8_t size = 0;
      read_object(e.index, e.sub, v, size);
      values[static_cast<std::size_t>(i)] = v;
    }
    Frame f;
    if (!co::pdo_pack(p.map, values, f)) continue;
    f.id = p.cob_id & 0x7FF;
    send_tpdo(f);
  }
}

void SimulatedDrive::delay_tpdos(int periods) noexcept { delay_periods_ = std::clamp(periods, 0, 100); }

// ------------------------------------------------------------------ frames out

void SimulatedDrive::send(const Frame& f) noexcept {
  if (silent_ || bus_off_) {
    ++counters_.suppressed;
    return;
  }
  ++counters_.sent;
  sink_.send(f);
}

void SimulatedDrive::send_tpdo(const Frame& f) noexcept {
  if (now_ < drop_until_) {
    ++counters_.suppressed;
    return;
  }
  if (delay_periods_ > 0) {
    if (delayed_count_ == kMaxDelayedFrames) {
      ++counters_.suppressed;
      return;
    }
    Delayed& d = delayed_[static_cast<std::size_t>((delayed_head_ + delayed_count_) % kMaxDelayedFrames)];
    d.f = f;
    d.release = counters_.syncs + static_cast<std::uint64_t>(delay_periods_);
    ++delayed_count_;
    return;
  }
  send(f);
}

void SimulatedDrive::send_emcy(std::uint16_t code) noexcept {
  if (nmt_ == co::NmtState::kStopped) return;  // CiA 301: no EMCY in "stopped"
  ++counters_.emcys;
  co::Emcy e;
  e.code = code;
  e.error_register = error_register();
  send(co::emcy(settings_.node, e));
}

}  // namespace stewart::drive_sim
