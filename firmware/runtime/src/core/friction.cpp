// Online Coulomb friction identification (see friction.hpp).
#include "stewart/runtime/friction.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::runtime {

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
    estimate_[i] = (1.0 - c) * opt_.initial + c * identified;
  }
}

}  // namespace stewart::runtime
