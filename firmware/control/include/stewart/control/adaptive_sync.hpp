// Baseline 2 of the paper: A-S control, the model-based adaptive synchronised
// law of Ren, Mills and Sun (2006), with composite adaptation of the three
// masses θ = [m_platform, m_upper_leg, m_lower_leg]:
//
//   τ = Y θ̂ - K_r r - K_e e*
//
// with r = -s and e* = -c_i(ε_i - ε_{i-1}) in the notation of proposed.hpp,
// here with constant coupling c_i ≡ 1 (the A-S law synchronises the errors)
// (the printed law's sign convention: measured minus reference), so the
// feedback is the proposed law's K_r s + K_e c δ with fixed gains.
//
// NOT decentralised: Y needs the platform state. It is evaluated with the
// model's regressor (Dynamics::mass_regressor, 6x3, gravity included) at the
// measured pose with the desired twist and its derivative (a "desired
// compensation" form: the velocity/acceleration arguments come from the
// reference, which keeps measurement noise out of the feedforward); the error
// correction is all in the cross-coupled feedback.
//
// Composite adaptation (Slotine & Li 1989) with bounded-gain forgetting:
//   θ̂' = P (Yᵀ s - R Y_fᵀ (Y_f θ̂ - τ_f))
//   (P⁻¹)' = -λ P⁻¹ + R Y_fᵀ Y_f,   λ = λ0 (1 - ‖P‖/k0), λ ≥ 0
// The prediction error uses the standard filtered form: both sides of the
// dynamics Y(x, ẋ, ẍ) θ = τ pass through the same first-order low-pass
// W = a/(s + a). τ_f = W[τ] (τ = the force this law applied last cycle). The
// acceleration part of Y is filtered through the velocity: W[ẍ] = a (ẋ - W[ẋ])
// needs no measured acceleration, and with the pose slowly varying against a,
// W[Y_M(x) ẍ] ≈ Y_M(x) W[ẍ]; the velocity and gravity part Y(x, ẋ, 0) is
// filtered directly. So Y_f = Y(x, ẋ, a_f) - Y(x, ẋ, 0) + W[Y(x, ẋ, 0)].
// P stays bounded by the forgetting law (‖P‖ ≤ k0, Frobenius norm, which
// bounds the spectral norm) and θ̂ by projection onto [theta_min, theta_max].
#pragma once

#include <vector>

#include "stewart/control/controller.hpp"
#include "stewart/model/dynamics.hpp"

namespace stewart::control {

struct AsGains {
  double kr = 200000.0;   // Kr: feedback on s [N s/m]
  double ke = 50000.0;    // Ke: feedback on c (ε_i - ε_{i-1}) [N/m]
  double mu = 10.0;       // mu: coupling parameter [1/s] (same errors as the proposed law)
  double lambda = 10.0;   // lambda: Λ [1/s]
  Vec3 theta0{1000.0, 40.0, 80.0};       // theta0: initial mass estimate [kg]
  Vec3 theta_min{0.0, 0.0, 0.0};         // theta_min [kg]
  Vec3 theta_max{5000.0, 500.0, 500.0};  // theta_max [kg]
  Vec3 p0{2000.0, 100.0, 100.0};         // P0: initial diagonal of P [kg s^2/m^2]
  double prediction_weight = 1e-4;       // R: weight of the prediction error [s/kg]
  double lambda0 = 0.5;                  // lambda0: forgetting rate [1/s]
  double k0 = 1e4;                       // k0: bound on ‖P‖ (Frobenius); must exceed ‖P0‖
  double filter_bandwidth = 20.0;        // a of W = a/(s + a) [rad/s]
  double coupling_integral_max = 1e9;    // |∫δ| bound [m s]
  double force_limit = 1e12;             // |τ| bound [N]
};

// The keys of [controller.as], in describe() order (numbers and 3-vectors).
std::span<const GainKey<AsGains>> as_gain_keys() noexcept;

std::vector<GainIssue> validate(const AsGains& g);

class AsController final : public Controller {
 public:
  // dynamics: the model whose geometry and inertia-to-mass ratios define Y
  // (its masses do not matter: Y has a unit mass per body group). Copied.
  AsController(const stewart::Dynamics& dynamics, const AsGains& gains) noexcept;

  void reset() noexcept override;
  // Ignored: the model term carries the load.
  void preload(const LegVec& holding_force) noexcept override;
  const char* name() const noexcept override { return "as"; }
  bool requires_platform_context() const noexcept override { return true; }
  const AsGains& gains() const noexcept { return gains_; }
  const Vec3& theta_hat() const noexcept { return theta_hat_; }

 private:
  ControlStatus compute(const LegMeasurement& m, const LegReference& ref, const PlatformContext* ctx,
                        double dt, LegVec& force) noexcept override;

  stewart::Dynamics dynamics_;
  AsGains gains_;
  Vec3 theta_hat_;
  Mat3 p_inv_;
  LegVec coupling_integral_;
  LegVec last_force_;       // the force applied last cycle [N]
  LegVec force_filtered_;   // τ_f
  Vec6 twist_filtered_;     // W[ẋ]
  stewart::Mat63 y_static_filtered_;  // W[Y(x, ẋ, 0)]
  double filter_time_ = 0.0;  // time since the filters were primed [s]
  bool filters_primed_ = false;
};

}  // namespace stewart::control
