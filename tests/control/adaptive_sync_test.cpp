// A-S baseline in closed loop with the full rigid-body model as the plant
// (the model's forward dynamics, true masses): the mass estimate must move
// from [1000, 40, 80] kg toward the true [1216.9, 51.81, 92.11] kg.
#include <gtest/gtest.h>

#include <cmath>

#include "stewart/control/adaptive_sync.hpp"
#include "stewart/model/dynamics.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::control {
namespace {

struct Desired {
  Pose pose;
  Vec6 rate, acc;
};

// A smooth excursion around (0, 0, 3) that excites all three masses.
Desired desired_at(double t) {
  Desired d;
  const double a = 0.1, w = 2.0;
  Vec6 x, xd, xdd;
  x << a * std::sin(w * t), a * std::cos(w * t) - a, 3.0 + a * std::sin(2 * w * t), 0.05 * std::sin(w * t), 0.0, 0.0;
  xd << a * w * std::cos(w * t), -a * w * std::sin(w * t), 2 * a * w * std::cos(2 * w * t),
      0.05 * w * std::cos(w * t), 0.0, 0.0;
  xdd << -a * w * w * std::sin(w * t), -a * w * w * std::cos(w * t), -4 * a * w * w * std::sin(2 * w * t),
      -0.05 * w * w * std::sin(w * t), 0.0, 0.0;
  d.pose = Pose::from_vec(x);
  d.rate = xd;
  d.acc = xdd;
  return d;
}

TEST(AdaptiveSync, MassEstimateMovesTowardTheTrueMasses) {
  const auto pd = stewart::reference_platform();
  const stewart::Dynamics plant(pd.geometry, pd.mass);
  const Vec3 theta_true(pd.mass.platform.mass, pd.mass.upper.mass, pd.mass.lower.mass);
  AsGains g;
  ASSERT_TRUE(validate(g).empty());
  AsController ctl(plant, g);  // Y depends only on geometry and inertia/mass ratios

  const Desired d0 = desired_at(0.0);
  stewart::RigidState s = stewart::rigid_state(d0.pose, stewart::twist_from_pose_rate(d0.pose.angles, d0.rate));
  const double dt = 0.001;
  LegVec applied = LegVec::Zero();
  const double initial_distance = (g.theta0 - theta_true).norm();
  double max_error_late = 0.0;
  for (double t = 0.0; t < 20.0; t += dt) {
    const Desired d = desired_at(t);
    const stewart::LegMotion lm = stewart::leg_motion(pd.geometry, d.pose, d.rate, d.acc);
    LegReference ref{lm.q, lm.qd, lm.qdd};
    stewart::LegGeometry legs;
    stewart::inverse_kinematics(pd.geometry, s.p, s.R, legs);
    LegMeasurement m{legs.length, stewart::jacobian(legs) * s.twist};
    PlatformContext ctx;
    ctx.position = s.p;
    ctx.rotation = s.R;
    ctx.twist = s.twist;
    ctx.twist_ref = stewart::twist_from_pose_rate(d.pose.angles, d.rate);
    ctx.twist_dot_ref = stewart::twist_dot_from_pose_acc(d.pose.angles, d.rate, d.acc);
    const ControlOutput out = ctl.step(m, ref, ctx, dt);
    ASSERT_FALSE(is_fault(out.status)) << to_string(out.status) << " at t = " << t;
    if (t > 15.0) max_error_late = std::max(max_error_late, (ref.q - m.q).cwiseAbs().maxCoeff());

    // Plant: semi-implicit Euler substeps of the model's forward dynamics,
    // with last cycle's force (one-cycle delay).
    constexpr int kSub = 10;
    const double h = dt / kSub;
    for (int k = 0; k < kSub; ++k) {
      const Vec6 acc = plant.forward_dynamics(s, applied);
      s.twist += h * acc;
      s.p += h * s.twist.head<3>();
      const Vec3 wdt = h * s.twist.tail<3>();
      if (wdt.norm() > 0.0) s.R = Eigen::AngleAxisd(wdt.norm(), wdt.normalized()).toRotationMatrix() * s.R;
    }
    applied = out.force;
  }
  const double final_distance = (ctl.theta_hat() - theta_true).norm();
  EXPECT_LT(final_distance, 0.5 * initial_distance)
      << "theta_hat = " << ctl.theta_hat().transpose() << ", true " << theta_true.transpose();
  EXPECT_LT(max_error_late, 5e-3);
  // Bounded: P stays inside its norm bound, θ̂ inside its box.
  EXPECT_LE(ctl.view().p_diag.norm(), g.k0);
  EXPECT_TRUE((ctl.theta_hat().array() >= g.theta_min.array()).all());
  EXPECT_TRUE((ctl.theta_hat().array() <= g.theta_max.array()).all());
}

}  // namespace
}  // namespace stewart::control
