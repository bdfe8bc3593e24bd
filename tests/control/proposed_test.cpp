// The proposed law against an independent, per-leg hand computation of the
// paper's formulas (9)-(13), (18)-(19), (22), and its options: boundary layer,
// bounds, dead zone, the Sun preset.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stewart/control/proposed.hpp"

namespace stewart::control {
namespace {

struct Example {
  LegMeasurement m;
  LegReference ref;
};

Example small_example() {
  Example x;
  x.ref.q << 3.41, 3.45, 3.50, 3.44, 3.58, 3.59;
  x.ref.qd << 0.10, -0.05, 0.02, 0.07, -0.12, 0.03;
  x.ref.qdd << 0.5, -0.2, 0.1, 0.0, 0.3, -0.4;
  const LegVec dq = (LegVec() << 0.002, -0.001, 0.0035, 0.0005, -0.0025, 0.001).finished();
  const LegVec dqd = (LegVec() << 0.01, 0.004, -0.02, 0.0, 0.015, -0.006).finished();
  x.m.q = x.ref.q - dq;
  x.m.qd = x.ref.qd - dqd;
  return x;
}

struct Hand {
  double c[6], cd[6], cdd[6], eps[6], epsd[6], e[6], u[6], r[6], s[6], w[6], v[6], tau[6];
};

// Written leg by leg from paper-notes.md, deliberately without the
// controller's vector helpers.
Hand hand(const ProposedGains& g, const Example& x, const double integral[6], const double kr[6],
          const double dm[6], const double dc[6], const double dg[6]) {
  Hand h{};
  double dq[6], dqd[6];
  for (int i = 0; i < 6; ++i) {
    const double qd = x.ref.q[i], vd = x.ref.qd[i], ad = x.ref.qdd[i];
    if (g.coupling == CouplingMode::kConstant) {
      h.c[i] = 1.0;
      h.cd[i] = 0.0;
      h.cdd[i] = 0.0;
    } else {
      h.c[i] = g.q_ref / qd;
      h.cd[i] = -g.q_ref * vd / (qd * qd);
      h.cdd[i] = g.q_ref * (2.0 * vd * vd / std::pow(qd, 3) - ad / (qd * qd));
    }
    dq[i] = x.ref.q[i] - x.m.q[i];
    dqd[i] = x.ref.qd[i] - x.m.qd[i];
  }
  for (int i = 0; i < 6; ++i) {
    const int n = (i + 1) % 6;
    h.eps[i] = h.c[i] * dq[i] - h.c[n] * dq[n];
    h.epsd[i] = h.cd[i] * dq[i] + h.c[i] * dqd[i] - h.cd[n] * dq[n] - h.c[n] * dqd[n];
  }
  for (int i = 0; i < 6; ++i) {
    const int p = (i + 5) % 6;
    const double d = h.eps[i] - h.eps[p];
    const double dd = h.epsd[i] - h.epsd[p];
    h.e[i] = h.c[i] * dq[i] + g.mu * integral[i];
    const double edot = h.cd[i] * dq[i] + h.c[i] * dqd[i] + g.mu * d;
    h.u[i] = h.c[i] * x.ref.qd[i] + h.cd[i] * dq[i] + g.mu * d + g.lambda * h.e[i];
    h.r[i] = h.u[i] - h.c[i] * x.m.qd[i];
    EXPECT_NEAR(h.r[i], edot + g.lambda * h.e[i], 1e-12);  // (13) both ways
    const double udot = h.cd[i] * x.ref.qd[i] + h.c[i] * x.ref.qdd[i] + h.cdd[i] * dq[i] + h.cd[i] * dqd[i] +
                        g.mu * dd + g.lambda * edot;
    h.w[i] = (udot - h.cd[i] * x.m.qd[i]) / h.c[i];
    h.v[i] = h.u[i] / h.c[i];
    h.s[i] = h.r[i] / h.c[i];
    const double kn = dm[i] * std::abs(h.w[i]) + dc[i] * std::abs(h.v[i]) + dg[i];
    const double sgn = h.s[i] > 0 ? 1.0 : (h.s[i] < 0 ? -1.0 : 0.0);
    h.tau[i] = g.km * h.w[i] + g.kc * h.v[i] + g.kg + sgn * kn + kr[i] * h.s[i] + h.c[i] * g.k_eps * d;
  }
  return h;
}

void expect_matches_hand(CouplingMode mode) {
  ProposedGains g = proposed_paper_gains();
  g.coupling = mode;
  ASSERT_TRUE(validate(g).empty());
  ProposedController ctl(g);
  const Example x = small_example();
  const double dt = 0.001;

  double integral[6] = {}, kr[6], dm[6], dc[6], dg[6];
  for (int i = 0; i < 6; ++i) {
    kr[i] = g.kr0;
    dm[i] = g.dm0;
    dc[i] = g.dc0;
    dg[i] = g.dg0;
  }
  // Three steps: the second and third check the Euler updates of the
  // coupling integral and the adaptive gains too.
  for (int k = 0; k < 3; ++k) {
    const Hand h = hand(g, x, integral, kr, dm, dc, dg);
    const ControlOutput out = ctl.step(x.m, x.ref, dt);
    ASSERT_EQ(out.status, ControlStatus::kOk);
    const ControllerView& vw = ctl.view();
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(vw.coupling_coeff[i], h.c[i], 1e-12);
      EXPECT_NEAR(vw.sync_error[i], h.eps[i], 1e-12) << "leg " << i;
      EXPECT_NEAR(vw.cross_coupling_error[i], h.e[i], 1e-12) << "leg " << i;
      EXPECT_NEAR(vw.command[i], h.u[i], 1e-12) << "leg " << i;
      EXPECT_NEAR(vw.generalized_error[i], h.r[i], 1e-12) << "leg " << i;
      EXPECT_NEAR(vw.sliding[i], h.s[i], 1e-12);
      EXPECT_NEAR(vw.ff_acc[i], h.w[i], 1e-9);
      EXPECT_NEAR(vw.ff_vel[i], h.v[i], 1e-12);
      EXPECT_NEAR(out.force[i], h.tau[i], 1e-6 * (1.0 + std::abs(h.tau[i]))) << "leg " << i;
    }
    // (22) and the coupling integral, explicit Euler.
    for (int i = 0; i < 6; ++i) {
      const int p = (i + 5) % 6;
      integral[i] += dt * (h.eps[i] - h.eps[p]);
      kr[i] += dt * g.kr_rate * h.s[i] * h.s[i];
      dm[i] += dt * g.dm_rate * std::abs(h.s[i]) * std::abs(h.w[i]);
      dc[i] += dt * g.dc_rate * std::abs(h.s[i]) * std::abs(h.v[i]);
      dg[i] += dt * g.dg_rate * std::abs(h.s[i]);
    }
  }
  const ControllerView& vw = ctl.view();  // logs the gains the last step used
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(vw.kr_hat[i], g.kr0);
    EXPECT_GT(std::abs(vw.coupling_integral[i]), 0.0);
  }
}

