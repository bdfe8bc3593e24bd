// The one guard every force passes right before it leaves for the drives
// (style.md: "every output is checked finite and inside its limit right
// before it leaves the process"): the law's force plus what is fed forward,
// or the hold, clamped to the force limit. A non-finite force is not
// replaced by a number: the step that made it cannot be trusted, and the
// caller stops the drives (the runtime latches controller-fault, and the
// drives hold on their own). Allocation-free, noexcept.
#pragma once

#include <cstdint>

#include "stewart/model/types.hpp"

namespace stewart::control {

struct OutputCheck {
  bool finite = true;     // every force finite (else `leg` is the first that is not, and nothing may be written)
  bool clamped = false;   // at least one force was clamped to the limit
  std::int8_t leg = -1;
};

// Clamps each force of `force` to [-limit, limit] in place.
OutputCheck guard_output(LegVec& force, double limit) noexcept;

}  // namespace stewart::control
