// The paper's law: fully adaptive feedforward-feedback synchronised tracking
// control (Zhao, Li, Gao 2008, eqs. (9)-(13), (18)-(19), (22)), as
// docs/control-tuning.md and the paper notes state it, plus the options a firmware
// needs (bounds, dead zone, boundary layer, leakage, an adaptive bias term).
// The Sun et al. 2006 fixed-gain law (the paper's Remark 10 / eq. (16)) is the
// same class with the adaptation rates and gravity terms set to zero.
//
// Decentralised: leg i uses only its own measurement and its two neighbours'
// c_j Δq_j and their rates (cyclic, leg 0 = leg 6). No platform model.
//
// Per leg, with x_i = c_i Δq_i and δ_i = ε_i - ε_{i-1}:
//   ε_i = x_i - x_{i+1}                       e_i = x_i + μ ∫δ_i dt
//   u_i = c_i q̇d_i + ċ_i Δq_i + μ δ_i + Λ e_i   r_i = u_i - c_i q̇_i
//   w_i = (u̇_i - ċ_i q̇_i)/c_i   v_i = u_i/c_i   s_i = r_i/c_i
//   K̂N_i = D̂M_i |w_i| + D̂C_i |v_i| + D̂G_i
//   τ_i = KM w_i + KC v_i + K̂G_i + sat(s_i/φ) K̂N_i + K̂r_i s_i + c_i Kε δ_i
// with K̂G_i ≡ KG in the paper (bias_rate = 0). Adaptive laws (22):
//   K̂r' = kr s²   D̂M' = dM |s||w|   D̂C' = dC |s||v|   D̂G' = dG |s|
// optional extras: K̂G' = bias_rate · s (the integral term, see below),
// leakage -σ(K̂ - K̂(0)) on the four paper gains, dead zone |s| < s_dead,
// projection onto [initial, upper bound] for every adapted gain.
//
// What limits the paper's law, and the knobs for it: the gravity load of a leg
// (kilonewtons) is constant in sign and slowly varying, but the law has only
// the constant KG (300 N) and the switching term D̂G·sign(s), which grows by
// dG·|s| per second (about 0.03 N/s at a 3 mm error). The rest is carried by
// K̂r·s, i.e. by a steady error (load - KG - D̂G)/(K̂r Λ), a few millimetres.
// Knobs, all decentralised and model-free:
//   - bias_rate: a signed adaptive bias K̂G_i with K̂G' = bias_rate · s_i. It is
//     the standard adaptive compensation of an unknown, slowly varying load
//     with a constant regressor (add ½ K̂G~²/bias_rate to the paper's Lyapunov
//     function), and since s = ė + Λe it is an integral action on e:
//     ≈ bias_rate·e + bias_rate·Λ·∫e. This removes the steady error.
//   - bias_init / preload(): start K̂G at the holding force (measured at enable).
//   - dG larger with a boundary layer φ > 0: D̂G·sat(s/φ) then acts as a stiff,
//     bounded correction; without φ it chatters.
//   - KM, KC: the fixed feedforward "mass" and "damping" (Table 1's 1 kg is
//     negligible against a leg's effective mass of a few hundred kg).
//   - Kr0 / kr and Λ: the PD-like stiffness K̂r·Λ and damping K̂r.
//   - force_limit with conditional integration of the bias (anti-windup).
#pragma once

#include <string>
#include <vector>

#include "stewart/control/controller.hpp"

namespace stewart::control {

enum class CouplingMode : unsigned char {
  kConstant,          // c_i ≡ 1: synchronises the errors Δq_i themselves
  kLengthNormalised,  // c_i = q_ref / q^d_i(t): the paper's (6)-(7) literally (scaled)
};
const char* to_string(CouplingMode m) noexcept;

// All legs alike. Key names in comments are the config keys a loader should use.
struct ProposedGains {
  CouplingMode coupling = CouplingMode::kLengthNormalised;  // coupling
  double q_ref = 3.1538;  // q_ref [m] (length_normalised only; nominal leg length at neutral)

  double mu = 10.0;       // mu: coupling parameter [1/s]
  double lambda = 10.0;   // lambda: Λ [1/s]
  double km = 1.0;        // KM: feedforward on w [kg]
  double kc = 1.0;        // KC: feedforward on v [N s/m]
  double kg = 300.0;      // KG: constant gravity compensation [N] (initial K̂G when bias_rate > 0)
  double k_eps = 50000.0; // Keps: synchronisation feedback Kε [N/m]

