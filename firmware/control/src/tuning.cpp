// The default law's gains from the installation (see tuning.hpp and
// docs/control-tuning.md).
#include "stewart/control/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "stewart/model/dynamics.hpp"
#include "stewart/model/kinematics.hpp"

namespace stewart::control {
namespace {

// The law's corners relative to the crossover, and how K_max is shared.
constexpr double kLambdaPerHeavyCrossover = 0.4;   // the P corner just below the heaviest mode's crossover
constexpr double kMuPerLambda = 1.0 / 8.0;         // the most coupled mode's corner at 1.5 Lambda
constexpr double kSwitchingShare = 0.1;            // of K_max: the switching term's slope
constexpr double kKr0Share = 0.95;                 // K^r(0) / K^r_max
constexpr double kEpsPerKLambda = 0.1;             // Keps / (K_min Lambda)
constexpr double kBiasCornerPerLambda = 0.1;      // the adaptive bias's integral corner / Lambda
constexpr double kDmMaxPerKm = 0.5;                // DM_max / KM: a 50 % mass error is corrected
constexpr double kDgMax = 500.0;                   // [N]
constexpr double kDcMaxPerKmin = 0.05;             // DC_max / K_min
constexpr double kRingEigenvalues[] = {0.0, 1.0, 3.0, 4.0};
// Velocity noise -> force steps: each leg's force changes by sqrt(2) D sigma
// RMS from cycle to cycle, the largest of six by about 2.5 D sigma (measured
// in the sweep: 2.5 at 1 and 2 kHz).
constexpr double kNoiseStepPerDSigma = 2.5;
constexpr double kNoiseStepBudget = 400.0;  // [N] per 1 ms of period (or less)
// The crossover factor a = omega_c tau is searched in this interval.
constexpr double kAMin = 0.02, kAMax = 1.5;
// The ring modes are checked one by one with their Rayleigh masses; the mass
// matrix couples them a little (3-fold symmetry), which the six-leg analysis
// (loop_margins) sees and they do not: they must keep this much more, so that
// the six legs keep what was asked (stewart-margins --check, over the sweep's
// rates, delays and velocity sources).
// (2 degrees: at 2 kHz with no delay the six legs had 25 degrees with none.)
constexpr double kSisoExtraDb = 0.0;
constexpr double kSisoExtraDeg = 2.0;
constexpr int kBisections = 12;

MassProps scaled(const MassProps& m, double payload) {
  MassProps s = m;
  s.platform.mass *= payload;
  s.platform.inertia *= payload;
  return s;
}

// The masses of the ring modes (Laplacian eigenvalue 0, 1, 3, 4): the mass
// matrix's Rayleigh quotient on the mode's Fourier vectors (its extreme
// eigenvalues on the two-dimensional modes 1 and 3), lightest and heaviest
// over the poses and the payload range. The mass matrix couples the ring's
// modes a little (3-fold symmetry, not 6-fold): loop_margins() checks the
// six legs with the whole matrix.
struct ModeMasses {
  std::array<double, 4> lo{}, hi{};
};

struct Context {
  const TuningInputs* in;
  double tau = 0.0;
  ModeMasses mode;
  double m_lo = 0.0, m_hi = 0.0, m_ff = 0.0;  // over every mode
  double v_max = 0.0, a_max = 0.0;
};

// The Fourier vectors of ring mode k (k = 0..3), unit length; one or two.
std::vector<Vec6> fourier_vectors(int k) {
  Vec6 c, s;
  for (int i = 0; i < kLegs; ++i) {
    c[i] = std::cos(2.0 * std::numbers::pi * k * i / kLegs);
    s[i] = std::sin(2.0 * std::numbers::pi * k * i / kLegs);
  }
  std::vector<Vec6> v{c.normalized()};
  if (s.norm() > 1e-9) v.push_back(s.normalized());
  return v;
}

// Lightest and heaviest mass of ring mode k in the mass matrix m.
std::pair<double, double> mode_mass(const Mat6& m, int k) {
  const std::vector<Vec6> v = fourier_vectors(k);
  if (v.size() == 1) {
    const double x = v[0].dot(m * v[0]);
    return {x, x};
  }
  Eigen::Matrix2d p;
  p << v[0].dot(m * v[0]), v[0].dot(m * v[1]), v[1].dot(m * v[0]), v[1].dot(m * v[1]);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(p, Eigen::EigenvaluesOnly);
  return {es.eigenvalues()(0), es.eigenvalues()(1)};
}

// What the derivation does not set: the paper's structure with constant
// coupling and the slow parts of the adaptation.
ProposedGains structure() {
  ProposedGains g;
  g.coupling = CouplingMode::kConstant;
  g.kc = 0.0;
  g.kg = 0.0;             // the adaptive bias learns the load (or preload() sets it)
  g.kr_rate = 2.0e5;      // K^r' = kr s^2: ~20 N s/m per second at s = 1 cm/s
  g.dm_rate = 1.0;
  g.dm0 = 0.8;
  g.dc_rate = 1.0;
  g.dc0 = 0.8;
  g.dg_rate = 100.0;
  g.dg0 = 0.0;
  g.leakage = 0.01;       // 100 s: long runs forget transients
  g.dead_zone = 2.0e-4;   // [m/s], about encoder-velocity noise
  g.coupling_integral_max = 0.05;
  return g;
}

ProposedGains design(double a, const Context& c, double* omega_out = nullptr) {
  ProposedGains g = structure();
  // omega: the crossover of the lightest mode at K_max. The common mode has
  // no coupling gain, so its heaviest end has the lowest crossover, about
  // omega m_lo / m_hi(mode 0); the law's proportional corner (about Lambda)
  // must lie below that for its phase.
  const double omega = a / c.tau;
  g.lambda = kLambdaPerHeavyCrossover * omega * c.m_lo / c.mode.hi[0];
  g.mu = kMuPerLambda * g.lambda;
  g.km = c.m_ff;
  double k_max = 1e300;
  for (int k = 0; k < 4; ++k)
    k_max = std::min(k_max, c.mode.lo[static_cast<std::size_t>(k)] * omega - g.km * (g.lambda + kRingEigenvalues[k] * g.mu));
  k_max = std::max(k_max, 0.1 * c.m_lo * omega);  // KM's own derivative gain leaves little: the margins decide
  g.kr_max = (1.0 - kSwitchingShare) * k_max;
  g.kr0 = kKr0Share * g.kr_max;
  const double k_min = g.kr0;
  g.k_eps = kEpsPerKLambda * k_min * g.lambda;
  // b Lambda / (K_min Lambda + b) = corner  =>  b = corner K_min Lambda / (Lambda - corner).
  const double corner = kBiasCornerPerLambda * g.lambda;
  g.bias_rate = corner * k_min * g.lambda / (g.lambda - corner);
  g.bias_max = 0.9 * c.in->force_limit;
  g.dm_max = kDmMaxPerKm * g.km;
  g.dc_max = kDcMaxPerKmin * k_min;
  g.dg_max = kDgMax;
  g.dm0 = std::min(g.dm0, g.dm_max);
  g.dc0 = std::min(g.dc0, g.dc_max);
  g.dg0 = std::min(g.dg0, g.dg_max);
  g.kn_max = g.dm_max * c.a_max + g.dc_max * c.v_max + g.dg_max;
  g.phi = g.kn_max / (kSwitchingShare * k_max);
  g.force_limit = c.in->force_limit;
  if (omega_out != nullptr) *omega_out = omega;
  return g;
}

bool meets(const ProposedGains& g, const Context& c) {
  const TuningInputs& in = *c.in;
  const LinearLaw lo = linear_law(g, g.kr0), hi = linear_law(g, max_loop_gain(g));
  for (std::size_t k = 0; k < 4; ++k) {
    const double lam = kRingEigenvalues[k];
    for (const double m : {c.mode.lo[k], c.mode.hi[k]}) {
      for (const LinearLaw* law : {&lo, &hi}) {
        if (!mode_has_margins(m, lam, *law, in.timing, in.gain_margin_db + kSisoExtraDb, in.phase_margin_deg + kSisoExtraDeg))
          return false;
      }
    }
  }
  return true;
}

Margins worst_of(const ProposedGains& g, const Context& c) {
  const LinearLaw lo = linear_law(g, g.kr0), hi = linear_law(g, max_loop_gain(g));
  Margins w = Margins::best();
  for (std::size_t k = 0; k < 4; ++k) {
    const double lam = kRingEigenvalues[k];
    for (const double m : {c.mode.lo[k], c.mode.hi[k]}) {
      for (const LinearLaw* law : {&lo, &hi}) {
        w = Margins::worse_of(w, mode_margins(m, lam, *law, c.in->timing));
      }
    }
  }
  return w;
}

}  // namespace

Mat6 leg_mass_matrix(const PlatformDescription& platform, const Pose& pose, double payload) {
  const Dynamics dyn(platform.geometry, scaled(platform.mass, payload));
  Mat6 m;
  Vec6 h;
  LegGeometry legs;
  dyn.mass_matrix_and_bias(rigid_state(pose), m, h, legs);
  const Mat6 j = jacobian(legs);
  const Mat6 jinv = j.inverse();
  const Mat6 mq = jinv.transpose() * m * jinv;
  return 0.5 * (mq + mq.transpose());
}

std::vector<Pose> tuning_poses(const PlatformDescription& platform, const Vec6& pose_min, const Vec6& pose_max) {
  std::vector<Pose> poses{platform.neutral, platform.park};
  const bool box = (pose_max - pose_min).minCoeff() > 0.0;
  if (!box) return poses;
  const Vec6 n = platform.neutral.as_vec();
  for (int axis = 0; axis < 6; ++axis) {
    for (const double bound : {pose_min(axis), pose_max(axis)}) {
      Vec6 x = n;
      x(axis) = n(axis) + 0.5 * (bound - n(axis));
      const Pose p = Pose::from_vec(x);
      const LegVec l = leg_lengths(platform.geometry, p);
      if (l.minCoeff() >= platform.limits.soft_min && l.maxCoeff() <= platform.limits.soft_max) poses.push_back(p);
    }
  }
  return poses;
}

double observer_velocity_noise(const LoopTiming& timing, double position_noise) {
  const double r = std::exp(-2.0 * std::numbers::pi * timing.observer_hz() * timing.period());
  const double alpha = 1.0 - r * r, beta = (1.0 - r) * (1.0 - r);
  return position_noise / timing.period() * std::sqrt(2.0 * beta * beta / (alpha * (4.0 - 2.0 * alpha - beta)));
}

LinearLaw linear_law(const ProposedGains& g, double k) {
  LinearLaw l;
  l.km = g.km;
  l.lambda = g.lambda;
  l.mu = g.mu;
  l.k_eps = g.k_eps;
  l.k = k;
  l.bias_rate = g.bias_rate;
  return l;
}

double max_loop_gain(const ProposedGains& g) {
  return g.kr_max + (g.phi > 0.0 ? g.kn_max / g.phi : 1e12);
}

const TuningResult& proposed_default_tuning() {
  static const TuningResult r = [] {
    TuningInputs in;
    const PlatformDescription p = reference_platform();
    in.force_limit = p.actuator.force_limit();
    return tune_proposed(p, in);
  }();
  return r;
}

TuningResult tune_proposed(const PlatformDescription& platform, const TuningInputs& in) {
  Context c;
  c.in = &in;
  const LoopTiming& t = in.timing;
  c.tau = (std::max(0, t.delay_cycles) + 0.5) * t.period() + std::max(0.0, t.torque_lag);

  // The masses the loop moves, over the poses and the payload range.
  c.mode.lo.fill(1e300);
  c.mode.hi.fill(0.0);
  for (const Pose& pose : tuning_poses(platform, in.pose_min, in.pose_max)) {
    const Mat6 lo = leg_mass_matrix(platform, pose, in.payload_min), hi = leg_mass_matrix(platform, pose, in.payload_max);
    for (int k = 0; k < 4; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      c.mode.lo[uk] = std::min(c.mode.lo[uk], mode_mass(lo, k).first);
      c.mode.hi[uk] = std::max(c.mode.hi[uk], mode_mass(hi, k).second);
    }
  }
  c.m_lo = *std::min_element(c.mode.lo.begin(), c.mode.lo.end());
  c.m_hi = *std::max_element(c.mode.hi.begin(), c.mode.hi.end());
  c.m_ff = leg_mass_matrix(platform, platform.neutral, 1.0).diagonal().mean();

  // The largest leg speed and acceleration the limits allow (at neutral).
  const LegGeometry legs = inverse_kinematics(platform.geometry, platform.neutral);
  const Mat6 jp = pose_jacobian(legs, platform.neutral.angles);
  c.v_max = (jp.cwiseAbs() * in.velocity_limit).maxCoeff();
  c.a_max = (jp.cwiseAbs() * in.acceleration_limit).maxCoeff();

  // The largest crossover factor with the margins (bisection; the margins
  // fall as a grows), and not above the one whose derivative gain turns the
  // velocity noise into more force steps than the budget. Every gain of the
  // design grows with a, so its derivative gain D = K_max + KM Lambda is
  // a D(1).
  double a_max = kAMax;
  if (in.velocity_noise > 0.0) {
    const double budget = kNoiseStepBudget * std::max(1.0, t.period() / 1e-3);
    const double d_noise = budget / (kNoiseStepPerDSigma * in.velocity_noise);
    const ProposedGains unit = design(1.0, c);
    a_max = std::clamp(d_noise / (max_loop_gain(unit) + unit.km * unit.lambda), kAMin, kAMax);
  }
  double lo = kAMin, hi = a_max;
  const bool any = meets(design(lo, c), c);
  if (any && meets(design(hi, c), c)) {
    lo = hi;
  } else if (any) {
    for (int k = 0; k < kBisections; ++k) {
      const double mid = std::sqrt(lo * hi);
      (meets(design(mid, c), c) ? lo : hi) = mid;
    }
  }

  TuningResult r;
  r.gains = design(lo, c, &r.crossover);
  r.crossover_factor = lo;
  r.delay = c.tau;
  r.mass_lo = c.m_lo;
  r.mass_hi = c.m_hi;
  r.mass_ff = c.m_ff;
  r.leg_speed_max = c.v_max;
  r.leg_acceleration_max = c.a_max;
  r.law_min = linear_law(r.gains, r.gains.kr0);
  r.law_max = linear_law(r.gains, max_loop_gain(r.gains));
  r.met = any;
  r.worst = worst_of(r.gains, c);
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "derived for %g Hz, %d cycle(s) of feedback delay, torque lag %g ms, %s velocity: delay tau = %.2f ms, "
                "crossover %.0f rad/s (a = %.3f), leg masses %.0f..%.0f kg over payloads %g..%g, KM = %.0f kg; "
                "K from %.3g to %.3g N s/m; worst ring mode: gain margin %.1f dB (down %.1f dB), phase margin %.1f deg%s",
                t.rate_hz, t.delay_cycles, t.torque_lag * 1e3, t.velocity_estimated ? "estimated" : "measured",
                c.tau * 1e3, r.crossover, lo, c.m_lo, c.m_hi, in.payload_min, in.payload_max, c.m_ff, r.law_min.k,
                r.law_max.k, r.worst.gain_margin_db, r.worst.lower_gain_margin_db, r.worst.phase_margin_deg,
                any ? "" : " (NOT the margins asked for: no gains reach them)");
  r.summary = buf;
  return r;
}

ProposedGains hand_tuned_gains() {
  ProposedGains g;
  g.coupling = CouplingMode::kConstant;
  g.mu = 35.0;
  g.lambda = 50.0;
  g.km = 450.0;
  g.k_eps = 2.0e5;
  g.kr0 = 1.0e5;
  g.kr_max = 1.3e5;
  g.bias_rate = 5.0e5;
  return g;
}

}  // namespace stewart::control
