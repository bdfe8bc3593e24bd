// The paper's adaptive synchronised law (see proposed.hpp for the equations
// and the options), its presets and the validation of its gains.
#include "stewart/control/proposed.hpp"

#include "stewart/control/tuning.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::control {
namespace {

// Cyclic neighbours: leg i+1 (leg 7 = leg 1) and leg i-1 (leg 0 = leg 6).
const auto next = [](const LegVec& x) noexcept { return next_leg(x); };
const auto prev = [](const LegVec& x) noexcept { return prev_leg(x); };

// sat(s/φ); φ = 0 is the paper's sign() (with sign(0) = 0).
double switching(double s, double phi) noexcept {
  if (phi > 0.0) return std::clamp(s / phi, -1.0, 1.0);
  return s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0);
}

// The shortest desired leg length for which c_i = q_ref / q^d_i is accepted.
constexpr double kMinDesiredLength = 1e-3;  // [m]

}  // namespace

const char* to_string(CouplingMode m) noexcept {
  switch (m) {
    case CouplingMode::kConstant: return "constant";
    case CouplingMode::kLengthNormalised: return "length_normalised";
  }
  return "unknown";
}

ProposedGains proposed_paper_gains() noexcept {
  ProposedGains g;  // the struct's defaults are Table 1
  g.coupling = CouplingMode::kLengthNormalised;
  return g;
}

ProposedGains proposed_default_gains() noexcept {
  // Derived once (the tuner allocates; a static local is initialised once,
  // thread-safely), then copied.
  return proposed_default_tuning().gains;
}

ProposedGains sun_gains() noexcept {
  ProposedGains g = proposed_paper_gains();
  g.kg = 0.0;
  g.dg0 = 0.0;
  g.kr_rate = 0.0;
  g.dm_rate = 0.0;
  g.dc_rate = 0.0;
  g.dg_rate = 0.0;
  return g;
}

namespace {

using P = ProposedGains;
constexpr GainKey<P> kProposedKeys[] = {
    {"q_ref", &P::q_ref},
    {"mu", &P::mu},
    {"lambda", &P::lambda},
    {"KM", &P::km},
    {"KC", &P::kc},
    {"KG", &P::kg},
    {"Keps", &P::k_eps},
    {"kr", &P::kr_rate},
    {"Kr0", &P::kr0},
    {"Kr_max", &P::kr_max},
    {"dM", &P::dm_rate},
    {"DM0", &P::dm0},
    {"DM_max", &P::dm_max},
    {"dC", &P::dc_rate},
    {"DC0", &P::dc0},
    {"DC_max", &P::dc_max},
    {"dG", &P::dg_rate},
    {"DG0", &P::dg0},
    {"DG_max", &P::dg_max},
    {"kn_max", &P::kn_max},
    {"bias_rate", &P::bias_rate},
    {"bias_max", &P::bias_max},
    {"leakage", &P::leakage},
    {"dead_zone", &P::dead_zone},
    {"phi", &P::phi},
    {"coupling_integral_max", &P::coupling_integral_max},
    {"force_limit", &P::force_limit},
};

}  // namespace

std::span<const GainKey<ProposedGains>> proposed_gain_keys() noexcept { return kProposedKeys; }

std::vector<GainIssue> validate(const ProposedGains& g) {
  std::vector<GainIssue> issues;
  auto check = [&](double P::*m, bool ok, const char* accepted) {
    if (!std::isfinite(g.*m) || !ok) issues.push_back({key_of(kProposedKeys, m), g.*m, accepted});
  };
  auto positive = [&](double P::*m) { check(m, g.*m > 0.0, "a finite number > 0"); };
  auto non_negative = [&](double P::*m) { check(m, g.*m >= 0.0, "a finite number >= 0"); };
  auto bounded = [&](double P::*initial, double P::*max) {
    non_negative(initial);
    check(max, g.*max >= g.*initial, "a finite number >= the initial value");
  };
  if (g.coupling == CouplingMode::kLengthNormalised) positive(&P::q_ref);
  positive(&P::mu);
  positive(&P::lambda);
  non_negative(&P::km);
  non_negative(&P::kc);
  check(&P::kg, std::abs(g.kg) <= g.bias_max, "a finite number with |KG| <= bias_max");
  non_negative(&P::k_eps);
  non_negative(&P::kr_rate);
  positive(&P::kr0);
  check(&P::kr_max, g.kr_max >= g.kr0, "a finite number >= Kr0");
  non_negative(&P::dm_rate);
  bounded(&P::dm0, &P::dm_max);
  non_negative(&P::dc_rate);
  bounded(&P::dc0, &P::dc_max);
  non_negative(&P::dg_rate);
  bounded(&P::dg0, &P::dg_max);
  positive(&P::kn_max);
  non_negative(&P::bias_rate);
  non_negative(&P::bias_max);
  // σ dt < 1 keeps the Euler step of the leakage from overshooting.
  check(&P::leakage, g.leakage >= 0.0 && g.leakage * kMaxDt < 1.0, "a finite number in [0, 100) [1/s]");
  non_negative(&P::dead_zone);
  non_negative(&P::phi);
  positive(&P::coupling_integral_max);
  positive(&P::force_limit);
  return issues;
}

