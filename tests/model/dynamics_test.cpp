// Dynamics invariants that do not depend on how the dynamics are written:
// statics against the gradient of the potential energy, the kinetic energy
// against the mass matrix, two independent evaluations of M a + h, linearity
// in the three masses.
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "stewart/model/dynamics.hpp"

namespace stewart {
namespace {

const PlatformDescription kRef = reference_platform();

// The reference masses, and the same with what rides on the plate sitting
// off centre (0.3 m forward, 0.1 m to the side, 0.2 m up) and heavier: every
// invariant below holds for both.
std::vector<MassProps> mass_cases() {
  MassProps off = kRef.mass;
  off.platform.mass *= 1.3;
  off.platform.inertia *= 1.3;
  off.platform.com = Vec3(0.3, -0.1, 0.2);
  return {kRef.mass, off};
}

struct Sample {
  RigidState state;
  Vec6 twist_dot;
};

Sample random_sample(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> xy(-0.4, 0.4), z(2.2, 3.2), ang(-0.3, 0.3), vel(-1.0, 1.0);
  Sample s;
  const Pose pose{Vec3(xy(rng), xy(rng), z(rng)), Vec3(ang(rng), ang(rng), ang(rng))};
  Vec6 tw, twd;
  for (int k = 0; k < 6; ++k) {
    tw[k] = vel(rng);
    twd[k] = 5.0 * vel(rng);
  }
  s.state = rigid_state(pose, tw);
  s.twist_dot = twd;
  return s;
}

// Gradient of the gravity potential in twist coordinates (translation, then
// rotation about the world axes), by central differences.
Vec6 potential_gradient(const Dynamics& dyn, const RigidState& s) {
  Vec6 g;
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    RigidState p = s, m = s;
    if (k < 3) {
      p.p[k] += h;
      m.p[k] -= h;
    } else {
      p.R = Eigen::AngleAxisd(h, Vec3::Unit(k - 3)).toRotationMatrix() * s.R;
      m.R = Eigen::AngleAxisd(-h, Vec3::Unit(k - 3)).toRotationMatrix() * s.R;
    }
    g[k] = (dyn.potential_energy(p) - dyn.potential_energy(m)) / (2 * h);
  }
  return g;
}

TEST(Statics, InverseDynamicsAtRestBalancesGravityOfAllBodies) {
  for (const MassProps& mass : mass_cases()) {
  const Dynamics dyn(kRef.geometry, mass);
  std::mt19937_64 rng(11);
  for (int n = 0; n < 100; ++n) {
    RigidState s = random_sample(rng).state;
    s.twist.setZero();
    const LegVec tau = dyn.inverse_dynamics(s, Vec6::Zero());
    LegGeometry legs;
    inverse_kinematics(kRef.geometry, s.p, s.R, legs);
    const LegVec expected = jacobian(legs).transpose().partialPivLu().solve(potential_gradient(dyn, s));
    EXPECT_LT((tau - expected).cwiseAbs().maxCoeff(), 1e-4 * expected.cwiseAbs().maxCoeff()) << "sample " << n;
  }
  }
}

TEST(Statics, TotalVerticalLoadAtNeutralIsTheWeightCarriedByTheLegs) {
  // At the symmetric neutral pose the six legs carry the platform's weight and
  // part of their own; the vertical components of tau * s must equal the
  // weight minus what the base joints carry of the leg bodies, which is
  // bounded by the total leg weight.
  const Dynamics dyn(kRef.geometry, kRef.mass);
  const LegVec tau = dyn.static_forces(kRef.neutral);
  const LegGeometry legs = inverse_kinematics(kRef.geometry, kRef.neutral);
  double vertical = 0.0;
  for (int i = 0; i < kLegs; ++i) vertical += tau[i] * legs.unit[static_cast<std::size_t>(i)].z();
  const double g = kRef.mass.gravity;
  const double w_platform = kRef.mass.platform.mass * g;
  const double w_legs = kLegs * (kRef.mass.upper.mass + kRef.mass.lower.mass) * g;
  EXPECT_GT(vertical, w_platform);
  EXPECT_LT(vertical, w_platform + w_legs);
  for (int i = 1; i < kLegs; ++i) EXPECT_NEAR(tau[i], tau[0], 1e-6 * std::abs(tau[0]));  // symmetric
}

TEST(MassMatrix, SymmetricPositiveDefiniteAndConsistentWithKineticEnergy) {
  for (const MassProps& mass : mass_cases()) {
  const Dynamics dyn(kRef.geometry, mass);
  std::mt19937_64 rng(5);
  for (int n = 0; n < 200; ++n) {
    const Sample s = random_sample(rng);
    Mat6 M;
    Vec6 h;
    LegGeometry legs;
    dyn.mass_matrix_and_bias(s.state, M, h, legs);
    EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-9 * M.cwiseAbs().maxCoeff());
    EXPECT_EQ(M.llt().info(), Eigen::Success);
    EXPECT_NEAR(0.5 * s.state.twist.dot(M * s.state.twist), dyn.kinetic_energy(s.state),
                1e-10 * (1.0 + dyn.kinetic_energy(s.state)));
  }
  }
}

