// The output guard (see output.hpp).
#include "stewart/control/output.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::control {

OutputCheck guard_output(LegVec& force, double limit) noexcept {
  OutputCheck c;
  for (int i = 0; i < kLegs; ++i) {
    if (!std::isfinite(force[i])) {
      c.finite = false;
      c.leg = static_cast<std::int8_t>(i);
      return c;
    }
    if (std::abs(force[i]) > limit) {
      force[i] = std::clamp(force[i], -limit, limit);
      c.clamped = true;
    }
  }
  return c;
}

}  // namespace stewart::control
