// The MATLAB demo's sinusoidal reference with exact derivatives.
#include "stewart/trajectory/sinusoid.hpp"

#include <cmath>

namespace stewart::trajectory {

PoseSample DemoSinusoid::sample(double t) const noexcept {
  const double s = opt_.amplitude_scale;
  const double w = opt_.omega;
  const double sn = std::sin(w * t);
  const double cs = std::cos(w * t);
  // Y's phase pi/2 turns its sine into a cosine: sin(wt + pi/2) = cos(wt).
  Vec6 amp_sin;  // coefficients of sin(wt)
  Vec6 amp_cos;  // coefficients of cos(wt)
  amp_sin << 0.5, 0.0, 0.25, -0.3, 0.3, 0.3;
  amp_cos << 0.0, 0.25, 0.0, 0.0, 0.0, 0.0;
  amp_sin *= s;
  amp_cos *= s;
  Vec6 offset = Vec6::Zero();
  offset[2] = 3.0;

  PoseSample out;
  out.pose = Pose::from_vec(offset + amp_sin * sn + amp_cos * cs);
  out.rate = w * (amp_sin * cs - amp_cos * sn);
  out.acc = -w * w * (amp_sin * sn + amp_cos * cs);
  return out;
}

}  // namespace stewart::trajectory
