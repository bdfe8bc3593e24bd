// The hold while the drives come up: between the enable request and the last
// drive reporting "operation enabled", each drive that is enabled already
// holds its leg where the brakes held it -- the static leg force of the
// measured pose plus a stiff, damped hold on the leg length at the engage.
// A drive in cyclic synchronous torque takes its target torque the cycle it
// reaches "operation enabled": with none written it let its leg go while a
// slower drive still released its brake (1.5 s: the others fell and twisted
// the platform at 5 m/s); with the static forces alone it drifted 20 mm/s.
//
// The gains follow from the installation (derive_hold_gains): a second-order
// hold of the leg-space mass at the park pose (where the engage starts),
// at kHoldBandwidthHz and kHoldDampingRatio, slowed until the sampled loop
// (loop_analysis.hpp: the delay, the torque lag, the velocity observer) keeps
// the margins the law is tuned for at the lightest and the heaviest mode.
// Allocation-free after construction; force() is the cyclic path.
#pragma once

#include <string>

#include "stewart/control/loop_analysis.hpp"
#include "stewart/model/dynamics.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::control {

struct HoldGains {
  double stiffness = 0.0;  // [N/m] per leg
  double damping = 0.0;    // [N s/m] per leg
  double mass = 0.0;       // [kg] the leg-space mass designed for (mean diagonal at park, payload 1)
  double bandwidth_hz = 0.0;
  Margins worst;           // over the lightest and heaviest mode, payload_min .. payload_max
  std::string summary;     // for --check-config
};

inline constexpr double kHoldBandwidthHz = 2.0;
inline constexpr double kHoldDampingRatio = 0.7;

HoldGains derive_hold_gains(const PlatformDescription& platform, const LoopTiming& timing, double payload_min = 0.8,
                            double payload_max = 1.6, double gain_margin_db = 6.0, double phase_margin_deg = 35.0);

class LegHold {
 public:
  LegHold(const Dynamics& model, const HoldGains& gains) noexcept : model_(&model), gains_(gains) {}
  // The lengths to hold (the legs' at the engage).
  void hold_at(const LegVec& q) noexcept { q_hold_ = q; }
  // The static forces of the measured pose plus the hold on the lengths.
  LegVec force(const Pose& measured, const LegVec& q, const LegVec& q_dot) const noexcept {
    return model_->static_forces(measured) + gains_.stiffness * (q_hold_ - q) - gains_.damping * q_dot;
  }
  const HoldGains& gains() const noexcept { return gains_; }

 private:
  const Dynamics* model_;
  HoldGains gains_;
  LegVec q_hold_ = LegVec::Zero();
};

}  // namespace stewart::control
