#include "stewart/sim/drive_mechanics.hpp"

#include <algorithm>

namespace stewart::sim {

double DriveMechanics::force(Mechanics m, double command, const LegSample& s) noexcept {
  if (!started_) {
    started_ = true;
    mode_ = Mechanics::kBrake;
    if (!seized_) brake_position_ = s.position;
  }
  if (m != mode_) {
    if (m == Mechanics::kHold) {
      hold_position_ = s.position;
      hold_force_ = s.force;
    } else if (m == Mechanics::kBrake && !seized_) {
      brake_position_ = s.position;
    }
    mode_ = m;
  }
  switch (seized_ ? Mechanics::kBrake : m) {
    case Mechanics::kTorque: return command;
    case Mechanics::kHold: return hold_force_ + kHoldStiffness * (hold_position_ - s.position) - kHoldDamping * s.velocity;
    case Mechanics::kBrake: break;
  }
  return std::clamp(kBrakeStiffness * (brake_position_ - s.position) - kBrakeDamping * s.velocity, -brake_capacity_,
                    brake_capacity_);
}

void DriveMechanics::seize(double position) noexcept {
  if (seized_) return;
  if (!started_ || mode_ != Mechanics::kBrake) brake_position_ = position;
  seized_ = true;
}

}  // namespace stewart::sim
