// Closed loop against the simplest plant with the structure the laws assume:
// one mass per leg carrying a constant load (gravity), forces applied one
// cycle late. Not the platform (that comes with the full plant); it checks
// that the laws are stable and that the paper's steady-error structure is
// what paper-notes.md says it is.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "stewart/control/pid.hpp"
#include "stewart/control/proposed.hpp"

namespace stewart::control {
namespace {

constexpr double kMass = 300.0;  // effective leg mass [kg]
constexpr double kDt = 0.001;    // control period [s]

struct RunResult {
  double max_error = 0.0;  // max |Δq| over the window [m]
  double max_sync = 0.0;   // max |ε| over the window [m]
  LegVec final_error = LegVec::Zero();
};

using RefFn = std::function<LegReference(double)>;

// force_limit: what the drive can deliver (the plant clips there); start_at_rest:
// start at the reference position with zero velocity whatever the reference's.
RunResult run(Controller& ctl, const LegVec& load, const RefFn& ref_at, double duration, double window_start,
              double force_limit = 1e12, bool start_at_rest = false, double mass = kMass) {
  const LegReference r0 = ref_at(0.0);
  LegVec q = r0.q, qd = r0.qd;
  if (start_at_rest) qd.setZero();
  LegVec applied = load;  // one-cycle delay; before t = 0 something held the load
  RunResult out;
  for (double t = 0.0; t < duration; t += kDt) {
    const LegReference ref = ref_at(t);
    LegMeasurement m{q, qd};
    const ControlOutput c = ctl.step(m, ref, kDt);
    EXPECT_FALSE(is_fault(c.status));
    if (t >= window_start) {
      out.max_error = std::max(out.max_error, (ref.q - q).cwiseAbs().maxCoeff());
      const ControllerView& v = ctl.view();
      out.max_sync = std::max(out.max_sync, v.sync_error.cwiseAbs().maxCoeff());
    }
    constexpr int kSub = 10;
    for (int k = 0; k < kSub; ++k) {
      const LegVec acc = (applied - load) / mass;
      qd += acc * (kDt / kSub);
      q += qd * (kDt / kSub);
    }
    applied = c.force.cwiseMax(-force_limit).cwiseMin(force_limit);
    out.final_error = ref.q - q;
  }
  return out;
}

LegReference hold(double /*t*/) {
  LegReference r;
  r.q.setConstant(3.5);
  return r;
}

LegReference sines(double t) {
  LegReference r;
  for (int i = 0; i < 6; ++i) {
    const double w = 1.0, a = 0.1;
    r.q[i] = 3.5 + a * std::sin(w * t + i);
    r.qd[i] = a * w * std::cos(w * t + i);
    r.qdd[i] = -a * w * w * std::sin(w * t + i);
  }
  return r;
}

TEST(ClosedLoop, PaperGainsHoldTheLoadWithTheSteadyErrorTheRemarkPredicts) {
  ProposedGains g = proposed_paper_gains();
  ProposedController ctl(g);
  const LegVec load = LegVec::Constant(2000.0);
  const RunResult r = run(ctl, load, hold, 10.0, 5.0);
  ASSERT_LT(r.max_error, 0.05);
  // τ = KG + KC v + D̂C|v| + D̂G + K̂r s at rest with s = v = Λ Δq (c constant at rest).
  const ControllerView& v = ctl.view();
  for (int i = 0; i < 6; ++i) {
    const double predicted = (2000.0 - g.kg - v.dg_hat[i]) / ((v.kr_hat[i] + g.kc + v.dc_hat[i]) * g.lambda);
    EXPECT_NEAR(r.final_error[i], predicted, 0.02 * predicted) << "leg " << i;
    EXPECT_GT(r.final_error[i], 2e-3);  // millimetres, as the remark says
  }
}

TEST(ClosedLoop, AdaptiveBiasRemovesTheSteadyError) {
  ProposedGains g = proposed_paper_gains();
  g.bias_rate = 2.0e5;  // the knob: integral action through the adaptive bias
  ProposedController ctl(g);
  const LegVec load = LegVec::Constant(2000.0);
  const RunResult r = run(ctl, load, hold, 10.0, 8.0);
  EXPECT_LT(r.max_error, 1e-4);
  // The bias (which starts at KG) learned the load, up to what the chattering
  // sign term D̂G·sign(s) carries on average.
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(ctl.view().bias_hat[i], 2000.0, ctl.view().dg_hat[i]);
    EXPECT_GT(ctl.view().bias_hat[i], g.kg + 1000.0);
  }
}

TEST(ClosedLoop, DefaultGainsTrackSinesWithUnequalLoads) {
  ProposedController ctl(proposed_default_gains());
  LegVec load;
  load << 1500, 2500, 3000, 3500, 2000, 4000;
  const RunResult r = run(ctl, load, sines, 15.0, 5.0);
  EXPECT_LT(r.max_error, 1e-3);
  EXPECT_LT(r.max_sync, 5e-4);
}

// Legs at rest while the reference already moves at up to 1.5 m/s, each leg
// in another phase, with the drive's force limit and a heavy leg (1000 kg,
// so that the limit leaves ~15 m/s^2 against the reference's 4.5): the first
// second saturates every leg and the sync errors are large. The coupling integral ∫δ then
// wound up: it kept integrating while the legs could not follow, and once its
// bound clamped it, Σ∫δ was no longer zero, a mode nothing brings back (δ
// sums to zero), so every e_i kept a common offset μ Σ∫δ / 6 that the law held
// as a position error, saturated on, and never recovered from (the default
// gains then banged between ±force_limit with errors of 0.1 - 1 m).
LegReference fast_sines(double t) {
  LegReference r;
  for (int i = 0; i < 6; ++i) {
    const double w = 3.0, a = 0.5;
    r.q[i] = 3.5 + a * std::sin(w * t + i);
    r.qd[i] = a * w * std::cos(w * t + i);
    r.qdd[i] = -a * w * w * std::sin(w * t + i);
  }
  return r;
}

TEST(ClosedLoop, DefaultGainsRecoverFromASaturatedStart) {
  const ProposedGains g = proposed_default_gains();
  ProposedController ctl(g);
  LegVec load;
  load << 1500, 2500, 3000, 3500, 2000, 4000;
  const RunResult r = run(ctl, load, fast_sines, 10.0, 3.0, g.force_limit, /*start_at_rest=*/true, 1000.0);
  EXPECT_LT(r.max_error, 1e-3);
  EXPECT_LT(r.max_sync, 1e-3);
  // The ring sum of the coupling integral stays zero through the saturation.
  EXPECT_NEAR(ctl.view().coupling_integral.sum(), 0.0, 1e-12);
}

TEST(ClosedLoop, CouplingIntegralDoesNotWindUpAtTheForceLimit) {
  // Every leg held 10 cm away from its reference by a load the drive cannot
  // overcome, in a different direction for each leg so that ε is large: the
  // law saturates throughout. The coupling integral must not move in the
  // direction that pushes a saturated leg further into its limit.
  ProposedGains g = proposed_default_gains();
  g.force_limit = 1000.0;
  ProposedController ctl(g);
  LegReference ref;
  ref.q.setConstant(3.5);
  LegMeasurement m;
  m.q << 3.4, 3.6, 3.45, 3.55, 3.4, 3.6;
  ControlOutput out;
  for (int k = 0; k < 2000; ++k) out = ctl.step(m, ref, 0.001);
  ASSERT_EQ(out.status, ControlStatus::kSaturated);
  const ControllerView& v = ctl.view();
  for (int i = 0; i < 6; ++i) {
    // Saturated toward the sign of Δq; the integral's contribution Λμ∫δ to s
    // must not have that sign.
    const double dq = ref.q[i] - m.q[i];
    EXPECT_EQ(std::abs(out.force[i]), g.force_limit) << "leg " << i;
    EXPECT_LE(v.coupling_integral[i] * dq, 0.0) << "leg " << i;
  }
  EXPECT_NEAR(v.coupling_integral.sum(), 0.0, 1e-12);
}

TEST(ClosedLoop, PaperGainsTrackSines) {
  for (CouplingMode mode : {CouplingMode::kConstant, CouplingMode::kLengthNormalised}) {
    ProposedGains g = proposed_paper_gains();
    g.coupling = mode;
    ProposedController ctl(g);
    LegVec load = LegVec::Constant(2000.0);
    const RunResult r = run(ctl, load, sines, 10.0, 2.0);
    EXPECT_LT(r.max_error, 0.02) << to_string(mode);
  }
}

TEST(ClosedLoop, SunLawIsStableButCarriesTheLoadOnTheError) {
  ProposedController ctl(sun_gains(), "sun");
  const RunResult r = run(ctl, LegVec::Constant(2000.0), hold, 5.0, 3.0);
  // With no gravity terms the whole load sits on K_r Λ Δq (+ the fixed D terms).
  const double predicted = 2000.0 / ((sun_gains().kr0 + sun_gains().kc + sun_gains().dc0) * sun_gains().lambda);
  EXPECT_NEAR(r.final_error[0], predicted, 0.02 * predicted);
}

TEST(ClosedLoop, PidHoldsWithPreload) {
  PidController ctl(PidGains{});
  const RunResult r = run(ctl, LegVec::Constant(PidGains{}.preload_force), hold, 3.0, 0.0);
  EXPECT_LT(r.max_error, 1e-6);  // preload exactly equals the load: nothing to correct
  // A 1 kN preload mismatch: Kp Δq + Ki ∫Δq = 1 kN, so Δq decays from 1 kN/Kp
  // with the (slow, 200 s) time constant Kp/Ki of the demo's gains.
  const PidGains g;
  PidController ctl2(g);
  const double mismatch = g.preload_force - 3000.0;
  const RunResult r2 = run(ctl2, LegVec::Constant(3000.0), hold, 10.0, 9.0);
  const double predicted = -mismatch / g.kp * std::exp(-g.ki / g.kp * 10.0);
  EXPECT_NEAR(r2.final_error[0], predicted, 0.03 * std::abs(predicted));
}

}  // namespace
}  // namespace stewart::control
