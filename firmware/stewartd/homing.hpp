// stewartd --home: CiA 402 homing (mode 6) for drives whose encoders do not
// know where the leg is at power-on (incremental ones). A parallel mechanism
// cannot home one leg at a time: the six drives home together, each at the
// same speed in its own loop, each limited to a low force, while this
// monitor watches what they report every cycle and stops them all (quick
// stop) the moment one goes wrong:
//   - a drive reports a homing error (statusword bit 13) or leaves
//     "operation enabled";
//   - the legs still homing move apart by more than `spread` (one is stalled
//     at its force limit or held: the platform would be twisted);
//   - a leg travels more than `travel`, or homing takes longer than `timeout`.
// Homed: every drive reports "homing attained" (bit 12) and reads its
// home_length there (the drive took 0x607C). Pure; start-up code.
#pragma once

#include <array>
#include <string>

#include "stewart/hal/actuators.hpp"

namespace stewartd {

struct HomingInput {
  std::array<double, 6> home_length{};  // [m] each leg's length at its home position
  double spread = 0.01;                 // [m]
  double travel = 0.5;                  // [m]
  double timeout = 60.0;                // [s]
  double home_tolerance = 1e-3;         // [m] a homed leg reads its home_length within this
};

enum class HomingVerdict { kRunning, kHomed, kFailed };

class HomingMonitor {
 public:
  explicit HomingMonitor(const HomingInput& in) : in_(in) {}
  // One cycle's feedback, `t` [s] after homing was started.
  HomingVerdict update(const stewart::hal::Feedback& fb, double t);
  // kFailed: why, one line naming the leg(s).
  const std::string& why() const noexcept { return why_; }
  // [m] each leg's travel from where homing started, summed sample to sample
  // until it was homed (its position then jumps to its home_length).
  double travel(int leg) const noexcept { return travel_[static_cast<std::size_t>(leg)]; }
  double position(int leg) const noexcept { return last_[static_cast<std::size_t>(leg)]; }
  bool homed(int leg) const noexcept { return homed_[static_cast<std::size_t>(leg)]; }
  double homed_at(int leg) const noexcept { return homed_at_[static_cast<std::size_t>(leg)]; }

 private:
  HomingVerdict fail(std::string why);
  HomingInput in_;
  bool started_ = false;
  std::array<double, 6> last_{}, travel_{}, homed_at_{};
  std::array<bool, 6> homed_{};
  std::string why_;
};

}  // namespace stewartd
