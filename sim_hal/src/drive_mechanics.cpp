#include "stewart/sim/drive_mechanics.hpp"

namespace stewart::sim {

// The first call, and each change of mode: where the hold or the brake
// begins. Before the first call the brake holds (at rest on its brakes).
void DriveMechanics::change_mode(Mechanics m, double position, double velocity, double force_now, double now) noexcept {
  if (mode_ == kNone) {
    // At start the leg rests on its brake, which carries the force the leg
    // has now (the plant at rest: its static load): the brake's spring is
    // already deflected by it, so a platform parked at rest stays at rest.
    mode_ = Mechanics::kBrake;
    if (!seized_) brake_position_ = position + std::clamp(force_now, -brake_capacity_, brake_capacity_) / kBrakeStiffness;
  }
  if (m != mode_) {
    if (m == Mechanics::kHold) {
      hold_position_ = position;
      hold_force_ = force_now;
      hold_speed_ = quick_stop_deceleration_ > 0.0 && mode_ == Mechanics::kTorque ? velocity : 0.0;
      hold_since_ = now;
      closing_ = false;  // powered again: the brake is released
    } else if (m == Mechanics::kTorque) {
      closing_ = false;
    } else if (!lets_go(mode_)) {
      // The drive lets go now: the brake begins to close.
      if (brake_engage_delay_ > 0.0 && !seized_) {
        closing_ = true;
        brake_closes_at_ = now + brake_engage_delay_;
        // A disabled drive holds where the disable found it, on top of the force it had.
        hold_position_ = position;
        hold_force_ = force_now;
        hold_speed_ = 0.0;
      } else if (!seized_) {
        brake_position_ = position;
      }
    }
    // (kBrake <-> kOff while closing: the drive's power stage went off
    // during its brake sequence, or the other way: the brake still closes
    // when it was going to.)
    mode_ = m;
  }
  if (seized_)
    applied_ = Mechanics::kBrake;
  else if (closing_)
    applied_ = mode_ == Mechanics::kOff ? Mechanics::kOff : Mechanics::kHold;
  else
    applied_ = lets_go(mode_) ? Mechanics::kBrake : mode_;
}

void DriveMechanics::seize(double position) noexcept {
  if (seized_) return;
  if (!lets_go(mode_) || closing_) brake_position_ = position;
  seized_ = true;
  closing_ = false;
  applied_ = Mechanics::kBrake;
}

}  // namespace stewart::sim
