// Model-based A-S baseline (Ren, Mills, Sun 2006) with composite adaptation of
// the three masses; see adaptive_sync.hpp for the equations and the filtered
// prediction error.
#include "stewart/control/adaptive_sync.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::control {
namespace {

// Cyclic neighbours: leg i+1 (leg 7 = leg 1) and leg i-1 (leg 0 = leg 6).
const auto next = [](const LegVec& x) noexcept { return next_leg(x); };
const auto prev = [](const LegVec& x) noexcept { return prev_leg(x); };

// The filters need about three time constants before τ_f and Y_f describe the
// same motion; the prediction error is not used before that.
constexpr double kFilterSettleTimeConstants = 3.0;

}  // namespace

namespace {
using A = AsGains;
constexpr GainKey<A> kAsKeys[] = {
    {"Kr", &A::kr},
    {"Ke", &A::ke},
    {"mu", &A::mu},
    {"lambda", &A::lambda},
    {"theta0", nullptr, &A::theta0},
    {"theta_min", nullptr, &A::theta_min},
    {"theta_max", nullptr, &A::theta_max},
    {"P0", nullptr, &A::p0},
    {"prediction_weight", &A::prediction_weight},
    {"lambda0", &A::lambda0},
    {"k0", &A::k0},
    {"filter_bandwidth", &A::filter_bandwidth},
    {"coupling_integral_max", &A::coupling_integral_max},
    {"force_limit", &A::force_limit},
};
}  // namespace

std::span<const GainKey<AsGains>> as_gain_keys() noexcept { return kAsKeys; }

std::vector<GainIssue> validate(const AsGains& g) {
  std::vector<GainIssue> issues;
  auto check = [&](double A::*m, bool ok, const char* accepted) {
    if (!std::isfinite(g.*m) || !ok) issues.push_back({key_of(kAsKeys, m), g.*m, accepted});
  };
  auto check_entry = [&](Vec3 A::*m, int k, bool ok, const char* accepted) {
    const double v = (g.*m)[k];
    if (!std::isfinite(v) || !ok)
      issues.push_back({std::string(key_of(kAsKeys, m)) + "[" + std::to_string(k) + "]", v, accepted});
  };
  check(&A::kr, g.kr >= 0.0, "a finite number >= 0 [N s/m]");
  check(&A::ke, g.ke >= 0.0, "a finite number >= 0 [N/m]");
  check(&A::mu, g.mu > 0.0, "a finite number > 0 [1/s]");
  check(&A::lambda, g.lambda > 0.0, "a finite number > 0 [1/s]");
  for (int k = 0; k < 3; ++k) {
    check_entry(&A::theta_min, k, g.theta_min[k] >= 0.0, "a finite mass >= 0 [kg]");
    check_entry(&A::theta_max, k, g.theta_max[k] >= g.theta_min[k], "a finite mass >= theta_min");
    check_entry(&A::theta0, k, g.theta0[k] >= g.theta_min[k] && g.theta0[k] <= g.theta_max[k],
                "a finite mass in [theta_min, theta_max] [kg]");
    check_entry(&A::p0, k, g.p0[k] > 0.0, "a finite number > 0 [kg s^2/m^2]");
  }
  check(&A::prediction_weight, g.prediction_weight >= 0.0, "a finite number >= 0 [s/kg]");
  check(&A::lambda0, g.lambda0 >= 0.0 && g.lambda0 * kMaxDt < 1.0, "a finite number in [0, 100) [1/s]");
  check(&A::k0, g.k0 > g.p0.norm(), "a finite number > |P0| (Frobenius norm of diag(P0))");
  check(&A::filter_bandwidth, g.filter_bandwidth > 0.0 && g.filter_bandwidth * kMaxDt < 1.0,
        "a finite number in (0, 100) [rad/s]");
  check(&A::coupling_integral_max, g.coupling_integral_max > 0.0, "a finite number > 0 [m s]");
  check(&A::force_limit, g.force_limit > 0.0, "a finite number > 0 [N]");
  return issues;
}

AsController::AsController(const stewart::Dynamics& dynamics, const AsGains& gains) noexcept
    : dynamics_(dynamics), gains_(gains) {
  reset();
}

void AsController::reset() noexcept {
  theta_hat_ = gains_.theta0;
  p_inv_ = gains_.p0.cwiseInverse().asDiagonal();
  coupling_integral_.setZero();
  last_force_.setZero();
  force_filtered_.setZero();
  twist_filtered_.setZero();
  y_static_filtered_.setZero();
  filter_time_ = 0.0;
  filters_primed_ = false;
  view_ = ControllerView{};
  view_.theta_hat = theta_hat_;
  view_.p_diag = gains_.p0;
}

void AsController::preload(const LegVec& /*holding_force*/) noexcept {}

