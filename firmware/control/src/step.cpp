// The control step (see step.hpp).
#include "stewart/control/step.hpp"

#include <Eigen/LU>

namespace stewart::control {

ControlOutput ControlStep::run(const LegMeasurement& m, const LegReference& ref_in, const Pose& measured,
                               const PlatformReference& platform, const SampleTiming& timing, double dt) noexcept {
  ControlOutput out;
  const bool context = law_.requires_platform_context();
  Vec6 twist_ref = Vec6::Zero(), twist_dot_ref = Vec6::Zero();
  if (context || feedforward_ != nullptr || (friction_ != nullptr && friction_->payload().adapts())) {
    twist_ref = twist_from_pose_rate(platform.pose.angles, platform.rate);
    twist_dot_ref = twist_dot_from_pose_acc(platform.pose.angles, platform.rate, platform.acc);
  }
  LegReference ref = ref_in;
  if (feedforward_ != nullptr) {
    ref.force = model_force(rigid_state(platform.pose, twist_ref), twist_dot_ref);
    ref.model_force = true;
  }
  if (context) {
    PlatformContext ctx;
    const LegGeometry legs = inverse_kinematics(geometry_, measured);
    ctx.position = measured.position;
    ctx.rotation = rotation_from_angles(measured.angles);
    ctx.twist = jacobian(legs).partialPivLu().solve(m.qd);
    ctx.twist_ref = twist_ref;
    ctx.twist_dot_ref = twist_dot_ref;
    out = law_.step(m, ref, ctx, dt);
  } else {
    out = law_.step(m, ref, dt);
  }
  if (is_fault(out.status) || friction_ == nullptr) return out;
  friction_->identify(measured, m.qd, timing.age_cycles, timing.fresh, ref.qdd, twist_dot_ref, timing.learn, timing.learn_payload, dt);
  friction_->payload().advance(dt);
  out.force += friction_->feedforward(ref.qd);
  return out;
}

LegVec ControlStep::model_force(const RigidState& s, const Vec6& twist_dot) noexcept {
  if (friction_ == nullptr || !friction_->payload().adapts()) return feedforward_->inverse_dynamics(s, twist_dot);
  // The model exactly, with the identified platform body (its inertia about
  // the COM scaled with its mass).
  const PayloadEstimator& p = friction_->payload();
  const RigidBodyProps& nominal = feedforward_->mass().platform;
  RigidBodyProps fed = nominal;
  fed.mass = p.fed_forward();
  fed.inertia = nominal.inertia * (fed.mass / nominal.mass);
  fed.com = p.fed_com();
  fed_model_.set_platform(fed);
  return fed_model_.inverse_dynamics(s, twist_dot);
}

void ControlStep::preload(const LegVec& holding, const Pose& pose) noexcept {
  law_.preload(feedforward_ != nullptr ? LegVec(holding - model_force(rigid_state(pose), Vec6::Zero())) : holding);
}

LegVec ControlStep::static_forces(const Pose& pose) noexcept { return model_force(rigid_state(pose), Vec6::Zero()); }

void ControlStep::restart_identification() noexcept {
  if (friction_ != nullptr) friction_->payload().restart();
}

}  // namespace stewart::control
