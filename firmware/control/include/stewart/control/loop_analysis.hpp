// The sampled-data loop of the default law, linearised, and its stability
// margins: what docs/control-tuning.md derives and tuning.hpp designs for.
//
// The loop, per control period T (the runtime's cycle):
//   - the legs: M q'' = f, with M the leg-space mass matrix J^-T M(x) J^-1 of
//     the platform and its leg bodies at a pose (gravity and friction are
//     constant loads or damping and do not change stability);
//   - the drive: f' = (u - f) / torque_lag, u held over the period (ZOH);
//   - the measurement: q and q' sampled at t_k, used delay_cycles cycles later;
//     q' exact, or estimated from the positions by the alpha-beta observer
//     (stewart/estimation/velocity_observer.hpp: double pole at
//     r = exp(-2 pi f_o T), alpha = 1 - r^2, beta = (1 - r)^2);
//   - the law (proposed.hpp) with constant coupling, inside its boundary layer:
//     with x = -q, x' = -q' (the deviation from the reference), Lap the ring
//     Laplacian (2 on the diagonal, -1 to each neighbour) and xi the coupling
//     integral (on the five ring modes that have one):
//       s   = x' + (mu Lap + Lambda) x + Lambda mu xi
//       w   = (mu Lap + Lambda) x' + Lambda mu Lap x
//       u   = KM w + b + K s + Keps Lap x,     K = K^r + k^n / phi
//       xi' = Lap x (xi in the orthogonal complement of (1,...,1)),
//       b'  = bias_rate s.
// Everything else the law does (adaptation, leakage, dead zone, clamps) is
// slow or bounded and enters as the range of K the analysis covers.
//
// Margins are simultaneous: the loop is broken at the force command of every
// leg at once and a complex factor kappa multiplies all six. The gain margin
// is the largest real kappa > 1 with the closed loop still stable (its
// spectral radius < 1), the phase margin the largest angle theta with kappa =
// exp(-j theta) stable, the lower gain margin the smallest kappa < 1. All
// three come from eigenvalues of the closed loop's state matrix, so they hold
// for every mode of the six-leg ring and every coupling the mass matrix has.
//
// Off the real-time path: allocates (dynamic matrices), for configuration
// time, tools and tests.
#pragma once

#include <complex>

#include "stewart/model/types.hpp"

namespace stewart::control {

// How a measurement reaches the law and the law's force reaches the legs.
struct LoopTiming {
  double rate_hz = 1000.0;
  int delay_cycles = 1;                // a sample is used this many cycles after it was taken
  double torque_lag = 0.5e-3;          // the drive's first-order force lag [s]; 0 = none
  bool velocity_estimated = false;     // the velocity is the observer's estimate from positions
  double observer_bandwidth_hz = 0.0;  // its bandwidth f_o [Hz]; 0 = rate_hz / 4

  double period() const noexcept { return 1.0 / rate_hz; }
  // The default: a quarter of the loop rate. Its lag costs the loop about a
  // third of the crossover it has with measured velocity (docs/control-tuning.md);
  // rate / 8 would cost half, for half the noise.
  double observer_hz() const noexcept { return observer_bandwidth_hz > 0.0 ? observer_bandwidth_hz : rate_hz / 4.0; }
};

// The law's linear part, as above.
struct LinearLaw {
  double km = 0.0;         // KM [kg]
  double lambda = 0.0;     // Lambda [1/s]
  double mu = 0.0;         // mu [1/s]
  double k_eps = 0.0;      // Keps [N/m]
  double k = 0.0;          // K^r + k^n / phi [N s/m]
  double bias_rate = 0.0;  // [N/m]
};

struct Margins {
  bool stable = false;               // at kappa = 1
  double gain_margin_db = 0.0;       // upper; capped at kMaxMarginDb
  double lower_gain_margin_db = 0.0; // how far the loop gain may fall; capped at kMaxMarginDb
  double phase_margin_deg = 0.0;     // capped at 90
  static constexpr double kMaxMarginDb = 40.0;

  // The start of a worst-case search: stable, every margin at its cap.
  static Margins best() noexcept { return {true, kMaxMarginDb, kMaxMarginDb, 90.0}; }
  // Stable only if both are; each margin the smaller of the two.
  static Margins worse_of(const Margins& a, const Margins& b) noexcept {
    return {a.stable && b.stable, a.gain_margin_db < b.gain_margin_db ? a.gain_margin_db : b.gain_margin_db,
            a.lower_gain_margin_db < b.lower_gain_margin_db ? a.lower_gain_margin_db : b.lower_gain_margin_db,
            a.phase_margin_deg < b.phase_margin_deg ? a.phase_margin_deg : b.phase_margin_deg};
  }
};

// The six legs with their leg-space mass matrix (symmetric positive definite).
Margins loop_margins(const Mat6& leg_mass, const LinearLaw& law, const LoopTiming& timing);

// One mode of the ring: the Laplacian eigenvalue (0, 1, 3 or 4 for six legs)
// and the mass the mode moves. Small and fast (the tuner's inner loop).
Margins mode_margins(double mass, double ring_eigenvalue, const LinearLaw& law, const LoopTiming& timing);

// Whether one ring mode keeps the margins asked for: stable with the loop
// gain times 10^(+-gm/20) and its phase shifted by up to pm (a few
// eigenvalue checks instead of the bisections of mode_margins: the tuner's
// inner loop).
bool mode_has_margins(double mass, double ring_eigenvalue, const LinearLaw& law, const LoopTiming& timing,
                      double gain_margin_db, double phase_margin_deg);

// The observer's velocity response at angular frequency omega [rad/s]: its
// estimate over the true velocity of a sinusoid sampled at T (1 at low
// frequency; the phase is its lag).
std::complex<double> observer_velocity_response(double omega, const LoopTiming& timing);

}  // namespace stewart::control