ProposedController::ProposedController(const ProposedGains& gains, const char* name) noexcept
    : gains_(gains), name_(name) {
  reset();
}

void ProposedController::reset() noexcept {
  kr_hat_.setConstant(gains_.kr0);
  dm_hat_.setConstant(gains_.dm0);
  dc_hat_.setConstant(gains_.dc0);
  dg_hat_.setConstant(gains_.dg0);
  bias_hat_.setConstant(gains_.kg);
  sync_integral_.setZero();
  view_ = ControllerView{};
  view_.kr_hat = kr_hat_;
  view_.dm_hat = dm_hat_;
  view_.dc_hat = dc_hat_;
  view_.dg_hat = dg_hat_;
  view_.bias_hat = bias_hat_;
}

void ProposedController::preload(const LegVec& holding_force) noexcept {
  // Only a law that adapts its bias can keep a preload; with bias_rate = 0
  // K̂G is the configured KG, as in the paper.
  if (gains_.bias_rate <= 0.0 || !holding_force.allFinite()) return;
  bias_hat_ = holding_force.cwiseMax(-gains_.bias_max).cwiseMin(gains_.bias_max);
  view_.bias_hat = bias_hat_;
}

ControlStatus ProposedController::compute(const LegMeasurement& m, const LegReference& ref,
                                          const PlatformContext* /*ctx*/, double dt,
                                          LegVec& force) noexcept {
  const ProposedGains& g = gains_;

  // Coupling coefficients and their derivatives.
  LegVec c, c_dot, c_ddot;
  if (g.coupling == CouplingMode::kConstant) {
    c.setOnes();
    c_dot.setZero();
    c_ddot.setZero();
  } else {
    for (int i = 0; i < kLegs; ++i) {
      const double qd = ref.q[i];
      if (!(qd >= kMinDesiredLength)) return ControlStatus::kFaultInvalidReference;
      const double vd = ref.qd[i];
      c[i] = g.q_ref / qd;
      c_dot[i] = -g.q_ref * vd / (qd * qd);
      c_ddot[i] = g.q_ref * (2.0 * vd * vd / (qd * qd * qd) - ref.qdd[i] / (qd * qd));
    }
  }

  const LegVec dq = ref.q - m.q;        // Δq (5)
  const LegVec dq_dot = ref.qd - m.qd;  // Δq̇
  const LegVec x = c.cwiseProduct(dq);                                  // c Δq
  const LegVec x_dot = c_dot.cwiseProduct(dq) + c.cwiseProduct(dq_dot);
  const LegVec eps = x - next(x);              // (9)
  const LegVec eps_dot = x_dot - next(x_dot);
  const LegVec delta = eps - prev(eps);        // ε_i - ε_{i-1}
  const LegVec delta_dot = eps_dot - prev(eps_dot);

  const LegVec coupling_integral = sync_integral_ - prev(sync_integral_);  // ∫δ
  const LegVec e = x + g.mu * coupling_integral;  // (10)
  const LegVec e_dot = x_dot + g.mu * delta;       // (11)
  const LegVec u = c.cwiseProduct(ref.qd) + c_dot.cwiseProduct(dq) + g.mu * delta + g.lambda * e;  // (12)
  const LegVec r = u - c.cwiseProduct(m.qd);       // (13)
  const LegVec u_dot = c_dot.cwiseProduct(ref.qd) + c.cwiseProduct(ref.qdd) + c_ddot.cwiseProduct(dq) +
                       c_dot.cwiseProduct(dq_dot) + g.mu * delta_dot + g.lambda * e_dot;

  const LegVec c_inv = c.cwiseInverse();
  const LegVec w = c_inv.cwiseProduct(u_dot - c_dot.cwiseProduct(m.qd));
  const LegVec v = c_inv.cwiseProduct(u);
  const LegVec s = c_inv.cwiseProduct(r);

  // (18)-(19)
  LegVec ff, fb, tau;
  bool saturated_any = false;
  std::array<bool, kLegs> wound{};  // saturated and s pushing further into it
  std::array<double, kLegs> sat_sign{};  // +1 / -1 at the upper / lower force limit, else 0
  for (int i = 0; i < kLegs; ++i) {
    const double kn = std::min(dm_hat_[i] * std::abs(w[i]) + dc_hat_[i] * std::abs(v[i]) + dg_hat_[i], g.kn_max);
    // The model's force of the reference replaces KM's share of it (w_i =
    // q̈d_i + the feedback part, whatever the coupling) and the constant
    // gravity compensation KG of a law that does not adapt its bias (the
    // presets: the model's gravity is the whole load; an adaptive bias is
    // preloaded with what the model does not carry instead).
    const bool constant_kg = g.bias_rate <= 0.0;
    ff[i] = ref.model_force ? g.km * (w[i] - ref.qdd[i]) + ref.force[i] : g.km * w[i];
    ff[i] += g.kc * v[i] + (ref.model_force && constant_kg ? 0.0 : bias_hat_[i]);
    fb[i] = switching(s[i], g.phi) * kn + kr_hat_[i] * s[i] + c[i] * g.k_eps * delta[i];
    const double raw = ff[i] + fb[i];
    tau[i] = std::clamp(raw, -g.force_limit, g.force_limit);
    if (tau[i] != raw) {
      saturated_any = true;
      wound[static_cast<std::size_t>(i)] = (raw > 0.0) == (s[i] > 0.0);
      sat_sign[static_cast<std::size_t>(i)] = raw > 0.0 ? 1.0 : -1.0;
    }
  }

  // Adaptive laws (22) and the extras, explicit Euler, after the output.
  LegVec kr_new = kr_hat_, dm_new = dm_hat_, dc_new = dc_hat_, dg_new = dg_hat_, bias_new = bias_hat_;
  for (int i = 0; i < kLegs; ++i) {
    const double as = std::abs(s[i]);
    const bool adapt = as >= g.dead_zone && !wound[static_cast<std::size_t>(i)];
    const double on = adapt ? 1.0 : 0.0;
    kr_new[i] += dt * (on * g.kr_rate * s[i] * s[i] - g.leakage * (kr_hat_[i] - g.kr0));
    dm_new[i] += dt * (on * g.dm_rate * as * std::abs(w[i]) - g.leakage * (dm_hat_[i] - g.dm0));
    dc_new[i] += dt * (on * g.dc_rate * as * std::abs(v[i]) - g.leakage * (dc_hat_[i] - g.dc0));
    dg_new[i] += dt * (on * g.dg_rate * as - g.leakage * (dg_hat_[i] - g.dg0));
    bias_new[i] += dt * on * g.bias_rate * s[i];
    // Projection onto the admissible box.
    kr_new[i] = std::clamp(kr_new[i], 0.0, g.kr_max);
    dm_new[i] = std::clamp(dm_new[i], 0.0, g.dm_max);
    dc_new[i] = std::clamp(dc_new[i], 0.0, g.dc_max);
    dg_new[i] = std::clamp(dg_new[i], 0.0, g.dg_max);
    bias_new[i] = std::clamp(bias_new[i], -g.bias_max, g.bias_max);
  }
  // The coupling integral ∫δ_i = ∫ε_i - ∫ε_{i-1} is kept as J_i = ∫ε_i, one
  // per leg, and formed from the neighbour's J. Integrated directly, ∫δ sums
  // to zero around the ring only as long as nothing clamps or freezes it; its
  // sum is a mode no error can move (δ sums to zero), so one clamp under
  // saturation left a permanent common offset μ·Σ∫δ/6 in every e_i, which
  // the law then "corrected" by holding every leg that far off its reference
  // (0.05 m s · μ = 0.5 m at the old bound: end stops). Built from J, the sum
  // is zero by construction whatever the bound does to J. J_i is also frozen
  // (conditional integration) while it would push leg i or leg i+1 further
  // into its force limit: it enters s_i with +Λμ and s_{i+1} with -Λμ.
  LegVec sync_integral_new = sync_integral_;
  for (int i = 0; i < kLegs; ++i) {
    const double push = eps[i];
    const std::size_t a = static_cast<std::size_t>(i);
    const std::size_t b = static_cast<std::size_t>((i + 1) % kLegs);
    if (sat_sign[a] * push > 0.0 || sat_sign[b] * push < 0.0) continue;
    sync_integral_new[i] = std::clamp(sync_integral_[i] + dt * push, -g.coupling_integral_max,
                                      g.coupling_integral_max);
  }

  if (!tau.allFinite() || !kr_new.allFinite() || !dm_new.allFinite() || !dc_new.allFinite() ||
      !dg_new.allFinite() || !bias_new.allFinite() || !sync_integral_new.allFinite() || !s.allFinite() ||
      !w.allFinite()) {
    return ControlStatus::kFaultNonFiniteOutput;
  }

  force = tau;

  // Log what this step used (the gains before their update), then commit.
  view_.position_error = dq;
  view_.coupling_coeff = c;
  view_.sync_error = eps;
  view_.coupling_integral = coupling_integral;
  view_.sync_integral = sync_integral_;
  view_.cross_coupling_error = e;
  view_.command = u;
  view_.generalized_error = r;
  view_.sliding = s;
  view_.ff_acc = w;
  view_.ff_vel = v;
  view_.kr_hat = kr_hat_;
  view_.dm_hat = dm_hat_;
  view_.dc_hat = dc_hat_;
  view_.dg_hat = dg_hat_;
  view_.bias_hat = bias_hat_;
  view_.feedforward = ff;
  view_.feedback = fb;
  view_.dt = dt;
  ++view_.steps;

  kr_hat_ = kr_new;
  dm_hat_ = dm_new;
  dc_hat_ = dc_new;
  dg_hat_ = dg_new;
  bias_hat_ = bias_new;
  sync_integral_ = sync_integral_new;
  return saturated_any ? ControlStatus::kSaturated : ControlStatus::kOk;
}

}  // namespace stewart::control
