// The runtime's state machine and its cycle (see runtime.hpp).
#include "stewart/runtime/runtime.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "stewart/control/factory.hpp"
#include "stewart/control/output.hpp"
#include "stewart/model/dynamics.hpp"
#include "stewart/runtime/brake_test.hpp"
#include "stewart/runtime/config_loader.hpp"

namespace stewart::runtime {

namespace {
std::size_t idx(int i) { return static_cast<std::size_t>(i); }
// A leg whose measured length is this far beyond its hard limits is not
// where the mechanics allow: the sensor or the mechanics are broken.
constexpr double kOutOfRangeMargin = 0.02;  // [m]
}  // namespace

const char* to_string(Phase p) noexcept {
  switch (p) {
    case Phase::kNone: return "none";
    case Phase::kWaitingForDrives: return "waiting_for_drives";
    case Phase::kRising: return "rising";
    case Phase::kApproaching: return "approaching";
    case Phase::kTracking: return "tracking";
    case Phase::kDecelerating: return "decelerating";
    case Phase::kSettling: return "settling";
    case Phase::kDescending: return "descending";
    case Phase::kBraking: return "braking";
  }
  return "unknown";
}

namespace {
control::FrictionCompensationOptions friction_options(const RuntimeConfig& cfg) {
  const ControllerConfig& c = cfg.controller;
  control::FrictionCompensationOptions o;
  // The payload: between the masses the derived gains hold for.
  const double m = cfg.platform.mass.platform.mass;
  o.payload.nominal = m;
  o.payload.nominal_com = cfg.platform.mass.platform.com;
  o.payload.min = c.tuning.payload_min * m;
  o.payload.max = c.tuning.payload_max * m;
  o.payload.forgetting_time = c.payload_forgetting_time;
  o.estimator.initial = c.friction_compensation;
  o.estimator.max = c.friction_max;
  o.estimator.rate = c.friction_adaptation;
  o.estimator.gate_velocity = c.friction_velocity;
  o.velocity_scale = c.friction_velocity;
  return o;
}
control::HoldGains hold_gains_for(const RuntimeConfig& cfg) {
  const control::TuningInputs in = tuning_inputs(cfg);
  return control::derive_hold_gains(cfg.platform, in.timing, in.payload_min, in.payload_max, in.gain_margin_db,
                                    in.phase_margin_deg);
}
}  // namespace

Runtime::Runtime(const RuntimeConfig& cfg, hal::Actuators& actuators, ReferenceSource* reference, hal::DigitalIo* io)
    : cfg_(cfg),
      act_(actuators),
      source_(reference),
      model_(std::make_unique<Dynamics>(cfg.platform.geometry, cfg.platform.mass)),
      limiter_(cfg.platform, cfg.limits, 1.0 / cfg.loop.rate_hz),
      dt_(1.0 / cfg.loop.rate_hz),
      force_limit_(cfg.limits.force > 0.0 ? cfg.limits.force : cfg.platform.actuator.force_limit()),
      friction_(*model_, cfg.platform.geometry, friction_options(cfg)),
      hold_(*model_, hold_gains_for(cfg)),
      monitors_(cfg.watchdog),
      io_(io),
      safety_(cfg.safety) {
  if (!cfg.safety.brake_test_record.empty()) {
    std::string why;
    brake_test_failed_ = brake_test_failed(cfg.safety.brake_test_record, why);
    brake_test_parks_since_ = ::stewart::runtime::brake_test_parks_since(cfg.safety.brake_test_record);
  }
  if (cfg.safety.any() && io == nullptr) {
    error_ = "[safety] names " + std::to_string(cfg.safety.inputs.size()) + " input(s) and " +
             std::to_string(cfg.safety.outputs.size()) + " output(s), but no backend serves safety lines";
    return;
  }
  control::MakeResult made = control::make_controller(cfg.controller.name, cfg.controller.gains, model_.get());
  if (!made) {
    error_ = made.error;
    return;
  }
  controller_ = std::move(made.controller);
  step_ = std::make_unique<control::ControlStep>(*controller_, cfg.platform.geometry, &friction_,
                                                 cfg.controller.feedforward == "model" ? model_.get() : nullptr);
  pose_ = cfg.platform.park;
}

Runtime::~Runtime() = default;

bool Runtime::controllable(Fault f) noexcept {
  // Faults after which every leg still has a working drive and trustworthy
  // feedback: the loop brings the platform to rest itself. Not an
  // oscillation or a following error: then the loop itself cannot be trusted
  // (monitors.hpp), and the drives' quick stop holds the legs. Nor a leg
  // measured beyond its hard limits, or lengths that no pose has (forward
  // kinematics fails): then the sensors or the mechanics contradict each
  // other, and a stop driven by those samples is not a controlled one.
  switch (f) {
    case Fault::kLoopOverrun:
    case Fault::kOperatorStop:
    case Fault::kReferenceTimeout:
    case Fault::kPowerLost:  // a park at once (raise()), while the UPS holds
      return true;
    default:
      return false;
  }
}

void Runtime::enter(State s, Phase p, std::int64_t now_ns) noexcept {
  state_ = s;
  phase_ = p;
  state_since_ns_ = now_ns;
}

void Runtime::start_stop(State s, std::int64_t now_ns) noexcept {
  stop_ = StopPath(limiter_.current(), cfg_.motion.stop_deceleration);
  enter(s, Phase::kDecelerating, now_ns);
}

void Runtime::raise(Fault f, int leg, std::uint32_t code, std::int64_t now_ns) noexcept {
  if (f == Fault::kEmergencyStop) return emergency_stop(static_cast<int>(code), now_ns);
  if (fault_.fault != Fault::kNone) {
    // Already latched: only an escalation changes what we do (a stop the
    // loop drives -- SAFE_STOP, or the park of a power loss -- handed to
    // the drives' own quick stop).
    const bool stopping = state_ == State::kSafeStop || (state_ == State::kParking && fault_.fault != Fault::kNone);
    // A stop during the rescue lowering halts it: the drives' quick stop.
    const bool halt = !controllable(f) || (rescuing_ && f == Fault::kOperatorStop);
    if (stopping && phase_ != Phase::kBraking && halt) {
      quick_stop();
      enter(State::kFaultHold, Phase::kNone, now_ns);
      if (scripted_) script_done_ = true;
    }
    return;
  }
  fault_ = FaultRecord{f, static_cast<std::int8_t>(leg), code, now_ns};
  fault_edge_ = true;
  ++counters_.faults;
  // Braking: the drives are disabled already and their brakes closing; the
  // latch alone keeps them so.
  const bool braking = phase_ == Phase::kBraking;
  const bool moving = !braking && (state_ == State::kEngaging || state_ == State::kEngaged || state_ == State::kParking);
  if (moving && controllable(f)) {
    // Mains lost: a park at the engage speed at once ([safety]
    // power_hold_time was checked against it), not the slow safe stop.
    start_stop(f == Fault::kPowerLost ? State::kParking : State::kSafeStop, now_ns);
  } else if (moving || (state_ == State::kSafeStop && !braking)) {
    quick_stop();
    enter(State::kFaultHold, Phase::kNone, now_ns);
    if (scripted_) script_done_ = true;  // nobody is there to reset it: the run ends holding
  }
  // PARKED / BOOT / FAULT_HOLD: drives are off or holding; the latch blocks engage.
  // A scripted run that has not engaged yet never will: it ends, with the fault.
  if (scripted_ && (state_ == State::kBoot || state_ == State::kParked)) script_done_ = true;
}

// The emergency-stop chain opened: the safety relay has removed the drives'
// torque (STO), the brakes drop. The firmware disables the drives (it must
// not command what the hardware took away, nor fight the brakes) and says
// so: this fault replaces whatever was latched, since the drive faults STO
// causes are its consequence, not their own.
void Runtime::emergency_stop(int input, std::int64_t now_ns) noexcept {
  if (fault_.fault == Fault::kEmergencyStop) return;
  fault_ = FaultRecord{Fault::kEmergencyStop, -1, static_cast<std::uint32_t>(input), now_ns};
  fault_edge_ = true;
  ++counters_.faults;
  reset_until_ns_.reset();
  act_.disable();
  power_ = Power::kOff;
  if (state_ != State::kParked && state_ != State::kBoot) enter(State::kFaultHold, Phase::kNone, now_ns);
  if (scripted_) script_done_ = true;
}

// The safety inputs' reactions (safety.hpp), each cycle after the feedback.
void Runtime::check_safety(std::int64_t now_ns) noexcept {
  // A drive's DC link going low (CiA 402 EMCY 0x3220: mains lost, a UPS
  // running out) while it still holds its leg: the power-lost park, at once,
  // whether or not a [safety] power input is wired (code 0x100 + the leg).
  for (int i = 0; i < kLegs; ++i)
    if (fb_.leg[idx(i)].power_warning) {
      raise(Fault::kPowerLost, -1, 0x100u + static_cast<std::uint32_t>(i), now_ns);
      break;
    }
  if (io_ == nullptr || safety_.inputs() == 0) return;
  io_->read_inputs(std::span<hal::InputLevel>(levels_.data(), static_cast<std::size_t>(safety_.inputs())));
  safety_.update(std::span<const hal::InputLevel>(levels_.data(), static_cast<std::size_t>(safety_.inputs())), now_ns);
  // (A line not heard yet since start refuses an engage -- safety_refusal()
  // -- but latches nothing: its drive or module may still be booting.)
  if (const int e = safety_.first_open_heard(SafetyRole::kEstopChain); e >= 0)
    raise(Fault::kEmergencyStop, -1, static_cast<std::uint32_t>(e), now_ns);
  if (const int l = safety_.first_open_heard(SafetyRole::kLimit); l >= 0)
    raise(Fault::kLimitSwitch, safety_.leg(l), (static_cast<std::uint32_t>(l) << 8) | (safety_.side(l) > 0 ? 1u : 0u), now_ns);
  if (const int p = safety_.first_open_heard(SafetyRole::kPower); p >= 0)
    raise(Fault::kPowerLost, -1, static_cast<std::uint32_t>(p), now_ns);
  // A permissive opened while the platform rises or tracks: a park (stop
  // category 2: controlled, the drives stay powered until park).
  const bool permissive_open = safety_.first_open(SafetyRole::kInterlock) >= 0 || safety_.first_open(SafetyRole::kEnableKey) >= 0;
  if (permissive_open && (state_ == State::kEngaging || state_ == State::kEngaged)) post(OperatorCommand::kPark);
}

CommandRefusal Runtime::safety_refusal(int& input) const noexcept {
  if ((input = safety_.first_open(SafetyRole::kEstopChain)) >= 0) return CommandRefusal::kEstopOpen;
  if ((input = safety_.first_open(SafetyRole::kPower)) >= 0) return CommandRefusal::kPowerLost;
  if ((input = safety_.first_open(SafetyRole::kInterlock)) >= 0) return CommandRefusal::kInterlockOpen;
  if ((input = safety_.first_open(SafetyRole::kEnableKey)) >= 0) return CommandRefusal::kInterlockOpen;
  input = -1;
  return CommandRefusal::kNone;
}

// The outputs' roles: motion active while the drives are powered or the
// platform is off its park; a fault latched; ready to engage.
void Runtime::write_outputs() noexcept {
  if (io_ == nullptr || cfg_.safety.outputs.empty()) return;
  const bool moving = power_ != Power::kOff || (state_ != State::kParked && state_ != State::kBoot);
  int input = -1;
  const bool ready = state_ == State::kParked && fault_.fault == Fault::kNone && safety_refusal(input) == CommandRefusal::kNone;
  outputs_ = 0;
  const std::size_t n = cfg_.safety.outputs.size();
  for (std::size_t i = 0; i < n; ++i) {
    const SafetyOutput& o = cfg_.safety.outputs[i];
    const bool on = o.role == OutputRole::kMotionActive ? moving : o.role == OutputRole::kFault ? fault_.fault != Fault::kNone : ready;
    if (on) outputs_ |= 1u << i;
    out_levels_[i] = on == o.on_high;
  }
  io_->write_outputs(std::span<const bool>(out_levels_.data(), n));
}

void Runtime::quick_stop() noexcept {
  act_.quick_stop();
  power_ = Power::kQuickStop;
}

void Runtime::refuse(OperatorCommand c, CommandRefusal why, int leg, std::uint32_t code, std::int64_t now_ns) noexcept {
  ++counters_.refusals;
  refused_ = Refused{c, why, static_cast<std::int8_t>(leg), code, now_ns};
  // A scripted run has nobody to engage it again: it ends without moving.
  if (scripted_ && c == OperatorCommand::kEngage && state_ == State::kParked) {
    script_refused_ = true;
    script_done_ = true;
  }
}

void Runtime::read_feedback() noexcept {
  act_.read(fb_);
  for (int i = 0; i < kLegs; ++i) {
    fresh_[idx(i)] = fb_.leg[idx(i)].sequence != last_seq_[idx(i)];
    last_seq_[idx(i)] = fb_.leg[idx(i)].sequence;
  }
}

bool Runtime::check_feedback(std::int64_t now_ns) noexcept {
  const bool active = state_ == State::kEngaging || state_ == State::kEngaged || state_ == State::kParking ||
                      state_ == State::kSafeStop;
  bool ok = true;
  const auto timeout_ns = static_cast<std::int64_t>(cfg_.watchdog.feedback_timeout * 1e9);
  for (int i = 0; i < kLegs; ++i) {
    const hal::LegFeedback& f = fb_.leg[idx(i)];
    if (!std::isfinite(f.position) || !std::isfinite(f.velocity)) {
      raise(Fault::kFeedbackNonFinite, i, 0, now_ns);
      ok = false;
      continue;
    }
    if (f.link != hal::LinkFault::kNone) {  // the backend lost the link to this leg's drive
      raise(f.link == hal::LinkFault::kHeartbeatLost ? Fault::kHeartbeatLost : Fault::kBusFault, i,
            static_cast<std::uint32_t>(f.link), now_ns);
      ok = false;
    }
    if (f.state == hal::DriveState::kFault) {
      raise(Fault::kDriveFault, i, f.fault_code, now_ns);
      ok = false;
    } else if (active && power_ == Power::kOn && f.state != hal::DriveState::kEnabled && state_ != State::kFaultHold) {
      raise(Fault::kDriveDisabled, i, drive_disabled_code(static_cast<std::uint8_t>(f.state), f.drive_status, false), now_ns);
      ok = false;
    }
    const std::int64_t age = now_ns - f.stamp_ns;
    if (f.state == hal::DriveState::kOffline || age > timeout_ns) {
      raise(Fault::kFeedbackStale, i, static_cast<std::uint32_t>(std::min<std::int64_t>(age / 1000, 0xffffffff)), now_ns);
      ok = false;
    }
    // A step larger than a leg can make between two samples (feedback_jump
    // per control period; scaled when samples are further apart, e.g. after
    // a stalled loop).
    const double periods = have_last_q_ ? std::max(1.0, static_cast<double>(f.stamp_ns - last_stamp_[idx(i)]) * 1e-9 / dt_) : 1.0;
    last_stamp_[idx(i)] = f.stamp_ns;
    if (have_last_q_ && std::abs(f.position - last_q_[i]) > cfg_.watchdog.feedback_jump * periods) {
      raise(Fault::kFeedbackJump, i, static_cast<std::uint32_t>(std::abs(f.position - last_q_[i]) * 1e6), now_ns);
      ok = false;
    }
    if (f.position < cfg_.platform.limits.hard_min - kOutOfRangeMargin ||
        f.position > cfg_.platform.limits.hard_max + kOutOfRangeMargin) {
      raise(Fault::kLegOutOfRange, i, static_cast<std::uint32_t>(f.position * 1e3), now_ns);
      ok = false;
    }
  }
  return ok;
}

// The legs as measured, and the platform's pose from them (FK).
control::LegMeasurement Runtime::measure(std::int64_t now_ns) noexcept {
  control::LegMeasurement meas;
  for (int i = 0; i < kLegs; ++i) {
    meas.q[i] = fb_.leg[idx(i)].position;
    meas.qd[i] = fb_.leg[idx(i)].velocity;
  }
  if (meas.q.allFinite()) {
    last_q_ = meas.q;
    have_last_q_ = true;
    const FkResult fk = forward_kinematics(cfg_.platform.geometry, meas.q, pose_);
    if (fk.ok())
      pose_ = fk.pose;
    else if (state_ != State::kFaultHold && state_ != State::kParked)
      raise(Fault::kForwardKinematics, -1, static_cast<std::uint32_t>(fk.status), now_ns);
  }
  return meas;
}

void Runtime::update_rest(std::int64_t now_ns) noexcept {
  if (state_ == State::kParked) {
    at_rest_ = true;
    return;
  }
  if (state_ != State::kFaultHold) {
    at_rest_ = false;
    still_since_ns_.reset();
    return;
  }
  const auto timeout_ns = static_cast<std::int64_t>(cfg_.watchdog.feedback_timeout * 1e9);
  bool moving = false;
  for (int i = 0; i < kLegs; ++i) {
    const hal::LegFeedback& f = fb_.leg[idx(i)];
    const bool live = f.state != hal::DriveState::kOffline && now_ns - f.stamp_ns <= timeout_ns && std::isfinite(f.velocity);
    if (live && std::abs(f.velocity) > kRestVelocity) moving = true;
  }
  if (moving)
    still_since_ns_.reset();
  else if (!still_since_ns_)
    still_since_ns_ = now_ns;
  const double still = still_since_ns_ ? static_cast<double>(now_ns - *still_since_ns_) * 1e-9 : 0.0;
  const double held = static_cast<double>(now_ns - state_since_ns_) * 1e-9;
  at_rest_ = still >= kRestTime || held >= kHoldLinger;
}

bool Runtime::cause_gone() const noexcept {
  // The chain, a limit switch, mains: their fault stays until the input closes.
  if (safety_.first_open(SafetyRole::kEstopChain) >= 0 || safety_.first_open(SafetyRole::kLimit) >= 0 ||
      safety_.first_open(SafetyRole::kPower) >= 0)
    return false;
  for (int i = 0; i < kLegs; ++i) {
    const hal::LegFeedback& f = fb_.leg[idx(i)];
    if (f.state == hal::DriveState::kFault || f.state == hal::DriveState::kOffline) return false;
    if (f.link != hal::LinkFault::kNone) return false;
    if (!std::isfinite(f.position) || !std::isfinite(f.velocity)) return false;
    if (f.power_warning) return false;  // a drive's DC link still low: power-lost again at once
  }
  return true;
}

// Every command posted since the last cycle, most restrictive first. What a
// stop or a park in the same cycle would undo is dropped: a reset beside a
// stop (it would clear the stop at once), an engage beside either.
void Runtime::take_commands(std::int64_t now_ns) noexcept {
  const std::uint8_t posted = pending_.exchange(0, std::memory_order_acq_rel);
  if (posted == 0) return;
  const auto has = [posted](OperatorCommand k) { return (posted & command_bit(k)) != 0; };
  const bool stop = has(OperatorCommand::kStop), park = has(OperatorCommand::kPark);
  const auto take = [&](OperatorCommand k, bool superseded) {
    if (!has(k)) return;
    ++counters_.commands;
    if (superseded) {
      ++counters_.commands_superseded;
      refuse(k, CommandRefusal::kSuperseded, -1, 0, now_ns);
    } else {
      handle_command(k, now_ns);
    }
  };
  take(OperatorCommand::kStop, false);
  take(OperatorCommand::kPark, false);
  take(OperatorCommand::kReset, stop);
  take(OperatorCommand::kRescue, stop || park);
  take(OperatorCommand::kEngage, stop || park);
}

void Runtime::handle_command(OperatorCommand c, std::int64_t now_ns) noexcept {
  switch (c) {
    case OperatorCommand::kEngage: {
      int input = -1;
      if (const CommandRefusal why = safety_refusal(input); why != CommandRefusal::kNone)
        return refuse(c, why, -1, static_cast<std::uint32_t>(input), now_ns);
      if (brake_test_failed_ && cfg_.safety.brake_test_fail_refuses) return refuse(c, CommandRefusal::kBrakeTestFailed, -1, 0, now_ns);
      if (std::uint32_t code = 0; brake_test_due(&code)) return refuse(c, CommandRefusal::kBrakeTestDue, -1, code, now_ns);
      if (fault_.fault != Fault::kNone) return refuse(c, CommandRefusal::kFaultLatched, fault_.leg, static_cast<std::uint32_t>(fault_.fault), now_ns);
      if (state_ != State::kParked) return refuse(c, CommandRefusal::kNotParked, -1, static_cast<std::uint32_t>(state_), now_ns);
      if (const hal::RequestResult r = act_.request_enable(); !r.ok()) {
        // Not a fault of its own: what keeps a drive from enabling (a
        // drive fault, a lost heartbeat, a bus down, no feedback) the
        // feedback checks latch as what it is.
        return refuse(c, CommandRefusal::kDrivesNotReady, r.leg,
                      (static_cast<std::uint32_t>(r.refusal) << 16) | r.code, now_ns);
      }
      power_ = Power::kRequested;
      enabled_at_ns_ = now_ns;
      monitors_.reset();
      LegVec holding;
      for (int i = 0; i < kLegs; ++i) holding[i] = fb_.leg[idx(i)].force;
      controller_->reset();
      step_->restart_identification();
      step_->preload(holding, pose_);
      move_ = MovePath(pose_, cfg_.platform.neutral, cfg_.motion.engage_velocity, cfg_.motion.engage_acceleration);
      limiter_.reset(pose_);
      hold_.hold_at(last_q_);
      enter(State::kEngaging, Phase::kWaitingForDrives, now_ns);
      return;
    }
    case OperatorCommand::kPark:
      if (state_ != State::kEngaging && state_ != State::kEngaged) return;
      start_stop(State::kParking, now_ns);
      return;
    case OperatorCommand::kStop:
      raise(Fault::kOperatorStop, -1, 0, now_ns);
      return;
    case OperatorCommand::kReset: {
      if (fault_.fault == Fault::kNone) return refuse(c, CommandRefusal::kNoFault, -1, 0, now_ns);
      if (const int e = safety_.first_open(SafetyRole::kEstopChain); e >= 0)
        return refuse(c, CommandRefusal::kEstopOpen, -1, static_cast<std::uint32_t>(e), now_ns);
      if (state_ != State::kFaultHold && state_ != State::kParked)  // a safe stop finishes first
        return refuse(c, CommandRefusal::kStopRunning, -1, static_cast<std::uint32_t>(state_), now_ns);
      if (const hal::RequestResult r = act_.request_fault_reset(); !r.ok())
        return refuse(c, CommandRefusal::kFaultPersists, r.leg, (static_cast<std::uint32_t>(r.refusal) << 16) | r.code, now_ns);
      // The drives were asked to reset and stay disabled (quick stop ended).
      if (power_ == Power::kQuickStop) power_ = Power::kOff;
      reset_until_ns_ = now_ns + kResetWindow;
      return;
    }
    case OperatorCommand::kRescue:
      return rescue(now_ns);
    case OperatorCommand::kNone:
      return;
  }
}

// The faults after which the platform may be lowered by the loop: the drives
// are healthy and nothing says a leg's sensor or mechanics are wrong (the
// feedback must also be trusted now: untrusted()). Not after a drive fault or
// a drive that left "operation enabled", a jump, NaN, a leg out of range or
// no pose, a following error (a leg that does not follow), an oscillation or
// a controller fault (the loop itself was not trusted), a limit switch.
bool Runtime::rescue_allowed(Fault f) noexcept {
  switch (f) {
    case Fault::kEmergencyStop:
    case Fault::kOperatorStop:
    case Fault::kLoopOverrun:
    case Fault::kReferenceTimeout:
    case Fault::kPowerLost:
    case Fault::kFeedbackStale:
    case Fault::kHeartbeatLost:
    case Fault::kBusFault:
      return true;
    default:
      return false;
  }
}

Fault Runtime::untrusted(int& leg, std::int64_t now) const noexcept {
  const auto timeout_ns = static_cast<std::int64_t>(cfg_.watchdog.feedback_timeout * 1e9);
  for (leg = 0; leg < kLegs; ++leg) {
    const hal::LegFeedback& f = fb_.leg[idx(leg)];
    if (!std::isfinite(f.position) || !std::isfinite(f.velocity)) return Fault::kFeedbackNonFinite;
    if (f.link == hal::LinkFault::kHeartbeatLost) return Fault::kHeartbeatLost;
    if (f.link != hal::LinkFault::kNone) return Fault::kBusFault;
    if (f.state == hal::DriveState::kFault) return Fault::kDriveFault;
    if (f.state == hal::DriveState::kOffline || now - f.stamp_ns > timeout_ns) return Fault::kFeedbackStale;
    if (f.position < cfg_.platform.limits.hard_min - kOutOfRangeMargin || f.position > cfg_.platform.limits.hard_max + kOutOfRangeMargin)
      return Fault::kLegOutOfRange;
  }
  leg = -1;
  return Fault::kNone;
}

// Rescue lowering (docs/safety.md): from FAULT_HOLD, with the chain closed,
// healthy drives and trusted feedback, the drives are enabled again, hold
// the legs where they are while they come up, then the loop lowers the
// platform to park at [safety] rescue_velocity, every axis together (PARKING,
// the fault still latched: a reset clears it once parked).
void Runtime::rescue(std::int64_t now_ns) noexcept {
  constexpr OperatorCommand c = OperatorCommand::kRescue;
  if (state_ != State::kFaultHold) return refuse(c, CommandRefusal::kNotHeld, -1, static_cast<std::uint32_t>(state_), now_ns);
  if (const int e = safety_.first_open(SafetyRole::kEstopChain); e >= 0)
    return refuse(c, CommandRefusal::kEstopOpen, -1, static_cast<std::uint32_t>(e), now_ns);
  if (!rescue_allowed(fault_.fault))
    return refuse(c, CommandRefusal::kRescueUnsafe, fault_.leg, static_cast<std::uint32_t>(fault_.fault), now_ns);
  int leg = -1;
  if (const Fault f = untrusted(leg, now_ns); f != Fault::kNone)
    return refuse(c, CommandRefusal::kFeedbackUntrusted, leg, static_cast<std::uint32_t>(f), now_ns);
  if (const hal::RequestResult r = act_.request_enable(); !r.ok())
    return refuse(c, CommandRefusal::kDrivesNotReady, r.leg, (static_cast<std::uint32_t>(r.refusal) << 16) | r.code, now_ns);
  power_ = Power::kRequested;
  enabled_at_ns_ = now_ns;
  monitors_.reset();
  controller_->reset();
  // What holds the platform: with the model fed forward, with the payload it identified.
  step_->preload(step_->model_feedforward() ? step_->static_forces(pose_) : model_->static_forces(pose_), pose_);
  limiter_.reset(pose_);
  hold_.hold_at(last_q_);
  rescuing_ = true;
  ++counters_.rescues;
  enter(State::kParking, Phase::kWaitingForDrives, now_ns);
}

// A requested reset clears the fault once the feedback shows its cause gone,
// within kResetWindow; FAULT_HOLD then ends with the drives disabled.
void Runtime::finish_reset(std::int64_t now_ns) noexcept {
  if (!reset_until_ns_) return;
  if (fault_.fault != Fault::kNone && cause_gone()) {
    if (state_ == State::kFaultHold) disable_and_park(now_ns);
    power_ = Power::kOff;
    fault_ = FaultRecord{};
    reset_until_ns_.reset();
  } else if (now_ns > *reset_until_ns_) {
    reset_until_ns_.reset();  // the cause did not go: the fault stays latched
    refuse(OperatorCommand::kReset, CommandRefusal::kCauseRemains, fault_.leg, static_cast<std::uint32_t>(fault_.fault), now_ns);
  }
}

// ENGAGING: wait for every drive to report "operation enabled" (the brakes
// hold until then), then rise from park to neutral; then ENGAGED, first
// approaching the reference's start pose when there is one.
bool Runtime::drives_came_up(double t, std::int64_t now_ns) noexcept {
  bool all = true;
  // Only a sample taken after the enable counts: with delayed feedback the
  // newest one may be from before it (or, right after a park, from before
  // the disable: still "enabled").
  for (const auto& f : fb_.leg) all = all && f.state == hal::DriveState::kEnabled && f.stamp_ns > enabled_at_ns_;
  if (!all && t > cfg_.watchdog.enable_timeout) {
    int leg = 0;
    for (int i = 0; i < kLegs; ++i)
      if (fb_.leg[idx(i)].state != hal::DriveState::kEnabled) leg = i;
    const hal::LegFeedback& f = fb_.leg[idx(leg)];
    raise(Fault::kDriveDisabled, leg, drive_disabled_code(static_cast<std::uint8_t>(f.state), f.drive_status, true), now_ns);
  }
  return all;
}

Runtime::Step Runtime::step_engaging(double t, std::int64_t now_ns) noexcept {
  if (phase_ == Phase::kWaitingForDrives) {
    if (!drives_came_up(t, now_ns)) return {limiter_.current(), false};  // the hold (write_hold) holds the legs meanwhile
    // The rise starts now, in this cycle: the law takes over from the hold
    // without a cycle of no command between them, from the force the hold
    // gave last (what the drives hold the platform with now; on CAN the
    // torque a drive reported at the engage was a braked drive's, 0).
    step_->preload(cmd_force(), limiter_.current().pose);
    power_ = Power::kOn;
    enter(State::kEngaging, Phase::kRising, now_ns);
    t = 0.0;
  }
  const PoseSample ref = limit(move_.sample(t));
  if (t >= move_.duration()) {
    enter(State::kEngaged, Phase::kTracking, now_ns);
    engaged_t0_ = 0.0;
    ref_missing_since_.reset();
    if (source_ != nullptr) {
      PoseSample first;
      if (source_->sample(0.0, first)) {
        move_ = MovePath(ref.pose, first.pose, cfg_.motion.engage_velocity, cfg_.motion.engage_acceleration);
        if (move_.duration() > 0.0) phase_ = Phase::kApproaching;
      }
    }
  }
  return {ref, true};
}

Runtime::Step Runtime::step_engaged(double t) noexcept { return {reference(t), true}; }

// ENGAGED's reference: the approach path, then the source's (held when it
// has none; a park is posted when it stays away, or when a scripted run's
// trajectory is finished), through the limiter.
PoseSample Runtime::reference(double t) noexcept {
  if (phase_ == Phase::kApproaching) {
    const PoseSample s = move_.sample(t);
    if (t >= move_.duration()) {
      phase_ = Phase::kTracking;
      engaged_t0_ = t;
      limiter_.reset(s.pose);
    }
    return limit(s);
  }
  PoseSample raw = limiter_.current();
  raw.rate.setZero();
  raw.acc.setZero();
  const double ts = t - engaged_t0_;
  if (source_ != nullptr) {
    PoseSample s;
    if (source_->sample(ts, s)) {
      raw = s;
      ref_missing_since_.reset();
    } else {
      if (!ref_missing_since_) ref_missing_since_ = t;
      if (t - *ref_missing_since_ > cfg_.watchdog.reference_park_after) post(OperatorCommand::kPark);
    }
    if (scripted_ && source_->finished(ts)) post(OperatorCommand::kPark);
  }
  return limit(raw);
}

// PARKING and SAFE_STOP: every axis to rest together, at rest for
// settle_time (SAFE_STOP), then down to park (slower after a fault), then
// the drives are disabled: PARKED.
Runtime::Step Runtime::step_stopping(double t, std::int64_t now_ns) noexcept {
  if (phase_ == Phase::kWaitingForDrives) {  // the rescue's drives coming up (rescue())
    if (!drives_came_up(t, now_ns)) return {limiter_.current(), false};
    step_->preload(cmd_force(), limiter_.current().pose);
    power_ = Power::kOn;
    phase_ = Phase::kDescending;
    stop_settle_t_ = t;
    move_ = MovePath(pose_, cfg_.platform.park, cfg_.safety.rescue_velocity, cfg_.safety.rescue_acceleration);
  }
  if (phase_ == Phase::kBraking) {
    if (now_ns >= brakes_hold_at_ns_) parked(now_ns);
    return {limiter_.current(), false};
  }
  if (phase_ != Phase::kDescending) {
    const PoseSample ref = limit(stop_.sample(t));
    const bool safe = state_ == State::kSafeStop;
    const double settle = safe ? cfg_.motion.settle_time : 0.0;
    if (phase_ == Phase::kDecelerating && t >= stop_.duration()) phase_ = Phase::kSettling;
    if (t >= stop_.duration() + settle) {
      phase_ = Phase::kDescending;
      stop_settle_t_ = t;
      const double slow = safe ? 0.5 : 1.0;
      move_ = MovePath(ref.pose, cfg_.platform.park, slow * cfg_.motion.engage_velocity, slow * cfg_.motion.engage_acceleration);
    }
    return {ref, true};
  }
  const double tm = t - stop_settle_t_;
  const PoseSample ref = limit(move_.sample(tm));
  if (tm < move_.duration()) return {ref, true};
  disable_and_park(now_ns);  // a deliberate disable: the drives let go onto their brakes
  return {ref, false};
}

// The drives are disabled; PARKED once their brakes hold (at once when the
// backend's brake_engage_time() is 0), PARKING's braking phase until then.
void Runtime::disable_and_park(std::int64_t now_ns) noexcept {
  act_.disable();
  power_ = Power::kOff;
  const double brake = act_.brake_engage_time();
  if (!(brake > 0.0)) {
    parked(now_ns);
    return;
  }
  brakes_hold_at_ns_ = now_ns + static_cast<std::int64_t>(std::ceil(brake * 1e9));
  if (state_ != State::kParking && state_ != State::kSafeStop) enter(State::kParking, Phase::kBraking, now_ns);
  phase_ = Phase::kBraking;
}

bool Runtime::brake_test_due(std::uint32_t* code) const noexcept {
  const int every = cfg_.safety.brake_test_every_parks;
  if (every <= 0) return false;
  std::uint32_t c = 0;
  const int since = parks_since_test();
  if (park_count_lost_.load(std::memory_order_relaxed)) c = kParkCountLost;
  else if (since < 0) c = kNoBrakeTest;
  else if (since >= every) c = static_cast<std::uint32_t>(since);
  else return false;
  if (code != nullptr) *code = c;
  return true;
}

int Runtime::parks_since_test() const noexcept {
  const int since = brake_test_parks_since_.load(std::memory_order_acquire);
  if (since < 0) return -1;
  return since + static_cast<int>(parks_.load(std::memory_order_relaxed) - parks_at_test_.load(std::memory_order_relaxed));
}

void Runtime::brake_test_done(bool pass) noexcept {
  if (!pass) {
    brake_test_failed_ = true;
    return;
  }
  parks_at_test_.store(parks_.load(std::memory_order_relaxed), std::memory_order_relaxed);
  brake_test_parks_since_.store(0, std::memory_order_release);
}

bool Runtime::ready_for_maintenance() const noexcept {
  if (state_ != State::kParked || phase_ != Phase::kNone || !at_rest_ || fault_.fault != Fault::kNone) return false;
  if (power_ != Power::kOff || pending_.load(std::memory_order_acquire) != 0) return false;
  if (safety_.open_mask() != 0 || safety_.unknown_mask() != 0) return false;
  for (const hal::LegFeedback& f : fb_.leg)
    if (f.state != hal::DriveState::kDisabled || f.link != hal::LinkFault::kNone || f.power_warning) return false;
  return true;
}

void Runtime::note_maintenance_cycle(State shown, const hal::Feedback& fb, const hal::Command& cmd, std::int64_t now_ns,
                                     std::uint32_t safety_open, std::uint32_t safety_unknown) noexcept {
  if (start_ns_) rec_.t = static_cast<double>(now_ns - *start_ns_) * 1e-9;
  rec_.state = shown;
  for (int i = 0; i < kLegs; ++i) {
    rec_.q[idx(i)] = fb.leg[idx(i)].position;
    rec_.qdot[idx(i)] = fb.leg[idx(i)].velocity;
    rec_.tau[idx(i)] = cmd.force[idx(i)];
    rec_.dq[idx(i)] = 0.0;
    rec_.eps[idx(i)] = 0.0;
  }
  rec_.safety_open = safety_open;
  rec_.safety_unknown = safety_unknown;
}

void Runtime::parked(std::int64_t now_ns) noexcept {
  if (scripted_) script_done_ = true;
  rescuing_ = false;
  parks_.store(parks_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);  // one writer: this thread
  enter(State::kParked, Phase::kNone, now_ns);
}

// Each leg's sample is compared with the reference of the instant it was
// taken (its time stamp, whole cycles back into the reference's history): a
// delayed sample against the current reference would read the delay as
// error (q' T per cycle) and the law would push the leg ahead of its
// reference by that much. The feedforward acceleration is the current one
// (taking it half a cycle and the torque lag ahead made the corners worse:
// 1.29 -> 1.30 mm at 1 kHz, 3.06 -> 3.15 mm at 500 Hz).
LegMotion Runtime::align_reference(const LegMotion& want, std::int64_t now_ns) noexcept {
  // One entry per period: after a late cycle the periods it skipped are
  // filled in between the last entry and this one, so that a sample's age
  // in periods finds the reference of its instant.
  const LegMotion prev = ref_hist_filled_ > 0 ? ref_hist_[idx(ref_hist_head_)] : want;
  for (int k = 1; k <= periods_; ++k) {
    const double w = static_cast<double>(k) / periods_;
    LegMotion& h = ref_hist_[idx((ref_hist_head_ + 1) % kRefHistory)];
    ref_hist_head_ = (ref_hist_head_ + 1) % kRefHistory;
    if (k == periods_) {
      h = want;
    } else {
      h.q = prev.q + w * (want.q - prev.q);
      h.qd = prev.qd + w * (want.qd - prev.qd);
      h.qdd = prev.qdd + w * (want.qdd - prev.qdd);
    }
    ref_hist_filled_ = std::min(ref_hist_filled_ + 1, kRefHistory);
  }
  LegMotion aligned = want;
  for (int i = 0; i < kLegs; ++i) {
    const double age = static_cast<double>(now_ns - fb_.leg[idx(i)].stamp_ns) * 1e-9 / dt_;
    const int back = std::clamp(static_cast<int>(std::lround(std::isfinite(age) ? age : 0.0)), 0, ref_hist_filled_ - 1);
    const LegMotion& h = ref_hist_[idx((ref_hist_head_ - back + kRefHistory) % kRefHistory)];
    aligned.q[i] = h.q[i];
    aligned.qd[i] = h.qd[i];
  }
  return aligned;
}

// While the drives come up one by one (ENGAGING, waiting_for_drives), each
// one already enabled holds its leg where the brakes held it (control/hold.hpp).
bool Runtime::write_hold(const control::LegMeasurement& meas, LegVec& force, std::int64_t now_ns) noexcept {
  force = hold_.force(pose_, meas.q, meas.qd);
  return write_forces(force, now_ns);
}

// The control step (control/step.hpp: the law with its platform context,
// the friction fed forward and identified on line), the output guard and the
// write; false when nothing was written (a fault: the drives were
// quick-stopped).
bool Runtime::control_and_write(const control::LegMeasurement& meas, const LegMotion& aligned, const PoseSample& ref,
                                LegVec& force, std::int64_t now_ns) noexcept {
  const control::LegReference lref{aligned.q, aligned.qd, aligned.qdd};
  // The friction learns while tracking, from every leg's fresh sample, each
  // by its own sample's age.
  control::SampleTiming timing;
  timing.learn = state_ == State::kEngaged;
  timing.learn_payload = state_ == State::kEngaging || state_ == State::kEngaged;
  for (int i = 0; i < kLegs; ++i) {
    timing.fresh = timing.fresh && fresh_[idx(i)];
    timing.age_cycles[idx(i)] = static_cast<double>(now_ns - fb_.leg[idx(i)].stamp_ns) * 1e-9 / dt_;
  }
  const control::ControlOutput out = step_->run(meas, lref, pose_, {ref.pose, ref.rate, ref.acc}, timing, dt_);
  if (control::is_fault(out.status)) {
    raise(Fault::kControllerFault, out.leg, static_cast<std::uint32_t>(out.status), now_ns);
    return false;
  }
  if (out.status == control::ControlStatus::kSaturated) ++counters_.controller_saturated;
  force = out.force;
  // A leg with no new sample this cycle (a lost or late frame) keeps the
  // force it had: a law fed the same old position again would read the
  // reference running away from it and push the leg after it.
  for (int i = 0; i < kLegs; ++i)
    if (!fresh_[idx(i)] && wrote_last_cycle_) force[i] = cmd_.force[idx(i)];
  return write_forces(force, now_ns);
}

// Every force that leaves for the drives goes through here, once per cycle:
// finite (else the step cannot be trusted: controller-fault, the drives are
// quick-stopped, nothing is written) and within the force limit.
bool Runtime::write_forces(LegVec& force, std::int64_t now_ns) noexcept {
  const control::OutputCheck c = control::guard_output(force, force_limit_);
  if (!c.finite) {
    raise(Fault::kControllerFault, c.leg, static_cast<std::uint32_t>(control::ControlStatus::kFaultNonFiniteOutput), now_ns);
    force.setZero();
    return false;
  }
  if (c.clamped) ++counters_.output_clamped;
  for (int i = 0; i < kLegs; ++i) cmd_.force[idx(i)] = force[i];
  act_.write(cmd_);
  step_->written(force);
  return true;
}

void Runtime::record(const control::LegMeasurement& meas, const LegMotion& want, const LegMotion& aligned,
                     const PoseSample& ref, const LegVec& force, std::int64_t now_ns) noexcept {
  rec_.t = static_cast<double>(now_ns - *start_ns_) * 1e-9;
  rec_.state = state_;
  rec_.fault = static_cast<std::uint8_t>(fault_.fault);
  rec_.fault_leg = fault_.leg;
  rec_.refusals = static_cast<std::uint32_t>(counters_.refusals);
  rec_.refusal = static_cast<std::uint8_t>(refused_.reason);
  rec_.refused_command = static_cast<std::uint8_t>(refused_.command);
  rec_.refusal_leg = refused_.leg;
  rec_.refusal_code = refused_.code;
  rec_.safety_open = safety_.open_mask();
  rec_.safety_unknown = safety_.unknown_mask();
  rec_.safety_outputs = outputs_;
  const Vec6 p = pose_.as_vec(), pr = ref.pose.as_vec();
  const control::ControllerView& v = controller_->view();
  double max_eps = 0.0, max_dq = 0.0;
  for (int i = 0; i < kLegs; ++i) {
    rec_.pose[idx(i)] = p[i];
    rec_.pose_ref[idx(i)] = pr[i];
    rec_.q[idx(i)] = meas.q[i];
    rec_.q_ref[idx(i)] = want.q[i];
    rec_.qdot[idx(i)] = meas.qd[i];
    rec_.dq[idx(i)] = aligned.q[i] - meas.q[i];
    rec_.tau[idx(i)] = force[i];
    rec_.kr[idx(i)] = v.kr_hat[i];
    rec_.dg[idx(i)] = v.dg_hat[i];
    rec_.bias[idx(i)] = v.bias_hat[i];
    max_dq = std::max(max_dq, std::abs(rec_.dq[idx(i)]));
  }
  for (int i = 0; i < kLegs; ++i) {
    rec_.eps[idx(i)] = rec_.dq[idx(i)] - rec_.dq[idx((i + 1) % kLegs)];
    max_eps = std::max(max_eps, std::abs(rec_.eps[idx(i)]));
  }
  if (state_ == State::kSafeStop) worst_stop_eps_ = std::max(worst_stop_eps_, max_eps);
  if (tracking()) {
    max_dq_engaged_ = std::max(max_dq_engaged_, max_dq);
    ++tracking_cycles_;
  }
}

void Runtime::cycle(std::int64_t now_ns) noexcept {
  if (!start_ns_) start_ns_ = now_ns;
  // Periods since the last cycle: more than one after a late cycle (the loop
  // skipped the deadlines it missed); the reference catches up by as many.
  periods_ = 1;
  if (last_cycle_ns_) {
    const double p = static_cast<double>(now_ns - *last_cycle_ns_) / (dt_ * 1e9);
    periods_ = p < 1.5 ? 1 : p > ReferenceLimiter::kMaxCatchUp ? ReferenceLimiter::kMaxCatchUp : static_cast<int>(p + 0.5);
  }
  last_cycle_ns_ = now_ns;
  fault_edge_ = false;
  ++counters_.cycles;
  read_feedback();
  // The safety chain first: an opened emergency-stop chain explains the
  // drive faults its STO causes, which the feedback checks would latch.
  check_safety(now_ns);
  const bool feedback_ok = check_feedback(now_ns);
  const control::LegMeasurement meas = measure(now_ns);
  if (state_ == State::kBoot) {
    // The first cycle with feedback from every drive: the platform rests on its brakes.
    enter(State::kParked, Phase::kNone, now_ns);
    script_engage_ = scripted_ && fault_.fault == Fault::kNone && !script_done_;
  }
  // A scripted run engages once its safety lines have been heard (a drive's
  // or a module's first PDO comes after the boot), or after input_timeout
  // without them: then the engage is refused with the line that is silent.
  // With [safety] brake_test_at_park it waits, too, for a due brake test
  // the loop runs first (unless that could not start).
  const bool test_first = cfg_.safety.brake_test_at_park && !brake_test_not_started_ && !brake_test_failed_ && brake_test_due();
  if (script_engage_ && !test_first &&
      (safety_.all_heard() || static_cast<double>(now_ns - *start_ns_) * 1e-9 > cfg_.safety.input_timeout)) {
    script_engage_ = false;
    post(OperatorCommand::kEngage);
  }
  take_commands(now_ns);
  finish_reset(now_ns);

  const double t = static_cast<double>(now_ns - state_since_ns_) * 1e-9;
  Step step{limiter_.current(), false};
  switch (state_) {
    case State::kBoot:
    case State::kParked:
    case State::kBrakeTest:  // never the runtime's own: the loop's maintenance window
    case State::kFaultHold: break;
    case State::kEngaging: step = step_engaging(t, now_ns); break;
    case State::kEngaged: step = step_engaged(t); break;
    case State::kParking:
    case State::kSafeStop: step = step_stopping(t, now_ns); break;
  }

  const LegMotion want = leg_motion(cfg_.platform.geometry, step.ref.pose, step.ref.rate, step.ref.acc);
  const LegMotion aligned = align_reference(want, now_ns);
  // The output (hal/actuators.hpp, contract 2): while the drives are
  // commanded, one command this cycle -- the hold while they come up, the
  // law once they are all enabled. Feedback that cannot be trusted has
  // latched a fault above that quick-stopped them: then nothing is written.
  LegVec force = LegVec::Zero();
  bool wrote = false, law = false;
  if (commanded() && feedback_ok) {
    if (phase_ == Phase::kWaitingForDrives) {  // ENGAGING, or a rescue's PARKING
      wrote = write_hold(meas, force, now_ns);
    } else if (step.drive) {
      wrote = law = control_and_write(meas, aligned, step.ref, force, now_ns);
    }
  }
  if (!wrote && step_) step_->not_written();
  if (commanded() && !wrote) ++counters_.unwritten;
  wrote_last_cycle_ = wrote;
  write_outputs();  // before the cycle closes: a module's outputs go out with it (CAN: its RPDO1)
  act_.end_cycle();
  // The loop's own behaviour, on the final forces and the dq the record logs.
  if (const MonitorTrip m = monitors_.update(law, aligned.q - meas.q, force, now_ns)) raise(m.fault, m.leg, m.code, now_ns);
  record(meas, want, aligned, step.ref, force, now_ns);
  update_rest(now_ns);
  counters_.limiter = limiter_.events();
}

}  // namespace stewart::runtime
