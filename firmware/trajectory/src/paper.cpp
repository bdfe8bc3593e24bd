// The paper's Section 4 trajectory as a sum of ramps: each coordinate is
// value0 + slope0 t + sum_k dv_k ramp(t - t_k). Blending replaces ramp() by a
// smoothed ramp whose second derivative is a unit-area bump over the window;
// the bump is symmetric, so outside the window the smoothed ramp equals the
// exact one and the position is untouched there.
#include "stewart/trajectory/paper.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::trajectory {

const char* to_string(CornerBlend b) noexcept {
  switch (b) {
    case CornerBlend::kNone: return "none";
    case CornerBlend::kC1: return "c1";
    case CornerBlend::kC2: return "c2";
  }
  return "?";
}

const std::array<PaperTrajectory::Channel, 6>& PaperTrajectory::channels() noexcept {
  // Derived from the formulas in paper.hpp: value at t = 0, slope before the
  // first corner, then each corner's slope change.
  static const std::array<Channel, 6> kChannels{{
      {0.1, 0.0, 4, {{{1.0, 0.2}, {2.0, -0.2}, {3.0, -0.2}, {4.0, 0.2}}}},   // X
      {0.1, 0.0, 4, {{{2.0, 0.2}, {3.0, -0.2}, {4.0, -0.2}, {5.0, 0.2}}}},   // Y
      {2.5, 0.5, 1, {{{1.0, -0.5}, {}, {}, {}}}},                            // Z
      {0.0, 0.0, 2, {{{1.0, 0.025}, {5.0, -0.025}, {}, {}}}},                // alpha
      {0.0, 0.0, 0, {}},                                                     // beta
      {0.0, 0.0, 0, {}},                                                     // gamma
  }};
  return kChannels;
}

PaperTrajectory::PaperTrajectory(const PaperTrajectoryOptions& opt) noexcept
    : blend_(opt.blend),
      window_(std::isfinite(opt.window) ? std::clamp(opt.window, 0.0, 1.0) : 0.0),
      duration_(opt.duration) {
  if (window_ <= 0.0) {
    blend_ = CornerBlend::kNone;
    window_ = 0.0;
  }
}

namespace {

struct Ramp {
  double r;    // value
  double dr;   // first derivative
  double ddr;  // second derivative
};

// tau: time since the corner.
Ramp ramp(double tau, CornerBlend blend, double w) noexcept {
  if (blend == CornerBlend::kNone) {
    // Right-continuous: at the corner itself the new segment's slope applies.
    return tau >= 0.0 ? Ramp{tau, 1.0, 0.0} : Ramp{0.0, 0.0, 0.0};
  }
  const double half = 0.5 * w;
  if (tau <= -half) return {0.0, 0.0, 0.0};
  if (tau >= half) return {tau, 1.0, 0.0};
  const double s = (tau + half) / w;  // 0..1 across the window
  if (blend == CornerBlend::kC1) {
    return {0.5 * w * s * s, s, 1.0 / w};
  }
  // kC2: dr = smoothstep(s) = 3s^2 - 2s^3, r = w (s^3 - s^4 / 2).
  const double s2 = s * s;
  return {w * (s2 * s - 0.5 * s2 * s2), s2 * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / w};
}

}  // namespace

PoseSample PaperTrajectory::sample(double t) const noexcept {
  PoseSample out;
  const bool before = t < 0.0;
  const double te = before ? 0.0 : t;
  Vec6 x;
  const auto& ch = channels();
  for (std::size_t c = 0; c < ch.size(); ++c) {
    const Channel& k = ch[c];
    double v = k.value0 + k.slope0 * te;
    double dv = k.slope0;
    double ddv = 0.0;
    for (int j = 0; j < k.corners; ++j) {
      const Corner& cr = k.corner[static_cast<std::size_t>(j)];
      const Ramp r = ramp(te - cr.time, blend_, window_);
      v += cr.slope_change * r.r;
      dv += cr.slope_change * r.dr;
      ddv += cr.slope_change * r.ddr;
    }
    const auto i = static_cast<Eigen::Index>(c);
    x[i] = v;
    out.rate[i] = before ? 0.0 : dv;
    out.acc[i] = before ? 0.0 : ddv;
  }
  out.pose = Pose::from_vec(x);
  return out;
}

}  // namespace stewart::trajectory