TEST(Proposed, MatchesHandComputationConstantCoupling) { expect_matches_hand(CouplingMode::kConstant); }
TEST(Proposed, MatchesHandComputationLengthNormalised) {
  expect_matches_hand(CouplingMode::kLengthNormalised);
}

TEST(Proposed, SyncErrorsAreCyclic) {
  // ε sums to zero around the ring, and leg 6's ε uses leg 1.
  ProposedController ctl(proposed_paper_gains());
  const Example x = small_example();
  ASSERT_FALSE(is_fault(ctl.step(x.m, x.ref, 0.001).status));
  EXPECT_NEAR(ctl.view().sync_error.sum(), 0.0, 1e-15);
  const LegVec& c = ctl.view().coupling_coeff;
  const LegVec dq = x.ref.q - x.m.q;
  EXPECT_NEAR(ctl.view().sync_error[5], c[5] * dq[5] - c[0] * dq[0], 1e-15);
}

TEST(Proposed, BoundaryLayerZeroIsSign) {
  // Only the switching term acts: τ = D̂G · sat(s/φ).
  ProposedGains g = proposed_paper_gains();
  g.coupling = CouplingMode::kConstant;
  g.km = g.kc = g.kg = g.k_eps = 0.0;
  g.dm0 = g.dc0 = 0.0;
  g.kr0 = 1e-12;
  g.dg0 = 100.0;
  LegMeasurement m;
  LegReference ref;
  ref.q.setConstant(3.5);
  m.q = ref.q;
  // s = Δq̇ + Λ Δq; here Δq = 0, so s = Δq̇.
  m.qd << -1e-6, 1e-6, -0.5, 0.5, 0.0, -0.004;
  const double dt = 0.0;  // do not adapt

  g.phi = 0.0;
  ProposedController sign_law(g);
  const LegVec sign_force = sign_law.step(m, ref, dt).force;
  EXPECT_NEAR(sign_force[0], 100.0, 1e-6);   // tiny s still gives the full D̂G
  EXPECT_NEAR(sign_force[1], -100.0, 1e-6);
  EXPECT_NEAR(sign_force[2], 100.0, 1e-6);
  EXPECT_NEAR(sign_force[3], -100.0, 1e-6);
  EXPECT_NEAR(sign_force[4], 0.0, 1e-9);     // sign(0) = 0
  EXPECT_NEAR(sign_force[5], 100.0, 1e-6);

  g.phi = 0.01;
  ProposedController layer(g);
  const LegVec layer_force = layer.step(m, ref, dt).force;
  EXPECT_NEAR(layer_force[0], 100.0 * 1e-6 / 0.01, 1e-6);  // linear inside the layer
  EXPECT_NEAR(layer_force[2], 100.0, 1e-6);                // saturated outside
  EXPECT_NEAR(layer_force[5], 100.0 * 0.004 / 0.01, 1e-6);
}