  // Adaptive gains: rate, initial value, upper bound (projection).
  double kr_rate = 200000.0;  // kr: K̂r' = kr s² [N s^2/m^3]
  double kr0 = 50000.0;       // Kr0: K̂r(0) [N s/m]
  double kr_max = 1e9;        // Kr_max [N s/m]
  double dm_rate = 1.0;       // dM: D̂M' = dM |s||w| [kg s^2/m^2]
  double dm0 = 0.8;           // DM0 [kg]
  double dm_max = 1e9;        // DM_max [kg]
  double dc_rate = 1.0;       // dC: D̂C' = dC |s||v| [N s^2/m^3]
  double dc0 = 0.8;           // DC0 [N s/m]
  double dc_max = 1e9;        // DC_max [N s/m]
  double dg_rate = 1.0;       // dG: D̂G' = dG |s| [N/m]
  double dg0 = 200.0;         // DG0 [N]
  double dg_max = 1e9;        // DG_max [N]
  double kn_max = 1e12;       // kn_max: bound of the switching term's amplitude K̂N [N], so that its
                              // slope inside the boundary layer stays <= kn_max / φ (K̂N grows with |w|, |v|)

  // Extras (0 = off, which is the paper).
  double bias_rate = 0.0;     // bias_rate: K̂G' = bias_rate · s [N/m]; 0 keeps K̂G ≡ KG
  double bias_max = 1e9;      // bias_max: |K̂G| bound [N]
  double leakage = 0.0;       // leakage σ: pulls K̂r, D̂M, D̂C, D̂G back to their initial values [1/s]
  double dead_zone = 0.0;     // dead_zone: no adaptation while |s| < dead_zone [m/s]
  double phi = 0.0;           // phi: boundary layer, sat(s/φ); 0 = sign(s) [m/s]
  double coupling_integral_max = 1e9;  // coupling_integral_max: |∫ε_i| bound [m s] (so |∫δ_i| <= 2x)
  double force_limit = 1e12;  // force_limit: |τ| bound [N]
};

// Table 1 of the paper, length-normalised coupling with q_ref = 3.1538 m
// (c_i ≈ 0.8-0.9 on the paper trajectory, so Table 1's gains keep their
// meaning); bounds far above what the 10 s scenario reaches; sign(s).
ProposedGains proposed_paper_gains() noexcept;
// The firmware default: the paper's structure with constant coupling, a
// boundary layer, a dead zone, bounded gains and an adaptive bias, with its
// loop gains derived (tuning.hpp) for the reference platform at 1 kHz with
// one cycle of feedback delay. stewartd derives its own for the installation
// it is configured for.
ProposedGains proposed_default_gains() noexcept;
// Sun, Ren, Mills, Wang 2006 (the paper's (16), Remark 10): fixed gains
// (K̂r ≡ Kr0, D̂M ≡ DM0, D̂C ≡ DC0), no gravity terms (KG = D̂G = 0).
ProposedGains sun_gains() noexcept;

// The keys of [controller.proposed] (also of the presets' tables), in
// describe() order; `coupling`, a string, is read apart.
std::span<const GainKey<ProposedGains>> proposed_gain_keys() noexcept;

// Every problem with the gains, empty when they are valid.
std::vector<GainIssue> validate(const ProposedGains& g);

class ProposedController final : public Controller {
 public:
  // Gains must pass validate(); the factory checks that.
  explicit ProposedController(const ProposedGains& gains, const char* name = "proposed") noexcept;

  void reset() noexcept override;
  void preload(const LegVec& holding_force) noexcept override;
  const char* name() const noexcept override { return name_; }
  const ProposedGains& gains() const noexcept { return gains_; }

 private:
  ControlStatus compute(const LegMeasurement& m, const LegReference& ref, const PlatformContext* ctx,
                        double dt, LegVec& force) noexcept override;

  ProposedGains gains_;
  const char* name_;
  // Per-leg state.
  LegVec kr_hat_, dm_hat_, dc_hat_, dg_hat_, bias_hat_;
  LegVec sync_integral_;  // J_i = ∫ε_i dt; the coupling integral ∫δ_i is J_i - J_{i-1}
};

}  // namespace stewart::control
