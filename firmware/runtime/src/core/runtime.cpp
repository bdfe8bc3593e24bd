// The runtime's state machine and its cycle (see runtime.hpp).
#include "stewart/runtime/runtime.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "stewart/control/factory.hpp"
#include "stewart/model/dynamics.hpp"

namespace stewart::runtime {

namespace {
std::size_t idx(int i) { return static_cast<std::size_t>(i); }
// A leg whose measured length is this far beyond its hard limits is not
// where the mechanics allow: the sensor or the mechanics are broken.
constexpr double kOutOfRangeMargin = 0.02;  // [m]
}  // namespace

const char* to_string(OperatorCommand c) noexcept {
  switch (c) {
    case OperatorCommand::kNone: return "none";
    case OperatorCommand::kEngage: return "engage";
    case OperatorCommand::kPark: return "park";
    case OperatorCommand::kReset: return "reset";
    case OperatorCommand::kStop: return "stop";
  }
  return "unknown";
}

Runtime::Runtime(const RuntimeConfig& cfg, hal::Actuators& actuators, ReferenceSource* reference)
    : cfg_(cfg),
      act_(actuators),
      source_(reference),
      limiter_(cfg.platform, cfg.limits, 1.0 / cfg.loop.rate_hz),
      dt_(1.0 / cfg.loop.rate_hz),
      force_limit_(cfg.limits.force > 0.0 ? cfg.limits.force : cfg.platform.actuator.force_limit()),
      monitors_(cfg.watchdog) {
  model_ = std::make_unique<Dynamics>(cfg.platform.geometry, cfg.platform.mass);
  control::MakeResult made = control::make_controller(cfg.controller.name, cfg.controller.gains, model_.get());
  if (!made) {
    error_ = made.error;
    return;
  }
  controller_ = std::move(made.controller);
  pose_ = cfg.platform.park;
}

Runtime::~Runtime() = default;

bool Runtime::controllable(Fault f) noexcept {
  // Faults after which every leg still has a working drive and trustworthy
  // feedback: the loop brings the platform to rest itself. Not an
  // oscillation or a following error: then the loop itself cannot be trusted
  // (monitors.hpp), and the drives' quick stop holds the legs.
  switch (f) {
    case Fault::kLoopOverrun:
    case Fault::kOperatorStop:
    case Fault::kLegOutOfRange:
    case Fault::kForwardKinematics:
    case Fault::kReferenceTimeout:
      return true;
    default:
      return false;
  }
}

void Runtime::enter(State s, std::int64_t now_ns) noexcept {
  state_ = s;
  state_since_ns_ = now_ns;
}

void Runtime::raise(Fault f, int leg, std::uint32_t code, std::int64_t now_ns) noexcept {
  if (fault_.fault != Fault::kNone) {
    // Already latched: only an escalation changes what we do.
    if (state_ == State::kSafeStop && !controllable(f)) {
      act_.quick_stop();
      enter(State::kFaultHold, now_ns);
      if (scripted_) script_done_ = true;
    }
    return;
  }
  fault_ = FaultRecord{f, static_cast<std::int8_t>(leg), code, now_ns};
  fault_edge_ = true;
  ++counters_.faults;
  const bool moving = state_ == State::kEngaging || state_ == State::kEngaged || state_ == State::kParking;
  if (moving && controllable(f)) {
    stop_ = StopPath(limiter_.current(), cfg_.motion.stop_deceleration);
    stop_settled_ = false;
    enter(State::kSafeStop, now_ns);
  } else if (moving || state_ == State::kSafeStop) {
    act_.quick_stop();
    enter(State::kFaultHold, now_ns);
    if (scripted_) script_done_ = true;  // nobody is there to reset it: the run ends holding
  }
  // PARKED / BOOT / FAULT_HOLD: drives are off or holding; the latch blocks engage.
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
    } else if (active && drives_enabled_ && !awaiting_enabled_ && f.state != hal::DriveState::kEnabled &&
               state_ != State::kFaultHold) {
      raise(Fault::kDriveDisabled, i, static_cast<std::uint32_t>(f.state), now_ns);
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

void Runtime::update_rest(std::int64_t now_ns) noexcept {
  if (state_ == State::kParked) {
    at_rest_ = true;
    return;
  }
  if (state_ != State::kFaultHold) {
    at_rest_ = false;
    still_since_ns_ = -1;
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
    still_since_ns_ = -1;
  else if (still_since_ns_ < 0)
    still_since_ns_ = now_ns;
  const double still = still_since_ns_ < 0 ? 0.0 : static_cast<double>(now_ns - still_since_ns_) * 1e-9;
  const double held = static_cast<double>(now_ns - state_since_ns_) * 1e-9;
  at_rest_ = still >= kRestTime || held >= kHoldLinger;
}

bool Runtime::cause_gone() const noexcept {
  for (int i = 0; i < kLegs; ++i) {
    const hal::LegFeedback& f = fb_.leg[idx(i)];
    if (f.state == hal::DriveState::kFault || f.state == hal::DriveState::kOffline) return false;
    if (f.link != hal::LinkFault::kNone) return false;
    if (!std::isfinite(f.position) || !std::isfinite(f.velocity)) return false;
  }
  return true;
}

void Runtime::handle_command(OperatorCommand c, std::int64_t now_ns) noexcept {
  switch (c) {
    case OperatorCommand::kEngage:
      if (state_ != State::kParked || fault_.fault != Fault::kNone) return;
      if (!act_.enable().ok) {  // enable() names the drive; the fault carries the code
        raise(Fault::kDriveFault, -1, 0, now_ns);
        return;
      }
      drives_enabled_ = true;
      awaiting_enabled_ = true;
      enabled_at_ns_ = now_ns;
      monitors_.reset();
      {
        LegVec holding;
        for (int i = 0; i < kLegs; ++i) holding[i] = fb_.leg[idx(i)].force;
        controller_->reset();
        controller_->preload(holding);
      }
      move_ = MovePath(pose_, cfg_.platform.neutral, cfg_.motion.engage_velocity, cfg_.motion.engage_acceleration);
      limiter_.reset(pose_);
      enter(State::kEngaging, now_ns);
      return;
    case OperatorCommand::kPark:
      if (state_ != State::kEngaging && state_ != State::kEngaged) return;
      stop_ = StopPath(limiter_.current(), cfg_.motion.stop_deceleration);
      stop_settled_ = false;
      enter(State::kParking, now_ns);
      return;
    case OperatorCommand::kStop:
      raise(Fault::kOperatorStop, -1, 0, now_ns);
      return;
    case OperatorCommand::kReset:
      if (fault_.fault == Fault::kNone) return;
      if (state_ != State::kFaultHold && state_ != State::kParked) return;  // a safe stop finishes first
      if (!act_.reset_faults().ok) return;  // a drive's fault persists: refused
      reset_until_ns_ = now_ns + kResetWindow;
      return;
    case OperatorCommand::kNone:
      return;
  }
}

PoseSample Runtime::reference(double t, std::int64_t now_ns) noexcept {
  if (approaching_) {
    const PoseSample s = move_.sample(t);
    if (t >= move_.duration()) {
      approaching_ = false;
      engaged_t0_ = t;
      limiter_.reset(s.pose);
    }
    return limiter_.step(s);
  }
  PoseSample raw = limiter_.current();
  raw.rate.setZero();
  raw.acc.setZero();
  const double ts = t - engaged_t0_;
  if (source_ != nullptr) {
    PoseSample s;
    if (source_->sample(ts, s)) {
      raw = s;
      ref_missing_since_ = -1.0;
    } else {
      if (ref_missing_since_ < 0.0) ref_missing_since_ = t;
      if (t - ref_missing_since_ > cfg_.watchdog.reference_park_after) post(OperatorCommand::kPark);
    }
    if (scripted_ && source_->finished(ts)) post(OperatorCommand::kPark);
  }
  (void)now_ns;
  return limiter_.step(raw);
}

void Runtime::cycle(std::int64_t now_ns) noexcept {
  if (start_ns_ < 0) start_ns_ = now_ns;
  fault_edge_ = false;
  ++counters_.cycles;
  act_.read(fb_);
  for (int i = 0; i < kLegs; ++i) {
    fresh_[idx(i)] = fb_.leg[idx(i)].sequence != last_seq_[idx(i)];
    last_seq_[idx(i)] = fb_.leg[idx(i)].sequence;
  }
  const bool feedback_ok = check_feedback(now_ns);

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

  if (state_ == State::kBoot) {
    // The first cycle with feedback from every drive: the platform rests on its brakes.
    enter(State::kParked, now_ns);
    if (scripted_ && fault_.fault == Fault::kNone && !script_done_) post(OperatorCommand::kEngage);
  }
  // Every command posted since the last cycle, most restrictive first. What
  // a stop or a park in the same cycle would undo is dropped: a reset beside
  // a stop (it would clear the stop at once), an engage beside either.
  if (const std::uint8_t posted = pending_.exchange(0, std::memory_order_acq_rel); posted != 0) {
    const auto has = [posted](OperatorCommand k) { return (posted & command_bit(k)) != 0; };
    const bool stop = has(OperatorCommand::kStop), park = has(OperatorCommand::kPark);
    const auto take = [&](OperatorCommand k, bool superseded) {
      if (!has(k)) return;
      ++counters_.commands;
      if (superseded)
        ++counters_.commands_superseded;
      else
        handle_command(k, now_ns);
    };
    take(OperatorCommand::kStop, false);
    take(OperatorCommand::kPark, false);
    take(OperatorCommand::kReset, stop);
    take(OperatorCommand::kEngage, stop || park);
  }
  if (reset_until_ns_ >= 0) {
    if (fault_.fault != Fault::kNone && cause_gone()) {
      if (state_ == State::kFaultHold) {
        act_.disable();
        drives_enabled_ = false;
        enter(State::kParked, now_ns);
      }
      fault_ = FaultRecord{};
      reset_until_ns_ = -1;
    } else if (now_ns > reset_until_ns_) {
      reset_until_ns_ = -1;  // the cause did not go: the fault stays latched
    }
  }

  const double t = static_cast<double>(now_ns - state_since_ns_) * 1e-9;
  bool drive = false;
  PoseSample ref = limiter_.current();
  switch (state_) {
    case State::kBoot:
    case State::kParked:
    case State::kFaultHold:
      break;
    case State::kEngaging:
      if (awaiting_enabled_) {
        bool all = true;
        // Only a sample taken after the enable counts: with delayed
        // feedback the newest one may be from before it (or, right after a
        // park, from before the disable: still "enabled").
        for (const auto& f : fb_.leg) all = all && f.state == hal::DriveState::kEnabled && f.stamp_ns > enabled_at_ns_;
        if (all) {
          awaiting_enabled_ = false;
          state_since_ns_ = now_ns;  // the rise starts now
        } else if (t > kEnableTimeout) {
          awaiting_enabled_ = false;
          int leg = 0;
          for (int i = 0; i < kLegs; ++i)
            if (fb_.leg[idx(i)].state != hal::DriveState::kEnabled) leg = i;
          raise(Fault::kDriveDisabled, leg, static_cast<std::uint32_t>(fb_.leg[idx(leg)].state), now_ns);
        }
        break;  // brakes still hold until every drive is enabled
      }
      ref = limiter_.step(move_.sample(t));
      drive = true;
      if (t >= move_.duration()) {
        enter(State::kEngaged, now_ns);
        approaching_ = false;
        engaged_t0_ = 0.0;
        ref_missing_since_ = -1.0;
        if (source_ != nullptr) {
          PoseSample first;
          if (source_->sample(0.0, first)) {
            move_ = MovePath(ref.pose, first.pose, cfg_.motion.engage_velocity, cfg_.motion.engage_acceleration);
            approaching_ = move_.duration() > 0.0;
          }
        }
      }
      break;
    case State::kEngaged:
      ref = reference(t, now_ns);
      drive = true;
      break;
    case State::kParking:
    case State::kSafeStop:
      drive = true;
      if (!stop_settled_) {
        ref = limiter_.step(stop_.sample(t));
        const double settle = state_ == State::kSafeStop ? cfg_.motion.settle_time : 0.0;
        if (t >= stop_.duration() + settle) {
          stop_settled_ = true;
          stop_settle_t_ = t;
          // The descent to park is slower after a fault.
          const double slow = state_ == State::kSafeStop ? 0.5 : 1.0;
          move_ = MovePath(ref.pose, cfg_.platform.park, slow * cfg_.motion.engage_velocity,
                           slow * cfg_.motion.engage_acceleration);
        }
      } else {
        const double tm = t - stop_settle_t_;
        ref = limiter_.step(move_.sample(tm));
        if (tm >= move_.duration()) {
          act_.disable();
          drives_enabled_ = false;
          if (scripted_) script_done_ = true;
          enter(State::kParked, now_ns);
          drive = false;
        }
      }
      break;
  }

  const LegMotion want = leg_motion(cfg_.platform.geometry, ref.pose, ref.rate, ref.acc);
  // Each leg's sample is compared with the reference of the instant it was
  // taken (its time stamp, whole cycles back into the reference's history):
  // a delayed sample against the current reference would read the delay as
  // error (q' T per cycle) and the law would push the leg ahead of its
  // reference by that much. The feedforward acceleration is the current one
  // (taking it half a cycle and the torque lag ahead made the corners worse:
  // 1.29 -> 1.30 mm at 1 kHz, 3.06 -> 3.15 mm at 500 Hz).
  ref_hist_head_ = (ref_hist_head_ + 1) % kRefHistory;
  ref_hist_[idx(ref_hist_head_)] = want;
  ref_hist_filled_ = std::min(ref_hist_filled_ + 1, kRefHistory);
  LegMotion aligned = want;
  for (int i = 0; i < kLegs; ++i) {
    const double age = static_cast<double>(now_ns - fb_.leg[idx(i)].stamp_ns) * 1e-9 / dt_;
    const int back = std::clamp(static_cast<int>(std::lround(std::isfinite(age) ? age : 0.0)), 0, ref_hist_filled_ - 1);
    const LegMotion& h = ref_hist_[idx((ref_hist_head_ - back + kRefHistory) % kRefHistory)];
    aligned.q[i] = h.q[i];
    aligned.qd[i] = h.qd[i];
  }
  LegVec force = LegVec::Zero();
  bool wrote = false;
  if (drive && feedback_ok) {
    const control::LegReference lref{aligned.q, aligned.qd, aligned.qdd};
    control::ControlOutput out;
    if (controller_->requires_platform_context()) {
      control::PlatformContext ctx;
      const LegGeometry legs = inverse_kinematics(cfg_.platform.geometry, pose_);
      ctx.position = pose_.position;
      ctx.rotation = rotation_from_angles(pose_.angles);
      ctx.twist = jacobian(legs).partialPivLu().solve(meas.qd);
      ctx.twist_ref = twist_from_pose_rate(ref.pose.angles, ref.rate);
      ctx.twist_dot_ref = twist_dot_from_pose_acc(ref.pose.angles, ref.rate, ref.acc);
      out = controller_->step(meas, lref, ctx, dt_);
    } else {
      out = controller_->step(meas, lref, dt_);
    }
    if (control::is_fault(out.status)) {
      raise(Fault::kControllerFault, out.leg, static_cast<std::uint32_t>(out.status), now_ns);
    } else {
      if (out.status == control::ControlStatus::kSaturated) ++counters_.controller_saturated;
      bool clamped = false;
      for (int i = 0; i < kLegs; ++i) {
        double f = out.force[i];
        if (!std::isfinite(f)) f = 0.0;  // never reached (the controller checks), kept as the last guard
        if (std::abs(f) > force_limit_) {
          f = std::clamp(f, -force_limit_, force_limit_);
          clamped = true;
        }
        force[i] = f;
      }
      if (clamped) ++counters_.output_clamped;
      // Only write while still in a driving state (a fault above may have changed it).
      if (state_ == State::kEngaging || state_ == State::kEngaged || state_ == State::kParking ||
          state_ == State::kSafeStop) {
        // A leg with no new sample this cycle (a lost or late frame) keeps
        // the force it had: a law fed the same old position again would
        // read the reference running away from it and push the leg after it.
        for (int i = 0; i < kLegs; ++i) {
          if (!fresh_[idx(i)] && wrote_last_cycle_) force[i] = cmd_.force[idx(i)];
          cmd_.force[idx(i)] = force[i];
        }
        wrote = true;
        act_.write(cmd_);
      }
    }
  }

  wrote_last_cycle_ = wrote;
  // The loop's own behaviour, on the final forces and the dq the record logs.
  if (const MonitorTrip m = monitors_.update(wrote, aligned.q - meas.q, force, now_ns)) raise(m.fault, m.leg, m.code, now_ns);

  // The record of this cycle.
  rec_.t = static_cast<double>(now_ns - start_ns_) * 1e-9;
  rec_.state = state_;
  rec_.fault = static_cast<std::uint8_t>(fault_.fault);
  rec_.fault_leg = fault_.leg;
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
  update_rest(now_ns);
  if (state_ == State::kEngaged && !approaching_) max_dq_engaged_ = std::max(max_dq_engaged_, max_dq);
  counters_.limiter = limiter_.events();
}

}  // namespace stewart::runtime