TEST(MassMatrix, MassMatrixAndBiasAgreeWithDirectGeneralisedForce) {
  for (const MassProps& mass : mass_cases()) {
  const Dynamics dyn(kRef.geometry, mass);
  std::mt19937_64 rng(6);
  for (int n = 0; n < 200; ++n) {
    const Sample s = random_sample(rng);
    Mat6 M;
    Vec6 h;
    LegGeometry legs;
    dyn.mass_matrix_and_bias(s.state, M, h, legs);
    const Vec6 direct = dyn.generalized_force(s.state, s.twist_dot);
    EXPECT_LT((M * s.twist_dot + h - direct).cwiseAbs().maxCoeff(), 1e-9 * direct.cwiseAbs().maxCoeff());
  }
  }
}

TEST(MassMatrix, ForwardDynamicsInvertsInverseDynamics) {
  for (const MassProps& mass : mass_cases()) {
  const Dynamics dyn(kRef.geometry, mass);
  std::mt19937_64 rng(8);
  for (int n = 0; n < 100; ++n) {
    const Sample s = random_sample(rng);
    const LegVec tau = dyn.inverse_dynamics(s.state, s.twist_dot);
    EXPECT_LT((dyn.forward_dynamics(s.state, tau) - s.twist_dot).cwiseAbs().maxCoeff(), 1e-8);
  }
  }
}

TEST(BiasForces, PowerOfInertialForcesIsTheRateOfKineticEnergy) {
  // d/dt T along the motion equals twist . (M twist_dot + h_inertial); checked
  // by finite differences of T along a short free path with zero gravity.
  for (MassProps m : mass_cases()) {
  m.gravity = 0.0;
  const Dynamics dyn(kRef.geometry, m);
  std::mt19937_64 rng(9);
  for (int n = 0; n < 50; ++n) {
    const Sample s = random_sample(rng);
    const double dt = 1e-6;
    auto advanced = [&](double sign) {
      RigidState x = s.state;
      const Vec3 w = s.state.twist.tail<3>();
      x.p += sign * dt * s.state.twist.head<3>() + 0.5 * dt * dt * s.twist_dot.head<3>();
      const Vec3 rot = sign * dt * w + 0.5 * dt * dt * s.twist_dot.tail<3>();
      x.R = Eigen::AngleAxisd(rot.norm(), rot.normalized()).toRotationMatrix() * s.state.R;
      x.twist = s.state.twist + sign * dt * s.twist_dot;
      return x;
    };
    const double Td = (dyn.kinetic_energy(advanced(1.0)) - dyn.kinetic_energy(advanced(-1.0))) / (2 * dt);
    const double power = s.state.twist.dot(dyn.generalized_force(s.state, s.twist_dot));
    EXPECT_NEAR(Td, power, 1e-4 * (1.0 + std::abs(power))) << "sample " << n;
  }
  }
}

TEST(MassRegressor, InverseDynamicsIsLinearInTheThreeMasses) {
  for (const MassProps& mass : mass_cases()) {
  const Dynamics dyn(kRef.geometry, mass);
  const Vec3 theta(mass.platform.mass, mass.upper.mass, mass.lower.mass);
  std::mt19937_64 rng(10);
  for (int n = 0; n < 200; ++n) {
    const Sample s = random_sample(rng);
    const LegVec tau = dyn.inverse_dynamics(s.state, s.twist_dot);
    const Mat63 Y = dyn.mass_regressor(s.state, s.twist_dot);
    EXPECT_LT((Y * theta - tau).cwiseAbs().maxCoeff(), 1e-9 * tau.cwiseAbs().maxCoeff()) << "sample " << n;
  }
  }
}

TEST(MassRegressor, ScalingEveryBodyScalesTheForces) {
  MassProps doubled = kRef.mass;
  doubled.platform.mass *= 2;
  doubled.platform.inertia *= 2;
  doubled.upper.mass *= 2;
  doubled.upper.inertia_transverse *= 2;
  doubled.lower.mass *= 2;
  doubled.lower.inertia_transverse *= 2;
  const Dynamics one(kRef.geometry, kRef.mass), two(kRef.geometry, doubled);
  std::mt19937_64 rng(12);
  const Sample s = random_sample(rng);
  EXPECT_LT((two.inverse_dynamics(s.state, s.twist_dot) - 2 * one.inverse_dynamics(s.state, s.twist_dot))
                .cwiseAbs()
                .maxCoeff(),
            1e-8);
}

}  // namespace
}  // namespace stewart
