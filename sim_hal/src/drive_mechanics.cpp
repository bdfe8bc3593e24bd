#include "stewart/sim/drive_mechanics.hpp"

namespace stewart::sim {

// The first call, and each change of mode: where the hold or the brake begins.
void DriveMechanics::change_mode(Mechanics m, const LegSample& s) noexcept {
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
}

void DriveMechanics::seize(double position) noexcept {
  if (seized_) return;
  if (!started_ || mode_ != Mechanics::kBrake) brake_position_ = position;
  seized_ = true;
}

}  // namespace stewart::sim
