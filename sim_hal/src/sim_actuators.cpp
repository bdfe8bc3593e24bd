// Simulated drives and simulated time (see sim_actuators.hpp).
#include "stewart/sim/sim_actuators.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>

#include "stewart/common/clock.hpp"

namespace stewart::sim {

SimClock::SimClock(Plant& plant, double pace) noexcept : plant_(plant), pace_(pace) {
  wall_origin_ns_ = monotonic_ns() - now_ns_unpaced(plant);
}

std::int64_t SimClock::now_ns_unpaced(const Plant& plant) noexcept {
  return static_cast<std::int64_t>(std::llround(plant.time() * 1e9));
}

std::int64_t SimClock::now_ns() noexcept { return now_ns_unpaced(plant_); }

void SimClock::sleep_until(std::int64_t deadline_ns) noexcept {
  const auto target = static_cast<std::int64_t>(std::ceil(static_cast<double>(deadline_ns) * 1e-9 / plant_.dt() - 1e-9));
  plant_.advance_to_step(target);
  if (pace_ > 0.0) {
    sleep_until_monotonic_ns(wall_origin_ns_ + static_cast<std::int64_t>(static_cast<double>(deadline_ns) / pace_));
  }
}

SimActuators::SimActuators(Plant& plant, double control_period) noexcept
    : plant_(plant), period_(control_period), sensor_(plant.config().sensor), rng_(plant.config().sensor.seed) {
  sensor_.latency_cycles = std::clamp(sensor_.latency_cycles, 0, SensorConfig::kMaxLatency);
  // The observer's nominal period is the loop's: one sample per read().
  estimated_ = sensor_.velocity == VelocitySource::kEstimated;
  observer_.fill(estimation::VelocityObserver(period_, sensor_.velocity_bandwidth_hz));
  state_.fill(hal::DriveState::kDisabled);
  // A disabled (or faulted) drive's spring-applied brake holds up to twice
  // the force limit, brake_engage_delay after the drive let go.
  mechanics_.fill(DriveMechanics(2.0 * plant_.force_limit(), std::max(0.0, plant.config().drive.brake_engage_delay)));
  for (DriveMechanics& m : mechanics_) m.set_quick_stop_deceleration(plant.config().drive.quick_stop_deceleration);
  apply_drive_side_forces();
}

hal::RequestResult SimActuators::request_enable() noexcept {
  for (int i = 0; i < kLegs; ++i) {
    if (state_[static_cast<std::size_t>(i)] == hal::DriveState::kFault)
      return hal::RequestResult::refused(hal::Refusal::kDriveFault, i, fault_code_[static_cast<std::size_t>(i)]);
  }
  command_ = plant_.actuator_force();  // bumpless: the drive starts from the force it holds
  commanded_ = true;
  unwritten_run_ = 0;
  request_.fill(DriveRequest::kEnable);
  for (int i = 0; i < kLegs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (enable_delay_[i] > 0.0 && state_[k] != hal::DriveState::kEnabled) {
      enable_at_[i] = plant_.time() + enable_delay_[i];  // still on its brake until then
    } else {
      state_[k] = hal::DriveState::kEnabled;
    }
  }
  apply_drive_side_forces();
  return hal::RequestResult::accepted();
}

void SimActuators::delay_enable(int leg, double seconds) noexcept {
  if (!std::isfinite(seconds) || seconds < 0.0) return;
  if (leg < 0) {
    enable_delay_.setConstant(seconds);
  } else if (leg < kLegs) {
    enable_delay_[leg] = seconds;
  }
}

void SimActuators::disable() noexcept {
  commanded_ = false;
  request_.fill(DriveRequest::kDisable);
  enable_at_.setConstant(-1.0);
  for (auto& s : state_)
    if (s != hal::DriveState::kFault) s = hal::DriveState::kDisabled;
  apply_drive_side_forces();
}

void SimActuators::quick_stop() noexcept {
  commanded_ = false;
  request_.fill(DriveRequest::kQuickStop);
  enable_at_.setConstant(-1.0);
  for (auto& s : state_)
    if (s == hal::DriveState::kEnabled) s = hal::DriveState::kQuickStop;
  apply_drive_side_forces();
}

hal::RequestResult SimActuators::request_fault_reset() noexcept {
  // As the CAN master: the reset edge, and the drives then stay disabled.
  commanded_ = false;
  request_.fill(DriveRequest::kDisable);
  reset_edge_ = true;
  enable_at_.setConstant(-1.0);
  // A low DC link is not a fault a reset clears: it stays until the mains
  // are back (restore_power()), as a drive's EMCY 0x3220 stays on CAN until
  // its EMCY 0x0000, and a low 0x6079 until the voltage is back.
  hal::RequestResult result = hal::RequestResult::accepted();
  for (int i = 0; i < kLegs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (state_[k] == hal::DriveState::kEnabled || state_[k] == hal::DriveState::kQuickStop) state_[k] = hal::DriveState::kDisabled;
    if (state_[k] != hal::DriveState::kFault) continue;
    if (persistent_[k]) {
      if (result.ok()) result = hal::RequestResult::refused(hal::Refusal::kFaultPersists, i, fault_code_[k]);
      continue;
    }
    state_[k] = hal::DriveState::kDisabled;
    fault_code_[k] = 0;
  }
  apply_drive_side_forces();
  return result;
}

void SimActuators::inject_drive_fault(int leg, std::uint16_t code, bool persistent) noexcept {
  if (leg < 0 || leg >= kLegs) return;
  persistent_[static_cast<std::size_t>(leg)] = persistent;
  // The brake engages now if the drive was holding the leg; a disabled
  // drive's brake has held it all along (where it engaged, not where it sags to).
  state_[static_cast<std::size_t>(leg)] = hal::DriveState::kFault;
  fault_code_[static_cast<std::size_t>(leg)] = code;
  apply_drive_side_forces();
}

void SimActuators::freeze_feedback(int leg, bool frozen) noexcept {
  if (leg >= 0 && leg < kLegs) frozen_[static_cast<std::size_t>(leg)] = frozen;
}

void SimActuators::glitch_position(int leg, double offset) noexcept {
  if (leg >= 0 && leg < kLegs) glitch_[static_cast<std::size_t>(leg)] = offset;
}

bool SimActuators::hold_brakes(bool closed) {
  for (int i = 0; i < kLegs; ++i) mechanics_[static_cast<std::size_t>(i)].hold_brake(closed, plant_.leg_length()[i]);
  apply_drive_side_forces();
  return true;
}

void SimActuators::weaken_brake(int leg, double factor) noexcept {
  if (leg < 0 || leg >= kLegs || !std::isfinite(factor) || factor < 0.0) return;
  mechanics_[static_cast<std::size_t>(leg)].set_brake_capacity(factor * 2.0 * plant_.force_limit());
}

void SimActuators::drift_position(int leg, double rate) noexcept {
  if (leg < 0 || leg >= kLegs || !std::isfinite(rate)) return;
  drift_rate_[static_cast<std::size_t>(leg)] = rate;
  drift_since_[static_cast<std::size_t>(leg)] = plant_.time();
}

void SimActuators::drop_enable(int leg) noexcept {
  if (leg < 0 || leg >= kLegs) return;
  const auto k = static_cast<std::size_t>(leg);
  if (state_[k] != hal::DriveState::kEnabled) return;
  state_[k] = hal::DriveState::kDisabled;
  apply_drive_side_forces();
}

void SimActuators::report_nan(int leg, bool on) noexcept {
  if (leg >= 0 && leg < kLegs) nan_[static_cast<std::size_t>(leg)] = on;
}

void SimActuators::warn_undervoltage(int leg) noexcept {
  for (int i = 0; i < kLegs; ++i)
    if (leg < 0 || leg == i) power_warning_[static_cast<std::size_t>(i)] = true;
}

void SimActuators::restore_power(int leg) noexcept {
  for (int i = 0; i < kLegs; ++i)
    if (leg < 0 || leg == i) power_warning_[static_cast<std::size_t>(i)] = false;
}

void SimActuators::delay_feedback(int leg, int cycles) noexcept {
  if (leg >= 0 && leg < kLegs) extra_delay_[static_cast<std::size_t>(leg)] = std::clamp(cycles, 0, SensorConfig::kMaxLatency);
}

void SimActuators::seize(int leg) noexcept {
  if (leg < 0 || leg >= kLegs) return;
  // A drive that is not enabled has its brake on already (where it engaged).
  mechanics_[static_cast<std::size_t>(leg)].seize(plant_.leg_length()[leg]);
  apply_drive_side_forces();
}

void SimActuators::scale_force(int leg, double factor) noexcept {
  if (!std::isfinite(factor)) return;
  if (leg < 0) {
    force_scale_.setConstant(factor);
  } else if (leg < kLegs) {
    force_scale_[leg] = factor;
  }
  apply_drive_side_forces();
}

void SimActuators::write(const hal::Command& cmd) noexcept {
  for (int i = 0; i < kLegs; ++i) command_[i] = cmd.force[static_cast<std::size_t>(i)];
  wrote_ = true;
  apply_drive_side_forces();
}

void SimActuators::end_cycle() noexcept {
  const bool wrote = wrote_;
  if (commanded_ && !wrote) {
    ++output_.repeated;  // command_ stays: the last command is what the drives apply
    if (++unwritten_run_ >= 2) {
      quick_stop();
      ++output_.stopped;
      unwritten_run_ = 0;
    }
  } else {
    unwritten_run_ = 0;
  }
  wrote_ = false;
  if (input_observer_ != nullptr) {
    std::array<DriveInput, kLegs> in{};
    for (int i = 0; i < kLegs; ++i) {
      const auto k = static_cast<std::size_t>(i);
      in[k].request = reset_edge_ ? DriveRequest::kFaultReset : request_[k];
      in[k].state = state_[k];
      in[k].force = command_[i];
      in[k].written = wrote;
    }
    input_observer_->on_cycle(plant_.time(), in);
  }
  reset_edge_ = false;
}

void SimActuators::apply_drive_side_forces() noexcept {
  LegVec f;
  const LegVec& l = plant_.leg_length();
  const LegVec& ld = plant_.leg_velocity();
  const LegVec& fa = plant_.actuator_force();
  // What each drive state makes the drive do (hal::DriveState order): a
  // faulted drive's power stage is off at once.
  static constexpr Mechanics kMode[] = {Mechanics::kBrake, Mechanics::kBrake, Mechanics::kTorque, Mechanics::kHold,
                                        Mechanics::kOff};
  static_assert(static_cast<int>(hal::DriveState::kEnabled) == 2 && static_cast<int>(hal::DriveState::kQuickStop) == 3 &&
                static_cast<int>(hal::DriveState::kFault) == 4);
  for (int i = 0; i < kLegs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Mechanics m = kMode[static_cast<std::size_t>(state_[k])];
    f[i] = mechanics_[k].force(m, force_scale_[i] * command_[i], l[i], ld[i], fa[i], plant_.time());
  }
  plant_.set_force_command(f);
}

void SimActuators::read(hal::Feedback& out) noexcept {
  // Slow drives reaching "operation enabled" (delay_enable()).
  for (int i = 0; i < kLegs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (enable_at_[i] < 0.0 || plant_.time() < enable_at_[i]) continue;
    enable_at_[i] = -1.0;
    if (state_[k] == hal::DriveState::kDisabled) {
      state_[k] = hal::DriveState::kEnabled;
      command_[i] = plant_.actuator_force()[i];
      apply_drive_side_forces();
    }
  }
  // The drive's own hold loop runs at the loop rate too.
  bool own_loop = false;
  for (auto s : state_) own_loop = own_loop || s != hal::DriveState::kEnabled;
  for (const DriveMechanics& m : mechanics_) own_loop = own_loop || m.seized() || m.brake_closing() || m.brake_held();
  if (own_loop) apply_drive_side_forces();

  head_ = (head_ + 1) % static_cast<int>(history_.size());
  hal::Feedback& now = history_[static_cast<std::size_t>(head_)];
  const auto stamp = static_cast<std::int64_t>(std::llround(plant_.time() * 1e9));
  history_time_[static_cast<std::size_t>(head_)] = stamp;
  for (int i = 0; i < kLegs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    hal::LegFeedback& f = now.leg[k];
    if (frozen_[k]) {
      f = last_out_.leg[k];  // nothing new from this drive: same sample, same stamp
      continue;
    }
    double q = plant_.leg_length()[i];
    if (sensor_.position_noise > 0.0) q += sensor_.position_noise * normal_(rng_);
    if (sensor_.position_quantum > 0.0) q = std::round(q / sensor_.position_quantum) * sensor_.position_quantum;
    double v = plant_.leg_velocity()[i];
    if (!estimated_ && sensor_.velocity_noise > 0.0) v += sensor_.velocity_noise * normal_(rng_);
    q += glitch_[k];
    glitch_[k] = 0.0;
    if (drift_rate_[k] != 0.0) q += drift_rate_[k] * (plant_.time() - drift_since_[k]);
    if (nan_[k]) q = std::numeric_limits<double>::quiet_NaN();
    // Estimated: from the position exactly as this sample reports it (a
    // glitch included, as a master would see it; a NaN is left out by the
    // observer), now, before the latency line, so the sample carries its own
    // estimate as a TPDO does. There is no measured velocity, so no
    // velocity_noise either.
    if (estimated_) v = observer_[k].update(q, stamp);
    f.position = q;
    f.velocity = v;
    f.force = plant_.actuator_force()[i];
    f.state = state_[k];
    f.fault_code = fault_code_[k];
    f.power_warning = power_warning_[k];
    f.stamp_ns = stamp;
    f.sequence = ++sequence_[k];
  }
  filled_ = std::min(filled_ + 1, static_cast<int>(history_.size()));
  int lag = std::min(sensor_.latency_cycles, filled_ - 1);
  // Samples older than the latency (the loop stalled between reads) are not
  // what a drive would send: take the newest one that is old enough.
  const auto max_age = static_cast<std::int64_t>(std::llround((sensor_.latency_cycles + 0.5) * period_ * 1e9));
  while (lag > 0) {
    const int a = (head_ - lag + static_cast<int>(history_.size())) % static_cast<int>(history_.size());
    if (stamp - history_time_[static_cast<std::size_t>(a)] <= max_age) break;
    --lag;
  }
  const int n = static_cast<int>(history_.size());
  const int at = (head_ - lag + n) % n;
  out = history_[static_cast<std::size_t>(at)];
  // Legs whose frames are delayed: an older sample, as old as the ring allows.
  for (int i = 0; i < kLegs; ++i) {
    const int extra = extra_delay_[static_cast<std::size_t>(i)];
    if (extra == 0) continue;
    const int older = std::min(lag + extra, std::min(filled_ - 1, n - 1));
    out.leg[static_cast<std::size_t>(i)] = history_[static_cast<std::size_t>((head_ - older + n) % n)].leg[static_cast<std::size_t>(i)];
  }
  // Frozen legs keep their last delivered sample regardless of latency.
  for (int i = 0; i < kLegs; ++i)
    if (frozen_[static_cast<std::size_t>(i)]) out.leg[static_cast<std::size_t>(i)] = last_out_.leg[static_cast<std::size_t>(i)];
  last_out_ = out;
}

}  // namespace stewart::sim
