// Baseline 1 of the paper: independent-joint PID, as in the MATLAB SimMechanics
// Stewart demo the paper took its gains from:
//   τ_i = sat(Kp Δq_i + Ki ∫Δq_i dt + Kd Δq̇_i, ±F_max)
// The integrator starts preloaded with the static load so that the force at
// t = 0 holds the platform. Anti-windup by conditional integration: the
// integral does not move further in the direction that drives a saturated leg
// deeper into saturation.
#pragma once

#include <vector>

#include "stewart/control/controller.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::control {

struct PidGains {
  double kp = 2.0e6;   // Kp [N/m]
  double ki = 1.0e4;   // Ki [N/(m s)]
  double kd = 4.5e4;   // Kd [N s/m]; the demo's value (Table 1 prints 4500, a lost digit)
  double force_max = 3.0e5;  // F_max [N]
  // Initial integrator state is preload_force / Ki on every leg [N]. Default:
  // the demo's (m_upper + m_lower + 1.3 m_platform / 6) g for the reference
  // platform, see pid_demo_preload().
  double preload_force = 3998.4;
};

// The demo's static-load estimate per leg [N]: (m_upper + m_lower + 1.3 m_platform/6) g.
double pid_demo_preload(const stewart::MassProps& mass) noexcept;

// The keys of [controller.pid], in describe() order.
std::span<const GainKey<PidGains>> pid_gain_keys() noexcept;

std::vector<GainIssue> validate(const PidGains& g);

class PidController final : public Controller {
 public:
  explicit PidController(const PidGains& gains) noexcept;

  void reset() noexcept override;
  // Sets the integrator so that, at zero error, the output is holding_force.
  void preload(const LegVec& holding_force) noexcept override;
  const char* name() const noexcept override { return "pid"; }
  const PidGains& gains() const noexcept { return gains_; }

 private:
  ControlStatus compute(const LegMeasurement& m, const LegReference& ref, const PlatformContext* ctx,
                        double dt, LegVec& force) noexcept override;

  PidGains gains_;
  LegVec integral_;  // ∫Δq dt [m s]
};

}  // namespace stewart::control
