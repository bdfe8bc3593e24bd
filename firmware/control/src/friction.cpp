// Online Coulomb friction identification (see friction.hpp).
#include "stewart/control/friction.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace stewart::control {

void FrictionEstimator::seed(const LegVec& friction) noexcept {
  if (!friction.allFinite()) return;
  initial_ = friction.cwiseMax(0.0).cwiseMin(opt_.max);
  estimate_ = initial_;
}

void FrictionEstimator::update(const LegVec& residual, const LegVec& qd, const LegVec& qdd_ref, double dt) noexcept {
  if (opt_.rate <= 0.0 || !(dt > 0.0)) return;
  const double a = std::min(1.0, opt_.rate * dt), full = 1.0 / opt_.rate;
  const double decay = opt_.accel_window > 0.0 ? std::max(0.0, 1.0 - dt / opt_.accel_window) : 0.0;
  for (int i = 0; i < kLegs; ++i) {
    const double acc = std::abs(qdd_ref[i]);
    accel_peak_[i] = std::isfinite(acc) ? std::max(acc, decay * accel_peak_[i]) : opt_.accel_gate + 1.0;
    const double r = residual[i], v = qd[i];
    if (!std::isfinite(r) || !std::isfinite(v) || !(accel_peak_[i] < opt_.accel_gate)) continue;
    if (v > opt_.gate_velocity) {
      // The first samples each way set the mean instead of pulling a zero.
      const double w = up_time_[i] < full ? std::max(a, dt / (up_time_[i] + dt)) : a;
      up_[i] += w * (r - up_[i]);
      up_time_[i] = std::min(full, up_time_[i] + dt);
    } else if (v < -opt_.gate_velocity) {
      const double w = down_time_[i] < full ? std::max(a, dt / (down_time_[i] + dt)) : a;
      down_[i] += w * (r - down_[i]);
      down_time_[i] = std::min(full, down_time_[i] + dt);
    } else {
      continue;
    }
    // From the configured value to the identified one as the samples each
    // way accumulate (a step of the fed-forward force would jolt the platform).
    const double c = std::min(up_time_[i], down_time_[i]) / full;
    const double identified = std::clamp(opt_.fraction * 0.5 * (up_[i] - down_[i]), 0.0, opt_.max);
    estimate_[i] = (1.0 - c) * initial_[i] + c * identified;
  }
}

LegVec FrictionCompensation::feedforward(const LegVec& qd_ref) const noexcept {
  LegVec f = LegVec::Zero();
  const LegVec& e = estimator_.estimate();
  for (int i = 0; i < kLegs; ++i)
    if (e[i] > 0.0) f[i] = e[i] * std::tanh(qd_ref[i] / opt_.velocity_scale);
  return f;
}

void FrictionCompensation::identify(const Pose& pose, const LegVec& q_dot, const std::array<double, kLegs>& age_cycles,
                                    bool fresh, const LegVec& qdd_ref, const Vec6& twist_dot_ref, bool learn, bool learn_payload,
                                    double dt) noexcept {
  learn = learn && estimator_.adapts();
  learn_payload = learn_payload && payload_.adapts();
  if (!estimator_.adapts() && !payload_.adapts()) return;
  const LegGeometry legs = inverse_kinematics(geometry_, pose);
  const Vec6 twist = jacobian(legs).partialPivLu().solve(q_dot);
  const bool had = have_prev_twist_;
  const Vec6 prev = prev_twist_;
  prev_twist_ = twist;
  have_prev_twist_ = fresh && twist.allFinite();
  if (!had || !have_prev_twist_ || !(learn || learn_payload) || !(dt > 0.0)) return;
  // The force each leg's measured motion answers: written back[i] cycles
  // before the newest write, by the age of that leg's own sample.
  constexpr int n = kHistory + 2;
  std::array<int, kLegs> back{};
  int deepest = 0;
  for (int i = 0; i < kLegs; ++i) {
    const double a = age_cycles[static_cast<std::size_t>(i)];
    back[static_cast<std::size_t>(i)] = std::clamp(static_cast<int>(std::lround(std::isfinite(a) ? a : 0.0)) + 1, 1, n - 1);
    deepest = std::max(deepest, back[static_cast<std::size_t>(i)]);
  }
  if (written_run_ < deepest + 1) return;
  LegVec force;
  for (int i = 0; i < kLegs; ++i) force[i] = force_hist_[static_cast<std::size_t>((head_ - back[static_cast<std::size_t>(i)] + 1 + n) % n)][i];
  const RigidState state = rigid_state(pose, twist);
  // The payload against the nominal model, less the friction fed forward
  // on the measured motion.
  if (learn_payload) {
    LegVec model;
    Mat64 Y;
    model_->inverse_dynamics_and_platform_regressor(state, twist_dot_ref, model, Y);
    payload_.update(force - model - feedforward(q_dot), Y, qdd_ref, dt);
  }
  // The friction against the identified payload (a constant offset cancels
  // in it anyway), on the measured motion.
  if (learn) {
    LegVec model;
    Mat64 Y;
    model_->inverse_dynamics_and_platform_regressor(state, (twist - prev) / dt, model, Y);
    estimator_.update(force - model - Y * payload_.fed_delta(), q_dot, qdd_ref, dt);
  }
}

void FrictionCompensation::written(const LegVec& force) noexcept {
  head_ = (head_ + 1) % (kHistory + 2);
  force_hist_[static_cast<std::size_t>(head_)] = force;
  written_run_ = std::min(written_run_ + 1, kHistory + 2);
}

}  // namespace stewart::control
