// Independent-joint PID baseline (the MATLAB SimMechanics Stewart demo's law).
#include "stewart/control/pid.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::control {

double pid_demo_preload(const stewart::MassProps& mass) noexcept {
  return (mass.upper.mass + mass.lower.mass + 1.3 * mass.platform.mass / 6.0) * mass.gravity;
}

namespace {
constexpr GainKey<PidGains> kPidKeys[] = {
    {"Kp", &PidGains::kp},
    {"Ki", &PidGains::ki},
    {"Kd", &PidGains::kd},
    {"F_max", &PidGains::force_max},
    {"preload_force", &PidGains::preload_force},
};
}  // namespace

std::span<const GainKey<PidGains>> pid_gain_keys() noexcept { return kPidKeys; }

std::vector<GainIssue> validate(const PidGains& g) {
  std::vector<GainIssue> issues;
  auto check = [&](double PidGains::*m, bool ok, const char* accepted) {
    if (!std::isfinite(g.*m) || !ok) issues.push_back({key_of(kPidKeys, m), g.*m, accepted});
  };
  check(&PidGains::kp, g.kp >= 0.0, "a finite number >= 0 [N/m]");
  check(&PidGains::ki, g.ki > 0.0, "a finite number > 0 [N/(m s)] (the preload divides by it)");
  check(&PidGains::kd, g.kd >= 0.0, "a finite number >= 0 [N s/m]");
  check(&PidGains::force_max, g.force_max > 0.0, "a finite number > 0 [N]");
  check(&PidGains::preload_force, std::abs(g.preload_force) <= g.force_max,
        "a finite number with |preload_force| <= F_max [N]");
  return issues;
}

PidController::PidController(const PidGains& gains) noexcept : gains_(gains) { reset(); }

void PidController::reset() noexcept {
  integral_.setConstant(gains_.preload_force / gains_.ki);
  view_ = ControllerView{};
  view_.integral = integral_;
}

void PidController::preload(const LegVec& holding_force) noexcept {
  if (!holding_force.allFinite()) return;
  integral_ = holding_force.cwiseMax(-gains_.force_max).cwiseMin(gains_.force_max) / gains_.ki;
  view_.integral = integral_;
}

ControlStatus PidController::compute(const LegMeasurement& m, const LegReference& ref,
                                     const PlatformContext* /*ctx*/, double dt, LegVec& force) noexcept {
  const PidGains& g = gains_;
  const LegVec dq = ref.q - m.q;
  const LegVec dq_dot = ref.qd - m.qd;
  bool saturated = false;
  LegVec tau, integral_new = integral_;
  for (int i = 0; i < kLegs; ++i) {
    const double ff = ref.model_force ? ref.force[i] : 0.0;
    const double raw = ff + g.kp * dq[i] + g.ki * integral_[i] + g.kd * dq_dot[i];
    tau[i] = std::clamp(raw, -g.force_max, g.force_max);
    const bool sat = tau[i] != raw;
    saturated = saturated || sat;
    // Conditional integration: a saturated leg's integral may only unwind.
    const bool winds_up = sat && ((raw > 0.0) == (dq[i] > 0.0));
    if (!winds_up) integral_new[i] += dt * dq[i];
  }
  if (!tau.allFinite() || !integral_new.allFinite()) return ControlStatus::kFaultNonFiniteOutput;

  force = tau;
  view_.position_error = dq;
  view_.integral = integral_;
  if (ref.model_force) {
    view_.feedforward = ref.force;
    view_.feedback = tau - ref.force;
  } else {
    view_.feedforward.setZero();
    view_.feedback = tau;
  }
  view_.dt = dt;
  ++view_.steps;
  integral_ = integral_new;
  return saturated ? ControlStatus::kSaturated : ControlStatus::kOk;
}

}  // namespace stewart::control
