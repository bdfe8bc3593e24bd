// The hold's gains from the installation (see hold.hpp).
#include "stewart/control/hold.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "stewart/control/tuning.hpp"

namespace stewart::control {

HoldGains derive_hold_gains(const PlatformDescription& platform, const LoopTiming& timing, double payload_min,
                            double payload_max, double gain_margin_db, double phase_margin_deg) {
  HoldGains g;
  const Mat6 nominal = leg_mass_matrix(platform, platform.park, 1.0);
  g.mass = nominal.diagonal().mean();
  const Eigen::SelfAdjointEigenSolver<Mat6> lo(leg_mass_matrix(platform, platform.park, payload_min));
  const Eigen::SelfAdjointEigenSolver<Mat6> hi(leg_mass_matrix(platform, platform.park, payload_max));
  const double m_lo = lo.eigenvalues().minCoeff(), m_hi = hi.eigenvalues().maxCoeff();
  // A PD on each leg is the linear law with KM = 0, mu = 0, Keps = 0:
  // s = x' + Lambda x, u = K s with K = damping, Lambda = stiffness / damping.
  auto law = [&](double hz) {
    const double wn = 2.0 * std::numbers::pi * hz;
    LinearLaw l;
    l.k = 2.0 * kHoldDampingRatio * g.mass * wn;
    l.lambda = g.mass * wn * wn / l.k;
    return l;
  };
  double hz = kHoldBandwidthHz;
  for (int k = 0; k < 40; ++k, hz *= 0.8) {
    const LinearLaw l = law(hz);
    if (mode_has_margins(m_lo, 0.0, l, timing, gain_margin_db, phase_margin_deg) &&
        mode_has_margins(m_hi, 0.0, l, timing, gain_margin_db, phase_margin_deg))
      break;
  }
  const LinearLaw l = law(hz);
  g.bandwidth_hz = hz;
  g.damping = l.k;
  g.stiffness = l.k * l.lambda;
  g.worst = Margins::worse_of(mode_margins(m_lo, 0.0, l, timing), mode_margins(m_hi, 0.0, l, timing));
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "hold while the drives come up: %.2f Hz, damping ratio %.2f on %.0f kg per leg (park, payload 1): "
                "stiffness %.4g N/m, damping %.4g N s/m; modes %.0f..%.0f kg keep %.1f dB / %.1f deg",
                g.bandwidth_hz, kHoldDampingRatio, g.mass, g.stiffness, g.damping, m_lo, m_hi,
                std::min(g.worst.gain_margin_db, g.worst.lower_gain_margin_db), g.worst.phase_margin_deg);
  g.summary = buf;
  return g;
}

}  // namespace stewart::control