TEST(Proposed, AdaptiveGainsStayInsideBoundsUnderNoise) {
  ProposedGains g = proposed_default_gains();
  g.kr_max = 2.0e5;
  g.dm_max = 50.0;
  g.dc_max = 100.0;
  g.dg_max = 300.0;
  g.bias_max = 4000.0;
  g.coupling_integral_max = 0.01;
  g.leakage = 0.0;  // bounds alone must hold them
  g.force_limit = 1e9;  // saturation would freeze the adaptation
  ASSERT_TRUE(validate(g).empty());
  ProposedController ctl(g);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  LegMeasurement m;
  LegReference ref;
  double t = 0.0;
  bool hit_kr_bound = false;
  for (int k = 0; k < 200000; ++k, t += 0.001) {
    for (int i = 0; i < 6; ++i) {
      ref.q[i] = 3.5 + 0.2 * std::sin(t + i);
      ref.qd[i] = 0.2 * std::cos(t + i);
      ref.qdd[i] = -0.2 * std::sin(t + i);
      m.q[i] = ref.q[i] + 0.01 * noise(rng);   // large errors drive the gains hard
      m.qd[i] = ref.qd[i] + 0.1 * noise(rng);
    }
    ASSERT_FALSE(is_fault(ctl.step(m, ref, 0.001).status));
    const ControllerView& v = ctl.view();
    for (int i = 0; i < 6; ++i) {
      ASSERT_GE(v.kr_hat[i], 0.0);
      ASSERT_LE(v.kr_hat[i], g.kr_max);
      ASSERT_GE(v.dm_hat[i], 0.0);
      ASSERT_LE(v.dm_hat[i], g.dm_max);
      ASSERT_GE(v.dc_hat[i], 0.0);
      ASSERT_LE(v.dc_hat[i], g.dc_max);
      ASSERT_GE(v.dg_hat[i], 0.0);
      ASSERT_LE(v.dg_hat[i], g.dg_max);
      ASSERT_LE(std::abs(v.bias_hat[i]), g.bias_max);
      ASSERT_LE(std::abs(v.sync_integral[i]), g.coupling_integral_max);
      ASSERT_LE(std::abs(v.coupling_integral[i]), 2.0 * g.coupling_integral_max);
      hit_kr_bound = hit_kr_bound || v.kr_hat[i] == g.kr_max;
    }
    ASSERT_TRUE(ctl.view().sliding.allFinite());
  }
  EXPECT_TRUE(hit_kr_bound) << "the noise should have driven K̂r to its bound";
}

