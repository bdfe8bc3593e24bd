// The control step (see step.hpp).
#include "stewart/control/step.hpp"

#include <Eigen/LU>

namespace stewart::control {

ControlOutput ControlStep::run(const LegMeasurement& m, const LegReference& ref, const Pose& measured,
                               const PlatformReference& platform, const SampleTiming& timing, double dt) noexcept {
  ControlOutput out;
  if (law_.requires_platform_context()) {
    PlatformContext ctx;
    const LegGeometry legs = inverse_kinematics(geometry_, measured);
    ctx.position = measured.position;
    ctx.rotation = rotation_from_angles(measured.angles);
    ctx.twist = jacobian(legs).partialPivLu().solve(m.qd);
    ctx.twist_ref = twist_from_pose_rate(platform.pose.angles, platform.rate);
    ctx.twist_dot_ref = twist_dot_from_pose_acc(platform.pose.angles, platform.rate, platform.acc);
    out = law_.step(m, ref, ctx, dt);
  } else {
    out = law_.step(m, ref, dt);
  }
  if (is_fault(out.status) || friction_ == nullptr) return out;
  friction_->identify(measured, m.qd, timing.age_cycles, timing.fresh, ref.qdd, timing.learn, dt);
  out.force += friction_->feedforward(ref.qd);
  return out;
}

}  // namespace stewart::control
