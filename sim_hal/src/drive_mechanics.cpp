#include "stewart/sim/drive_mechanics.hpp"

namespace stewart::sim {

// The first call, and each change of mode: where the hold or the brake begins.
void DriveMechanics::change_mode(Mechanics m, double position, double force_now) noexcept {
  if (mode_ == kNone) {
    mode_ = Mechanics::kBrake;
    if (!seized_) brake_position_ = position;
  }
  if (m != mode_) {
    if (m == Mechanics::kHold) {
      hold_position_ = position;
      hold_force_ = force_now;
    } else if (m == Mechanics::kBrake && !seized_) {
      brake_position_ = position;
    }
    mode_ = m;
  }
  applied_ = seized_ ? Mechanics::kBrake : mode_;
}

void DriveMechanics::seize(double position) noexcept {
  if (seized_) return;
  if (mode_ != Mechanics::kBrake) brake_position_ = position;
  seized_ = true;
  applied_ = Mechanics::kBrake;
}

}  // namespace stewart::sim
