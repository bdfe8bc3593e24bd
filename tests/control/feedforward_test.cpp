// The model-based feedforward of the control step ([controller] feedforward =
// "model"): the law feeds the platform's inverse dynamics of the reference
// forward in place of its own KM q̈d and gravity bias, its preload carries
// only what the model's static forces do not, and the force limit still
// bounds the sum.
#include "stewart/control/step.hpp"

#include <limits>

#include <gtest/gtest.h>

#include "stewart/control/pid.hpp"
#include "stewart/control/proposed.hpp"
#include "stewart/model/dynamics.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::control {
namespace {

struct Fixture {
  PlatformDescription platform = reference_platform();
  Dynamics model{platform.geometry, platform.mass};
  // A reference through neutral with a velocity and an acceleration on every
  // axis, and the legs measured exactly on it (no error, no feedback).
  PlatformReference ref;
  LegReference legs;
  LegMeasurement meas;
  Fixture() {
    ref.pose = platform.neutral;
    ref.pose.position += Vec3(0.02, -0.01, 0.03);
    ref.pose.angles = Vec3(0.02, -0.03, 0.01);
    ref.rate << 0.1, -0.05, 0.2, 0.1, 0.05, -0.08;
    ref.acc << 1.5, -2.0, 3.0, 2.0, -1.0, 1.5;
    const RigidState s = rigid_state(ref.pose, twist_from_pose_rate(ref.pose.angles, ref.rate));
    const LegGeometry g = inverse_kinematics(platform.geometry, ref.pose);
    const Mat6 J = jacobian(g);
    legs.q = g.length;
    legs.qd = J * s.twist;
    // q̈ = J t' + J' t: by a central difference of q' along the motion.
    const double h = 1e-6;
    const auto rate_at = [&](double dt) {
      Pose p = ref.pose;
      p.position += dt * ref.rate.head<3>() + 0.5 * dt * dt * ref.acc.head<3>();
      p.angles += dt * ref.rate.tail<3>() + 0.5 * dt * dt * ref.acc.tail<3>();
      const Vec6 r = ref.rate + dt * ref.acc;
      return LegVec(jacobian(inverse_kinematics(platform.geometry, p)) * twist_from_pose_rate(p.angles, r));
    };
    legs.qdd = (rate_at(h) - rate_at(-h)) / (2.0 * h);
    meas.q = legs.q;
    meas.qd = legs.qd;
  }
  LegVec expected_model() const {
    return model.inverse_dynamics(rigid_state(ref.pose, twist_from_pose_rate(ref.pose.angles, ref.rate)),
                                  twist_dot_from_pose_acc(ref.pose.angles, ref.rate, ref.acc));
  }
};

// On the reference (no error: s = 0, δ = 0, so no feedback term acts), the
// proposed law with the model fed forward and the same law with its own
// feedforward differ by exactly (model force - KM q̈d - the static forces
// the decentralised law's bias was preloaded with): the model replaces KM's
// share of the reference acceleration and the gravity the bias carried.
TEST(ModelFeedforward, ReplacesTheLawsOwnFeedforwardOfTheReference) {
  Fixture f;
  ProposedGains g = proposed_default_gains();
  g.coupling = CouplingMode::kConstant;
  ProposedController with_model(g), decentralised(g);
  ControlStep model_step(with_model, f.platform.geometry, nullptr, &f.model);
  ControlStep own_step(decentralised, f.platform.geometry);
  ASSERT_TRUE(model_step.model_feedforward());
  ASSERT_FALSE(own_step.model_feedforward());
  const LegVec holding = f.model.static_forces(f.ref.pose);
  model_step.preload(holding, f.ref.pose);
  own_step.preload(holding, f.ref.pose);
  EXPECT_LT(with_model.view().bias_hat.cwiseAbs().maxCoeff(), 1e-9) << "the model carries the static load, the bias nothing";
  EXPECT_LT((decentralised.view().bias_hat - holding).cwiseAbs().maxCoeff(), 1e-9);

  const SampleTiming timing;
  const Pose measured = f.ref.pose;
  const ControlOutput a = model_step.run(f.meas, f.legs, measured, f.ref, timing, 1e-3);
  const ControlOutput b = own_step.run(f.meas, f.legs, measured, f.ref, timing, 1e-3);
  ASSERT_FALSE(is_fault(a.status));
  ASSERT_FALSE(is_fault(b.status));
  const LegVec tau_model = f.expected_model();
  // The model's force is kilonewtons and differs from KM q̈d + the static
  // forces by hundreds of newtons on some leg (else the test would prove nothing).
  const LegVec decentralised_share = g.km * f.legs.qdd + holding;
  ASSERT_GT((tau_model - decentralised_share).cwiseAbs().maxCoeff(), 100.0);
  const LegVec diff = a.force - b.force;
  for (int i = 0; i < kLegs; ++i) EXPECT_NEAR(diff[i], tau_model[i] - decentralised_share[i], 1e-6) << "leg " << i + 1;
  EXPECT_LT((with_model.view().feedforward - (tau_model + g.kc * f.legs.qd)).cwiseAbs().maxCoeff(), 1e-6);
}

// A preset whose bias does not adapt (proposed-paper: KG = 300 N, bias_rate
// 0) drops its constant KG under the model, whose gravity is the whole load:
// counted twice it would be a 300 N step per leg at engage.
TEST(ModelFeedforward, APresetsConstantGravityCompensationIsNotCountedTwice) {
  Fixture f;
  const ProposedGains g = proposed_paper_gains();
  ASSERT_EQ(g.bias_rate, 0.0);
  ASSERT_GT(g.kg, 0.0);
  ProposedController with_model(g), decentralised(g);
  ControlStep model_step(with_model, f.platform.geometry, nullptr, &f.model);
  ControlStep own_step(decentralised, f.platform.geometry);
  const LegVec holding = f.model.static_forces(f.ref.pose);
  model_step.preload(holding, f.ref.pose);  // ignored: the bias does not adapt
  own_step.preload(holding, f.ref.pose);
  const ControlOutput a = model_step.run(f.meas, f.legs, f.ref.pose, f.ref, SampleTiming{}, 1e-3);
  const ControlOutput b = own_step.run(f.meas, f.legs, f.ref.pose, f.ref, SampleTiming{}, 1e-3);
  ASSERT_FALSE(is_fault(a.status));
  ASSERT_FALSE(is_fault(b.status));
  // On the reference both laws' feedback is zero; the difference is the model
  // force less the decentralised feedforward's KM w (w = q̈d there, with the
  // length-normalised coupling's c's terms on the exact reference) and KG.
  const LegVec diff = a.force - b.force;
  const LegVec expected = f.expected_model() - g.km * decentralised.view().ff_acc - LegVec::Constant(g.kg);
  for (int i = 0; i < kLegs; ++i) EXPECT_NEAR(diff[i], expected[i], 1e-6) << "leg " << i + 1;
}

// A law without a feedforward of its own (PID) adds the model's force, and
// its integrator is preloaded with what the model does not carry.
TEST(ModelFeedforward, PidAddsTheModelForceInsideItsLimit) {
  Fixture f;
  PidGains g;
  PidController pid(g);
  ControlStep step(pid, f.platform.geometry, nullptr, &f.model);
  step.preload(f.model.static_forces(f.ref.pose), f.ref.pose);
  const ControlOutput out = step.run(f.meas, f.legs, f.ref.pose, f.ref, SampleTiming{}, 1e-3);
  ASSERT_FALSE(is_fault(out.status));
  const LegVec tau_model = f.expected_model();
  for (int i = 0; i < kLegs; ++i) EXPECT_NEAR(out.force[i], tau_model[i], 1e-6) << "leg " << i + 1;

  // The force limit bounds the sum, not only the feedback.
  PidGains tight = g;
  tight.force_max = 0.5 * tau_model.cwiseAbs().maxCoeff();
  PidController limited(tight);
  ControlStep limited_step(limited, f.platform.geometry, nullptr, &f.model);
  limited_step.preload(f.model.static_forces(f.ref.pose), f.ref.pose);
  const ControlOutput c = limited_step.run(f.meas, f.legs, f.ref.pose, f.ref, SampleTiming{}, 1e-3);
  EXPECT_EQ(c.status, ControlStatus::kSaturated);
  EXPECT_LE(c.force.cwiseAbs().maxCoeff(), tight.force_max);
}

// A non-finite model force (a reference the model cannot evaluate) is a
// fault of the step, as a non-finite reference is: zero force, named.
TEST(ModelFeedforward, ANonFiniteModelForceIsAnInputFault) {
  Fixture f;
  ProposedController law(proposed_default_gains());
  LegReference legs = f.legs;
  legs.model_force = true;
  legs.force[2] = std::numeric_limits<double>::quiet_NaN();
  const ControlOutput out = law.step(f.meas, legs, 1e-3);
  EXPECT_EQ(out.status, ControlStatus::kFaultNonFiniteInput);
  EXPECT_EQ(out.leg, 2);
  EXPECT_EQ(out.force, LegVec::Zero());
}

}  // namespace
}  // namespace stewart::control
