// Invariants of the simulated plant: rest stays rest, energy is conserved
// without forces or friction, the power balance holds with forces, the end
// stops catch a falling platform, the orientation stays orthonormal, and a
// step allocates nothing.
#include <cmath>

#include <gtest/gtest.h>

#include "stewart/sim/plant.hpp"
#include "support/alloc_counter.hpp"

namespace stewart::sim {
namespace {

const PlatformDescription kRef = reference_platform();

PlantConfig ideal_config() {
  PlantConfig c;
  c.drive.force_lag = 0.0;
  c.drive.force_limit = 1e9;
  return c;
}

TEST(Plant, StaticForcesHoldThePlatformAtRest) {
  Plant plant(kRef, ideal_config());
  const Pose pose{Vec3(0.1, -0.05, 2.6), Vec3(0.05, -0.03, 0.1)};
  plant.reset_at_rest(pose);
  plant.set_force_command(plant.dynamics().static_forces(pose));
  plant.advance(1.0);
  EXPECT_LT((plant.pose().as_vec() - pose.as_vec()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(plant.rigid_state().twist.cwiseAbs().maxCoeff(), 1e-9);
}

// Energy drift of a free flight: max |E(t) - E(0)| over the run, and the
// kinetic swing max T - min T.
struct Drift {
  double drift = 0.0, swing = 0.0;
  std::uint32_t hits = 0;
};
Drift free_motion(const PlatformDescription& platform, const PlantConfig& c, const Pose& start, const Vec6& twist,
                  int steps) {
  Plant plant(platform, c);
  plant.reset(start, twist, LegVec::Zero());
  plant.set_force_command(LegVec::Zero());
  const double e0 = plant.total_energy();
  double kmin = plant.kinetic_energy(), kmax = kmin;
  Drift d;
  for (int n = 0; n < steps; ++n) {
    plant.step();
    d.drift = std::max(d.drift, std::abs(plant.total_energy() - e0));
    kmin = std::min(kmin, plant.kinetic_energy());
    kmax = std::max(kmax, plant.kinetic_energy());
  }
  d.swing = kmax - kmin;
  d.hits = plant.total_end_stop_hits();
  return d;
}

TEST(Plant, WithoutForcesOrFrictionEnergyIsConservedOverTwoSeconds) {
  // Zero actuator force, gravity on: the platform is thrown up while turning,
  // rises about 5 m and falls back, the leg bodies swinging with it, trading
  // kinetic and potential energy; 2 s at 10 kHz. The end stops are moved out
  // of the way so the motion stays smooth (contact is tested below).
  PlatformDescription p = kRef;
  p.limits = {0.1, 0.2, 99.0, 100.0};
  Vec6 twist;
  twist << 0.3, -0.2, 9.81, 0.15, -0.1, 0.2;
  const Drift d = free_motion(p, ideal_config(), kRef.neutral, twist, 20000);
  ASSERT_GT(d.swing, 50000.0);  // it really moved
  EXPECT_EQ(d.hits, 0u);
  EXPECT_LT(d.drift, 1e-6 * d.swing) << "drift " << d.drift << " J, kinetic swing " << d.swing << " J";
  RecordProperty("relative_drift", std::to_string(d.drift / d.swing));
}

TEST(Plant, UndampedEndStopBouncesAreNearlyConservative) {
  // Falling onto the lower stops (springs without damping) and bouncing. The
  // contact onset is not smooth, so RK4 loses its order there: a looser bound.
  PlantConfig c = ideal_config();
  c.end_stop.damping = 0.0;
  Vec6 twist;
  twist << 0.2, -0.1, 0.5, 0.1, -0.2, 0.3;
  const Drift d = free_motion(kRef, c, kRef.neutral, twist, 20000);
  ASSERT_GT(d.swing, 1000.0);
  EXPECT_GT(d.hits, 0u);
  EXPECT_LT(d.drift, 1e-3 * d.swing) << "drift " << d.drift << " J, kinetic swing " << d.swing << " J";
}

TEST(Plant, PowerBalanceWithForcesActing) {
  // Sum of tau_i q_dot_i = dE/dt: E(T) - E(0) equals the integral of the
  // actuator power (Simpson's rule on the 10 kHz samples), the forces being
  // the drive-lagged response to a varying command.
  PlantConfig c;  // with the 0.5 ms force lag
  c.drive.force_limit = 1e9;
  Plant plant(kRef, c);
  const Pose start{Vec3(0.0, 0.0, 2.6), Vec3::Zero()};
  plant.reset_at_rest(start);
  const LegVec hold = plant.dynamics().static_forces(start);
  const LegVec l0 = plant.leg_length();
  const double e0 = plant.total_energy();
  double work = 0.0, abs_work = 0.0, p_prev = plant.actuator_power();
  const int steps = 20000;  // 2 s; command changes every 1 ms, like a control loop
  double p_mid = 0.0;
  for (int n = 0; n < steps; ++n) {
    if (n % 10 == 0) {
      LegVec cmd;
      const double t = plant.time();
      // A leg-space PD around the static forces, sampled at 1 kHz: under
      // constant forces the platform has no stiffness and would drift away.
      for (int i = 0; i < kLegs; ++i) {
        const double ref = l0[i] + 0.03 * std::sin(3.0 * t + i);
        cmd[i] = hold[i] + 2e5 * (ref - plant.leg_length()[i]) - 2e4 * plant.leg_velocity()[i];
      }
      plant.set_force_command(cmd);
    }
    plant.step();
    const double p = plant.actuator_power();
    if (n % 2 == 0) {
      p_mid = p;
    } else {
      work += plant.dt() * 2.0 / 6.0 * (p_prev + 4.0 * p_mid + p);
      abs_work += plant.dt() * (std::abs(p_mid) + std::abs(p));
      p_prev = p;
    }
  }
  const double de = plant.total_energy() - e0;
  EXPECT_GT(abs_work, 100.0);
  EXPECT_NEAR(de, work, 1e-6 * abs_work) << "dE " << de << " J, work " << work << " J";
  EXPECT_EQ(plant.total_end_stop_hits(), 0u);
}

TEST(Plant, EndStopsCatchAFallingPlatformAndAreCounted) {
  Plant plant(kRef, ideal_config());
  plant.reset(kRef.neutral, Vec6::Zero(), LegVec::Zero());
  plant.set_force_command(LegVec::Zero());
  double shortest = 10.0;
  for (int n = 0; n < 30000; ++n) {
    plant.step();
    shortest = std::min(shortest, plant.leg_length().minCoeff());
  }
  for (int i = 0; i < kLegs; ++i) EXPECT_GE(plant.end_stop_hits()[static_cast<std::size_t>(i)], 1u) << "leg " << i + 1;
  EXPECT_GT(shortest, kRef.limits.hard_min - 0.01);       // stiff: under 1 cm of penetration
  EXPECT_LT(plant.rigid_state().twist.norm(), 0.05);       // damped: it has come to rest
  EXPECT_TRUE(plant.leg_length().allFinite());
}

TEST(Plant, OrientationStaysOrthonormalWhileSpinning) {
  PlantConfig c = ideal_config();
  Plant plant(kRef, c);
  Vec6 twist;
  twist << 0, 0, 0, 0.3, -0.2, 0.4;
  plant.reset(Pose{Vec3(0, 0, 2.8), Vec3::Zero()}, twist, plant.dynamics().static_forces(Pose{Vec3(0, 0, 2.8), Vec3::Zero()}));
  plant.set_force_command(plant.actuator_force());
  for (int n = 0; n < 5000; ++n) plant.step();
  const Mat3 R = plant.rigid_state().R;
  EXPECT_LT((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(Plant, ForceCommandIsLimitedAndFiniteAndLagged) {
  PlantConfig c;
  Plant plant(kRef, c);
  EXPECT_NEAR(plant.force_limit(), kRef.actuator.force_limit(), 1e-9);
  LegVec cmd = LegVec::Constant(1e12);
  cmd[2] = std::nan("");
  const LegVec before = plant.actuator_force();
  plant.set_force_command(cmd);
  EXPECT_EQ(plant.force_command()[0], plant.force_limit());
  EXPECT_EQ(plant.force_command()[2], 0.0);
  plant.step();  // 0.1 ms of a 0.5 ms lag: about 18 % of the way
  const double frac = (plant.actuator_force()[0] - before[0]) / (plant.force_limit() - before[0]);
  EXPECT_NEAR(frac, 1.0 - std::exp(-0.2), 1e-4);
}

TEST(Plant, StepAllocatesNothing) {
  Plant plant(kRef, PlantConfig{});
  plant.step();
  const long long before = stewart::test::allocations();
  for (int n = 0; n < 10000; ++n) {
    plant.set_force_command(plant.dynamics().static_forces(kRef.neutral));
    plant.step();
  }
  EXPECT_EQ(stewart::test::allocations() - before, 0);
}

}  // namespace
}  // namespace stewart::sim
