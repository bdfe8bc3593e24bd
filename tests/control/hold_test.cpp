// The hold while the drives come up (control/hold.hpp): its gains follow
// from the installation and keep the margins asked for, and its force is the
// static leg force of the measured pose plus a spring-damper on the lengths
// at the engage.
#include "stewart/control/hold.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "stewart/control/tuning.hpp"
#include "stewart/model/kinematics.hpp"

namespace stewart::control {
namespace {

constexpr LoopTiming kReference{.rate_hz = 1000.0, .delay_cycles = 1};

TEST(HoldGains, AtTheReferenceInstallationTwoHertzDampedKeepsTheMargins) {
  const PlatformDescription p = reference_platform();
  const HoldGains g = derive_hold_gains(p, kReference);
  EXPECT_DOUBLE_EQ(g.bandwidth_hz, kHoldBandwidthHz);
  const double wn = 2.0 * std::numbers::pi * g.bandwidth_hz;
  EXPECT_NEAR(g.stiffness, g.mass * wn * wn, 1e-6 * g.stiffness);
  EXPECT_NEAR(g.damping, 2.0 * kHoldDampingRatio * g.mass * wn, 1e-6 * g.damping);
  // The design mass is the legs' own (mean diagonal of J^-T M J^-1 at park).
  EXPECT_NEAR(g.mass, leg_mass_matrix(p, p.park).diagonal().mean(), 1e-9);
  EXPECT_TRUE(g.worst.stable);
  EXPECT_GE(g.worst.gain_margin_db, 6.0);
  EXPECT_GE(g.worst.lower_gain_margin_db, 6.0);
  EXPECT_GE(g.worst.phase_margin_deg, 35.0);
  EXPECT_NE(g.summary.find("2.00 Hz"), std::string::npos) << g.summary;
}

TEST(HoldGains, ASlowLoopWithLongDelaySlowsTheHoldUntilTheMarginsHold) {
  const PlatformDescription p = reference_platform();
  // 100 Hz with 16 cycles (160 ms) of delay: a 2 Hz hold would be unstable.
  const LoopTiming slow{.rate_hz = 100.0, .delay_cycles = 16, .velocity_estimated = true};
  LinearLaw two_hz;
  const HoldGains fast = derive_hold_gains(p, kReference);
  two_hz.k = fast.damping;
  two_hz.lambda = fast.stiffness / fast.damping;
  EXPECT_FALSE(mode_has_margins(fast.mass, 0.0, two_hz, slow, 6.0, 35.0)) << "the case must need a slower hold";
  const HoldGains g = derive_hold_gains(p, slow);
  EXPECT_LT(g.bandwidth_hz, kHoldBandwidthHz);
  EXPECT_TRUE(g.worst.stable);
  EXPECT_GE(g.worst.phase_margin_deg, 35.0);
  EXPECT_GE(std::min(g.worst.gain_margin_db, g.worst.lower_gain_margin_db), 6.0);
}

TEST(LegHold, StaticForcesAtTheHeldLengthsAndASpringDamperAwayFromThem) {
  const PlatformDescription p = reference_platform();
  const Dynamics model(p.geometry, p.mass);
  const HoldGains g = derive_hold_gains(p, kReference);
  LegHold hold(model, g);
  const LegVec q0 = inverse_kinematics(p.geometry, p.park).length;
  hold.hold_at(q0);
  const LegVec at = hold.force(p.park, q0, LegVec::Zero());
  const LegVec statics = model.static_forces(p.park);
  for (int i = 0; i < kLegs; ++i) EXPECT_NEAR(at[i], statics[i], 1e-9 * std::abs(statics[i])) << "leg " << i + 1;
  LegVec q = q0, qd = LegVec::Zero();
  q[2] -= 1e-3;   // leg 3 sagged 1 mm
  qd[4] = 0.01;   // leg 5 extending at 10 mm/s
  const LegVec f = hold.force(p.park, q, qd);
  EXPECT_NEAR(f[2] - statics[2], g.stiffness * 1e-3, 1e-6 * g.stiffness);
  EXPECT_NEAR(f[4] - statics[4], -g.damping * 0.01, 1e-6 * g.damping);
  EXPECT_NEAR(f[0], statics[0], 1e-9 * std::abs(statics[0]));
}

}  // namespace
}  // namespace stewart::control
