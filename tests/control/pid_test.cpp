// PID baseline: its formula, the preload, saturation and anti-windup.
#include <gtest/gtest.h>

#include <algorithm>

#include "stewart/control/pid.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::control {
namespace {

TEST(Pid, PreloadHoldsTheStaticLoadAtZeroError) {
  const auto pd = stewart::reference_platform();
  PidGains g;
  // The default is the demo's formula for the reference platform.
  EXPECT_NEAR(g.preload_force, pid_demo_preload(pd.mass), 0.5);
  const double expected =
      (pd.mass.upper.mass + pd.mass.lower.mass + 1.3 * pd.mass.platform.mass / 6.0) * pd.mass.gravity;
  EXPECT_NEAR(pid_demo_preload(pd.mass), expected, 1e-9);
  PidController ctl(g);
  LegMeasurement m;
  LegReference ref;
  ref.q.setConstant(3.4);
  m.q = ref.q;
  const ControlOutput out = ctl.step(m, ref, 0.001);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(out.force[i], g.preload_force, 1e-9);
}

TEST(Pid, MatchesFormula) {
  PidGains g;
  PidController ctl(g);
  LegMeasurement m;
  LegReference ref;
  ref.q << 3.4, 3.5, 3.6, 3.45, 3.55, 3.65;
  ref.qd << 0.1, 0.0, -0.1, 0.05, 0.0, 0.02;
  const LegVec dq = (LegVec() << 1e-3, -2e-3, 5e-4, 0.0, 3e-3, -1e-4).finished();
  const LegVec dqd = (LegVec() << 0.01, 0.0, -0.02, 0.005, 0.0, 0.001).finished();
  m.q = ref.q - dq;
  m.qd = ref.qd - dqd;
  const double dt = 0.002;
  LegVec integral = LegVec::Constant(g.preload_force / g.ki);
  for (int k = 0; k < 5; ++k) {
    const ControlOutput out = ctl.step(m, ref, dt);
    ASSERT_EQ(out.status, ControlStatus::kOk);
    for (int i = 0; i < 6; ++i) {
      const double tau = g.kp * dq[i] + g.ki * integral[i] + g.kd * dqd[i];
      EXPECT_NEAR(out.force[i], tau, 1e-6);
      integral[i] += dt * dq[i];
    }
  }
}

TEST(Pid, SaturatesAndDoesNotWindUp) {
  PidGains g;
  g.force_max = 5000.0;
  PidController ctl(g);
  LegMeasurement m;
  LegReference ref;
  ref.q.setConstant(3.5);
  m.q.setConstant(3.4);  // 0.1 m * 2e6 = 200 kN >> 5 kN
  ControlOutput out;
  for (int k = 0; k < 1000; ++k) out = ctl.step(m, ref, 0.001);
  EXPECT_EQ(out.status, ControlStatus::kSaturated);
  EXPECT_NEAR(out.force[0], 5000.0, 1e-9);
  // The integral did not grow while saturated, so at zero error it is the preload.
  m.q = ref.q;
  out = ctl.step(m, ref, 0.001);
  EXPECT_NEAR(out.force[0], g.preload_force, 1e-6);
}

TEST(Pid, PreloadFromMeasuredForce) {
  PidController ctl(PidGains{});
  const LegVec hold = (LegVec() << 3000, 3100, 3200, 3300, 3400, 3500).finished();
  ctl.preload(hold);
  LegMeasurement m;
  LegReference ref;
  ref.q.setConstant(3.5);
  m.q = ref.q;
  const ControlOutput out = ctl.step(m, ref, 0.001);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(out.force[i], hold[i], 1e-9);
  ctl.reset();
  EXPECT_NEAR(ctl.step(m, ref, 0.001).force[0], PidGains{}.preload_force, 1e-9);
}

}  // namespace
}  // namespace stewart::control