ControlStatus AsController::compute(const LegMeasurement& m, const LegReference& ref, const PlatformContext* ctx,
                                    double dt, LegVec& force) noexcept {
  const AsGains& g = gains_;
  if (ctx == nullptr) return ControlStatus::kFaultMissingContext;

  // Cross-coupled errors, c ≡ 1.
  const LegVec dq = ref.q - m.q;
  const LegVec dq_dot = ref.qd - m.qd;
  const LegVec eps = dq - next(dq);
  const LegVec delta = eps - prev(eps);
  const LegVec e = dq + g.mu * coupling_integral_;
  const LegVec e_dot = dq_dot + g.mu * delta;
  const LegVec s = e_dot + g.lambda * e;  // = -r of the printed law

  // Feedforward: Y at the measured pose with the desired twist and its derivative.
  stewart::RigidState desired;
  desired.p = ctx->position;
  desired.R = ctx->rotation;
  desired.twist = ctx->twist_ref;
  const stewart::Mat63 y = dynamics_.mass_regressor(desired, ctx->twist_dot_ref);
  const LegVec ff = y * theta_hat_;
  const LegVec fb = g.kr * s + g.ke * delta;
  const LegVec raw = ff + fb;
  const LegVec tau = raw.cwiseMax(-g.force_limit).cwiseMin(g.force_limit);
  const bool saturated = tau != raw;

  // Filtered prediction error (see the header).
  stewart::RigidState measured;
  measured.p = ctx->position;
  measured.R = ctx->rotation;
  measured.twist = ctx->twist;
  const stewart::Mat63 y_static = dynamics_.mass_regressor(measured, Vec6::Zero());
  Vec6 twist_f = twist_filtered_;
  stewart::Mat63 y_static_f = y_static_filtered_;
  LegVec force_f = force_filtered_;
  if (!filters_primed_) {
    twist_f = ctx->twist;
    y_static_f = y_static;
    force_f = tau;
  }
  const double a = g.filter_bandwidth;
  const Vec6 acc_f = a * (ctx->twist - twist_f);  // W[ẍ] without measuring ẍ
  const stewart::Mat63 y_f = dynamics_.mass_regressor(measured, acc_f) - y_static + y_static_f;
  const LegVec prediction = y_f * theta_hat_ - force_f;
  const bool use_prediction = filters_primed_ && filter_time_ >= kFilterSettleTimeConstants / a;
  const double weight = use_prediction ? g.prediction_weight : 0.0;

  // Adaptation, explicit Euler. P from P⁻¹; forgetting stops as ‖P‖ nears k0.
  const Mat3 p = p_inv_.inverse();
  const double lambda = std::max(0.0, g.lambda0 * (1.0 - p.norm() / g.k0));
  const Vec3 theta_dot = p * (y.transpose() * s - weight * (y_f.transpose() * prediction));
  const Vec3 theta_new = (theta_hat_ + dt * theta_dot).cwiseMax(g.theta_min).cwiseMin(g.theta_max);
  Mat3 p_inv_new = p_inv_ + dt * (-lambda * p_inv_ + weight * (y_f.transpose() * y_f));
  p_inv_new = 0.5 * (p_inv_new + p_inv_new.transpose());
  const LegVec integral_new =
      (coupling_integral_ + dt * delta).cwiseMax(-g.coupling_integral_max).cwiseMin(g.coupling_integral_max);

  if (!tau.allFinite() || !theta_new.allFinite() || !p_inv_new.allFinite() || !integral_new.allFinite() ||
      !p.allFinite() || !prediction.allFinite()) {
    return ControlStatus::kFaultNonFiniteOutput;
  }
  force = tau;

  view_.position_error = dq;
  view_.coupling_coeff.setOnes();
  view_.sync_error = eps;
  view_.coupling_integral = coupling_integral_;
  view_.cross_coupling_error = e;
  view_.sliding = s;
  view_.generalized_error = s;
  view_.feedforward = ff;
  view_.feedback = fb;
  view_.theta_hat = theta_hat_;
  view_.p_diag = p.diagonal();
  view_.prediction_error = use_prediction ? prediction.norm() : 0.0;
  view_.dt = dt;
  ++view_.steps;

  // The filters advance with the force that acted on the plant up to now.
  twist_filtered_ = twist_f + dt * a * (ctx->twist - twist_f);
  y_static_filtered_ = y_static_f + dt * a * (y_static - y_static_f);
  force_filtered_ = force_f + dt * a * ((filters_primed_ ? last_force_ : tau) - force_f);
  filters_primed_ = true;
  filter_time_ += dt;
  last_force_ = tau;
  theta_hat_ = theta_new;
  p_inv_ = p_inv_new;
  coupling_integral_ = integral_new;
  return saturated ? ControlStatus::kSaturated : ControlStatus::kOk;
}

}  // namespace stewart::control
