// The default law's gains, derived from the installation: the loop rate, the
// feedback delay, the drive's torque lag, the velocity source, the platform's
// leg-space masses over a payload range, and the reference limits. The
// derivation is docs/control-tuning.md; in short:
//
//   1. The masses the loop moves: the leg-space mass matrix M_q = J^-T M J^-1
//      over a set of poses (neutral, park, and half-way to each face of the
//      pose box that the leg limits allow), with the platform's mass and
//      inertia scaled to payload_min and payload_max. m_lo is its smallest
//      eigenvalue at payload_min (the light end has the least margin), m_hi
//      its largest at payload_max; KM, the feedforward mass, is the mean of
//      its diagonal at payload 1 in the neutral pose.
//   2. A crossover omega_c = a / tau, tau = (d + 1/2) T + torque_lag (the
//      delay a sample sees until the middle of its force's hold); the
//      law's corners follow it: Lambda = omega_c / 5, mu = Lambda / 8, and
//      the total derivative gain of the lightest, most coupled mode
//      KM (Lambda + 4 mu) + K_max = m_lo omega_c gives K_max = K^r_max +
//      (the switching term's slope k^n_max / phi). K^r starts at 3/4 of its
//      bound; the switching term gets 1/5 of K_max, so phi follows from its
//      bound k^n_max = DM_max a_max + DC_max v_max + DG_max (a_max, v_max: the
//      largest leg acceleration and speed the [limits] allow). The
//      synchronisation stiffness is Keps = K_min Lambda / 10, the adaptive
//      bias's rate puts its integral corner at Lambda / 4.
//   3. a is the largest value for which every ring mode (Laplacian
//      eigenvalue 0, 1, 3, 4) with mass m_lo or m_hi and K anywhere in
//      [K^r_0, K_max] keeps the gain margin (both ways) and the phase margin
//      asked for, on the exact sampled-data loop of loop_analysis.hpp
//      (ZOH, delay, torque lag, velocity observer). loop_margins() then checks
//      the six legs with their full mass matrix (tests, stewart-margins).
//
// Off the real-time path (configuration time); allocates. Deterministic:
// the same inputs give the same gains.
#pragma once

#include <array>
#include <string>

#include "stewart/control/loop_analysis.hpp"
#include "stewart/control/proposed.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::control {

struct TuningInputs {
  LoopTiming timing;
  double payload_min = 0.8;        // platform mass and inertia factors the gains must hold for
  double payload_max = 1.6;
  double gain_margin_db = 6.0;     // both ways: the loop gain may grow or fall by this much
  double phase_margin_deg = 35.0;
  // The pose box (stewartd's [limits] defaults); an empty box: neutral and park only.
  Vec6 pose_min = (Vec6() << -0.5, -0.5, 1.6, -0.35, -0.35, -0.5).finished();
  Vec6 pose_max = (Vec6() << 0.5, 0.5, 3.3, 0.35, 0.35, 0.5).finished();
  Vec6 velocity_limit = Vec6::Ones();      // per pose axis [m/s, rad/s]
  Vec6 acceleration_limit = Vec6::Constant(10.0);
  double force_limit = 16964.0;    // |tau| per leg [N]
  // The noise of a velocity sample [m/s RMS] (measured, or the observer's
  // from the positions'): the law's derivative gain D turns it into
  // cycle-to-cycle force steps of about 2.5 D sigma (the largest of six
  // legs, RMS). D is capped so that they stay under
  // 400 N x max(1, period / 1 ms). 0: no cap.
  double velocity_noise = 0.0;
};

// The observer's velocity noise for white position noise sigma_q [m] per
// sample: sigma_q / T sqrt(2 beta^2 / (alpha (4 - 2 alpha - beta))).
double observer_velocity_noise(const LoopTiming& timing, double position_noise);

struct TuningResult {
  ProposedGains gains;
  double crossover_factor = 0.0;   // a
  double crossover = 0.0;          // omega_c [rad/s]
  double delay = 0.0;              // tau [s]
  double mass_lo = 0.0, mass_hi = 0.0, mass_ff = 0.0;  // [kg]
  double leg_speed_max = 0.0, leg_acceleration_max = 0.0;
  LinearLaw law_min, law_max;      // the linear law with K = K^r_0 and K = K_max
  Margins worst;                   // over the ring modes and the two ends of K
  bool met = false;                // the margins asked for were reached
  std::string summary;             // one paragraph: the figures above, for --check-config
};

// proposed_default_gains() is this for the reference platform with the
// default inputs (1 kHz, one cycle of delay, 0.5 ms torque lag, measured
// velocity, payloads 0.8..1.6, 6 dB / 35 deg).
TuningResult tune_proposed(const PlatformDescription& platform, const TuningInputs& in);
// That result (computed once; proposed_default_gains() returns its gains).
const TuningResult& proposed_default_tuning();

// The leg-space mass matrix J^-T M J^-1 at a pose with the platform's mass
// and inertia scaled by payload (the legs' bodies as they are).
Mat6 leg_mass_matrix(const PlatformDescription& platform, const Pose& pose, double payload = 1.0);

// The poses tune_proposed() takes the masses over.
std::vector<Pose> tuning_poses(const PlatformDescription& platform, const Vec6& pose_min, const Vec6& pose_max);

// The firmware default before the gains were derived (git 220017d,
// proposed.cpp): tuned by hand at 1 kHz with no delay, K^r up to 1.3e5 N s/m.
// For comparison only (stewart-margins, the tuning tests): it limit-cycles at
// most installations.
ProposedGains hand_tuned_gains();

// The linear law (loop_analysis.hpp) of a set of gains with a given K.
LinearLaw linear_law(const ProposedGains& g, double k);
// The largest K the law can reach: K^r_max + k^n_max / phi (phi > 0), or
// K^r_max + an effectively unbounded slope (phi = 0: sign()).
double max_loop_gain(const ProposedGains& g);

}  // namespace stewart::control
