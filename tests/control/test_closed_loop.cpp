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

RunResult run(Controller& ctl, const LegVec& load, const RefFn& ref_at, double duration, double window_start) {
  const LegReference r0 = ref_at(0.0);
  LegVec q = r0.q, qd = r0.qd;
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
      const LegVec acc = (applied - load) / kMass;
      qd += acc * (kDt / kSub);
      q += qd * (kDt / kSub);
    }
    applied = c.force;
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
