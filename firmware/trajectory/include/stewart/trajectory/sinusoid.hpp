// The MATLAB SimMechanics Stewart-platform demo's reference (its setup script):
//
//   X = 0.5 s sin wt,  Y = 0.25 s sin(wt + pi/2),  Z = 3 + 0.25 s sin wt,
//   alpha = -0.3 s sin wt,  beta = gamma = 0.3 s sin wt,   w = 3 rad/s,
//
// with s = amplitude_scale (1 = the demo). Derivatives are exact. On the
// reference platform the demo (s = 1) reaches leg lengths 3.23 ... 4.68 m, past
// the default soft limit 4.60 m: use a smaller scale (check with check_reach)
// or wider limits. The formula holds for every t, including t < 0 and
// t > duration(); at t = 0 the motion is already under way (X and Z move).
#pragma once

#include "stewart/trajectory/trajectory.hpp"

namespace stewart::trajectory {

struct SinusoidOptions {
  double amplitude_scale = 1.0;  // multiplies every amplitude; Z's 3 m offset is kept
  double omega = 3.0;            // [rad/s]
  double duration = 10.0;        // [s]
};

class DemoSinusoid final : public Trajectory {
 public:
  explicit DemoSinusoid(const SinusoidOptions& opt = {}) noexcept : opt_(opt) {}

  PoseSample sample(double t) const noexcept override;
  double duration() const noexcept override { return opt_.duration; }
  const SinusoidOptions& options() const noexcept { return opt_; }

 private:
  SinusoidOptions opt_;
};

}  // namespace stewart::trajectory
