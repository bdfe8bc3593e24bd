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

std::int16_t saturate_i16(double x) noexcept {
  if (!std::isfinite(x)) return 0;
  const double r = std::round(x);
  if (r >= 32767.0) return 32767;
  if (r <= -32768.0) return -32768;
  return static_cast<std::int16_t>(r);
}

NodeSettings identity_of(const DriveSettings& d) noexcept {
  NodeSettings n;
  n.node = d.node;
  n.heartbeat_ms = d.heartbeat_ms;
  n.device_type = d.device_type;
  n.vendor_id = d.vendor_id;
  n.product_code = d.product_code;
  n.revision = d.revision;
  n.device_name = d.device_name;
  n.hardware_version = d.hardware_version;
  n.software_version = d.software_version;
  n.sends_boot_up = d.sends_boot_up;
  return n;
}

}  // namespace

SimulatedDrive::SimulatedDrive(const DriveSettings& settings, FrameSink& sink) noexcept
    : SimulatedNode(identity_of(settings), sink), settings_(settings), mech_(settings.brake_capacity, settings.brake_engage_delay) {
  // The application at its defaults; the communication objects come with
  // power_on() (and its boot-up message).
  SimulatedDrive::reset_application();
  set_dc_link(settings_.dc_link);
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
  outputs_ = outputs_mask_ = 0;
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

void SimulatedDrive::communication_defaults() noexcept {
  const std::uint32_t node = settings_.node;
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
  comm_error_ = false;
  delayed_count_ = 0;
  delayed_head_ = 0;
}

void SimulatedDrive::power_on(double now) noexcept {
  persistent_ = false;
  fault_code_ = 0;
  reset_application();
  reset_communication(now);
}

// ------------------------------------------------------------------ object dictionary

std::uint32_t SimulatedDrive::app_info(std::uint16_t index, std::uint8_t sub, ObjInfo& o) const noexcept {
  auto single = [&](std::uint8_t size, bool rw, std::uint8_t map, bool is_signed) -> std::uint32_t {
    if (sub != 0) return ab::kNoSubindex;
    o = ObjInfo{size, rw, map, is_signed};
    return 0;
  };
  switch (index) {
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
    case co::od::kDcLinkVoltage: return single(4, false, 2, false);
    case co::od::kDigitalOutputs:
      if (sub > 2) return ab::kNoSubindex;
      o = sub == 0 ? ObjInfo{1, false, 0, false} : ObjInfo{4, true, 0, false};
      return 0;
    case kUserData:
      if (sub > user_data_.size()) return ab::kNoSubindex;
      o = sub == 0 ? ObjInfo{1, false, 0, false} : ObjInfo{4, true, 0, false};
      return 0;
    default: return ab::kNoObject;
  }
}

std::uint32_t SimulatedDrive::app_read(std::uint16_t index, std::uint8_t sub) const noexcept {
  switch (index) {
    case co::od::kErrorCode: return fault_code_;
    case co::od::kControlword: return machine_.last_controlword();
    case co::od::kStatusword: return statusword();
    case co::od::kModesOfOperation:
    case co::od::kModesDisplay: return static_cast<std::uint8_t>(mode_);
    case co::od::kQuickStopOption: return static_cast<std::uint16_t>(quick_stop_option_);
    case co::od::kAbortConnectionOption: return 3;
    case co::od::kPositionActual: return static_cast<std::uint32_t>(position_counts_);
    case co::od::kVelocityActual: return static_cast<std::uint32_t>(velocity_counts_);
    case co::od::kTargetTorque: return static_cast<std::uint16_t>(target_torque_);
    case co::od::kMaxTorque: return max_torque_;
    case co::od::kRatedTorque: return static_cast<std::uint32_t>(std::llround(settings_.scaling.rated_torque * 1000.0));
    case co::od::kTorqueActual: return static_cast<std::uint16_t>(torque_actual_);
    case co::od::kSupportedModes: return settings_.supported_modes;
    case co::od::kQuickStopDeceleration: return quick_stop_deceleration_;
    case co::od::kHomeOffset: return static_cast<std::uint32_t>(home_offset_);
    case co::od::kHomingMethod: return static_cast<std::uint8_t>(homing_method_);
    case co::od::kHomingSpeeds: return sub == 0 ? 2u : homing_speed_[sub - 1u];
    case co::od::kHomingAcceleration: return homing_acceleration_;
    case co::od::kDigitalInputs: return digital_inputs();
    case co::od::kDcLinkVoltage: return dc_link_mv_;
    case co::od::kDigitalOutputs: return sub == 0 ? 2u : sub == 1 ? outputs_ : outputs_mask_;
    case kUserData: return sub == 0 ? static_cast<std::uint32_t>(user_data_.size()) : user_data_[sub - 1u];
    default: return 0;
  }
}

std::uint32_t SimulatedDrive::digital_inputs() const noexcept {
  const std::uint32_t own = last_switch_ ? co::kDigitalInputHomeSwitch : 0u;
  return (own & ~inputs_forced_) | (inputs_level_ & inputs_forced_);
}

void SimulatedDrive::set_digital_input(int bit, bool level) noexcept {
  if (bit < 0 || bit > 31) return;
  const std::uint32_t m = 1u << bit;
  inputs_forced_ |= m;
  inputs_level_ = level ? (inputs_level_ | m) : (inputs_level_ & ~m);
}

std::uint32_t SimulatedDrive::app_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, double now) noexcept {
  (void)now;
  switch (index) {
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
    case co::od::kDigitalOutputs: (sub == 1 ? outputs_ : outputs_mask_) = value; return 0;
    case kUserData: user_data_[sub - 1u] = value; return 0;
    default: return ab::kReadOnly;
  }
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
  return sync_period_us() != 0 ? static_cast<double>(sync_period_us()) * 1e-6 : settings_.sync_period;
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

void SimulatedDrive::apply_rpdo(const co::PdoMap& map, std::span<const std::int64_t> values) noexcept {
  for (int i = 0; i < map.count; ++i) {
    const co::PdoEntry& e = map.entry[static_cast<std::size_t>(i)];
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
  last_sync_ = now;
  rpdo_applied_ = sync_received(now);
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
  tick_communication(now);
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
  mech_.hold_brake(brake_set(), s.position);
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
  if (nmt_state() != co::NmtState::kOperational) return;
  // TPDOs held back by the delay knob whose time has come go first, in order.
  while (delayed_count_ > 0 && delayed_[static_cast<std::size_t>(delayed_head_)].release <= counters_.syncs) {
    send(delayed_[static_cast<std::size_t>(delayed_head_)].f);
    delayed_head_ = (delayed_head_ + 1) % kMaxDelayedFrames;
    --delayed_count_;
  }
  transmit_tpdos(now, true);
}

void SimulatedDrive::delay_tpdos(int periods) noexcept { delay_periods_ = std::clamp(periods, 0, 100); }

// ------------------------------------------------------------------ frames out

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

}  // namespace stewart::drive_sim