TEST(Proposed, DeadZoneStopsAdaptation) {
  ProposedGains g = proposed_paper_gains();
  g.dead_zone = 1e-3;
  ProposedController ctl(g);
  LegMeasurement m;
  LegReference ref;
  ref.q.setConstant(3.5);
  m.q = ref.q;
  m.qd.setConstant(-5e-4);  // |s| = 5e-4 < dead zone
  for (int k = 0; k < 1000; ++k) ASSERT_FALSE(is_fault(ctl.step(m, ref, 0.001).status));
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(ctl.view().kr_hat[i], g.kr0);
    EXPECT_EQ(ctl.view().dg_hat[i], g.dg0);
  }
  m.qd.setConstant(-2e-3);  // outside: adapts
  for (int k = 0; k < 10; ++k) ctl.step(m, ref, 0.001);
  EXPECT_GT(ctl.view().kr_hat[0], g.kr0);
  EXPECT_GT(ctl.view().dg_hat[0], g.dg0);
}

TEST(Proposed, SunPresetHasFixedGainsAndNoGravityTerms) {
  const ProposedGains g = sun_gains();
  ASSERT_TRUE(validate(g).empty());
  EXPECT_EQ(g.kg, 0.0);
  EXPECT_EQ(g.dg0, 0.0);
  ProposedController ctl(g, "sun");
  const Example x = small_example();
  for (int k = 0; k < 100; ++k) ctl.step(x.m, x.ref, 0.001);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(ctl.view().kr_hat[i], g.kr0);
    EXPECT_EQ(ctl.view().dm_hat[i], g.dm0);
    EXPECT_EQ(ctl.view().dc_hat[i], g.dc0);
    EXPECT_EQ(ctl.view().dg_hat[i], 0.0);
  }
  // At zero error and rest the output is zero: nothing holds gravity.
  LegMeasurement m;
  LegReference ref;
  ref.q.setConstant(3.5);
  m.q = ref.q;
  ProposedController fresh(g);
  EXPECT_NEAR(fresh.step(m, ref, 0.001).force.norm(), 0.0, 1e-9);
}

TEST(Proposed, ValidationNamesKeyValueAndAccepted) {
  ProposedGains g = proposed_paper_gains();
  g.lambda = -1.0;
  g.dg_max = 10.0;  // below DG0 = 200
  g.phi = std::nan("");
  const auto issues = validate(g);
  ASSERT_EQ(issues.size(), 3u);
  EXPECT_EQ(issues[0].key, "lambda");
  EXPECT_EQ(issues[0].value, -1.0);
  EXPECT_EQ(to_string(issues[0]), "lambda = -1: a finite number > 0");
  EXPECT_EQ(issues[1].key, "DG_max");
  EXPECT_EQ(issues[2].key, "phi");
  EXPECT_TRUE(validate(proposed_default_gains()).empty());
  EXPECT_TRUE(validate(proposed_paper_gains()).empty());
}

TEST(Proposed, SaturationClampsAndFreezesAdaptation) {
  ProposedGains g = proposed_default_gains();
  g.force_limit = 1000.0;
  ProposedController ctl(g);
  LegMeasurement m;
  LegReference ref;
  ref.q.setConstant(3.5);
  m.q.setConstant(3.4);  // 10 cm short: far beyond 1 kN
  ControlOutput out;
  for (int k = 0; k < 100; ++k) out = ctl.step(m, ref, 0.001);
  EXPECT_EQ(out.status, ControlStatus::kSaturated);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(out.force[i], 1000.0, 1e-9);
  EXPECT_EQ(ctl.view().bias_hat[0], g.kg);  // no wind-up of the integral term
}

}  // namespace
}  // namespace stewart::control
