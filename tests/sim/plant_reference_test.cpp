// The plant's optimised RK4 path (one-pass forward_terms, block solve, the
// first stage's terms reused from the outputs) against a straightforward RK4
// on the leg-by-leg reference dynamics (tests/model/dynamics_reference.hpp)
// with Eigen's LLT: the same trajectory to rounding, under drive lag, viscous
// and Coulomb friction and a changing command.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "model/dynamics_reference.hpp"
#include "stewart/sim/plant.hpp"

namespace stewart::sim {
namespace {

const PlatformDescription kRef = reference_platform();

// The plant's state and equations, written out plainly.
struct RefState {
  Vec3 p;
  Eigen::Vector4d q;  // (w, x, y, z)
  Vec6 twist;
  LegVec force;
};

class ReferencePlant {
 public:
  ReferencePlant(const PlatformDescription& pd, const PlantConfig& c) : pd_(pd), c_(c) {}

  void reset(const Pose& pose, const Vec6& twist, const LegVec& force) {
    const Quat q(rotation_from_angles(pose.angles));
    x_ = RefState{pose.position, Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()), twist, force};
  }
  void set_command(const LegVec& cmd) { cmd_ = cmd; }

  void step() {
    const double h = 1.0 / c_.rate_hz;
    const RefState k1 = deriv(x_);
    const RefState k2 = deriv(add(x_, k1, 0.5 * h));
    const RefState k3 = deriv(add(x_, k2, 0.5 * h));
    const RefState k4 = deriv(add(x_, k3, h));
    x_.p += h / 6.0 * (k1.p + 2.0 * k2.p + 2.0 * k3.p + k4.p);
    x_.q += h / 6.0 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
    x_.q.normalize();
    x_.twist += h / 6.0 * (k1.twist + 2.0 * k2.twist + 2.0 * k3.twist + k4.twist);
    x_.force += h / 6.0 * (k1.force + 2.0 * k2.force + 2.0 * k3.force + k4.force);
  }

  RigidState rigid() const { return RigidState{x_.p, rotation(x_.q), x_.twist}; }
  const LegVec& force() const { return x_.force; }
  LegGeometry legs() const {
    LegGeometry legs;
    inverse_kinematics(pd_.geometry, x_.p, rotation(x_.q), legs);
    return legs;
  }

 private:
  static Mat3 rotation(const Eigen::Vector4d& q) { return Quat(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix(); }
  static RefState add(const RefState& s, const RefState& d, double h) {
    return RefState{s.p + h * d.p, s.q + h * d.q, s.twist + h * d.twist, s.force + h * d.force};
  }
  RefState deriv(const RefState& s) const {
    const RigidState rs{s.p, rotation(s.q), s.twist};
    Mat6 M;
    Vec6 h;
    LegGeometry legs;
    reference::mass_matrix_and_bias(pd_.geometry, pd_.mass, rs, M, h, legs);
    const Mat6 J = jacobian(legs);
    const LegVec ld = J * s.twist;
    LegVec tau = s.force;
    for (int i = 0; i < kLegs; ++i)
      tau[i] += -c_.friction.viscous[i] * ld[i] - c_.friction.coulomb[i] * std::tanh(ld[i] / c_.friction.coulomb_smoothing);
    const Vec3 w = s.twist.tail<3>();
    const Eigen::Vector4d& q = s.q;
    RefState d;
    d.p = s.twist.head<3>();
    d.q = 0.5 * Eigen::Vector4d(-w.x() * q[1] - w.y() * q[2] - w.z() * q[3], w.x() * q[0] + w.y() * q[3] - w.z() * q[2],
                                -w.x() * q[3] + w.y() * q[0] + w.z() * q[1], w.x() * q[2] - w.y() * q[1] + w.z() * q[0]);
    d.twist = M.llt().solve(J.transpose() * tau - h);
    d.force = (cmd_ - s.force) / c_.drive.force_lag;
    return d;
  }

  PlatformDescription pd_;
  PlantConfig c_;
  RefState x_{};
  LegVec cmd_ = LegVec::Zero();
};

TEST(PlantReference, OptimisedRk4FollowsTheStraightforwardOneToRounding) {
  PlantConfig c;  // 10 kHz, 0.5 ms drive lag
  c.drive.force_limit = 1e9;
  c.friction.viscous = LegVec::Constant(300.0);
  c.friction.coulomb = LegVec::Constant(80.0);
  Plant plant(kRef, c);
  ReferencePlant ref(kRef, c);

  const Pose start{Vec3(0.05, -0.03, 2.6), Vec3(0.04, -0.02, 0.03)};
  Vec6 twist;
  twist << 0.2, -0.1, 0.15, 0.3, -0.2, 0.25;
  const LegVec hold = plant.dynamics().static_forces(start);
  plant.reset(start, twist, hold);
  ref.reset(start, twist, hold);

  double max_dp = 0.0, max_dR = 0.0, max_dv = 0.0, max_dl = 0.0, max_dld = 0.0, max_df = 0.0;
  const LegVec l0 = plant.leg_length();
  for (int n = 0; n < 2000; ++n) {  // 0.2 s, command changing every 1 ms
    if (n % 10 == 0) {
      LegVec cmd;
      for (int i = 0; i < kLegs; ++i)
        cmd[i] = hold[i] + 2e5 * (l0[i] + 0.02 * std::sin(20.0 * plant.time() + i) - plant.leg_length()[i]) -
                 2e4 * plant.leg_velocity()[i];
      plant.set_force_command(cmd);
      ref.set_command(plant.force_command());
    }
    plant.step();
    ref.step();
    const RigidState a = plant.rigid_state(), b = ref.rigid();
    const LegGeometry legs = ref.legs();
    max_dp = std::max(max_dp, (a.p - b.p).cwiseAbs().maxCoeff());
    max_dR = std::max(max_dR, (a.R - b.R).cwiseAbs().maxCoeff());
    max_dv = std::max(max_dv, (a.twist - b.twist).cwiseAbs().maxCoeff());
    max_dl = std::max(max_dl, (plant.leg_length() - legs.length).cwiseAbs().maxCoeff());
    max_dld = std::max(max_dld, (plant.leg_velocity() - jacobian(legs) * b.twist).cwiseAbs().maxCoeff());
    max_df = std::max(max_df, (plant.actuator_force() - ref.force()).cwiseAbs().maxCoeff());
  }
  // Scales: metres, radians (R's entries), m/s and rad/s of order 0.1-1, forces of order 1e4 N.
  EXPECT_LT(max_dp, 1e-12);
  EXPECT_LT(max_dR, 1e-12);
  EXPECT_LT(max_dv, 1e-11);
  EXPECT_LT(max_dl, 1e-12);
  EXPECT_LT(max_dld, 1e-11);
  EXPECT_LT(max_df, 1e-7);
  std::printf("max differences: p %.1e m, R %.1e, twist %.1e, l %.1e m, l_dot %.1e m/s, force %.1e N\n", max_dp,
              max_dR, max_dv, max_dl, max_dld, max_df);
}

}  // namespace
}  // namespace stewart::sim
