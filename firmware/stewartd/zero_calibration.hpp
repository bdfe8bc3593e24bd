// stewartd --calibrate-zero: each leg's [can.drive] zero_offset (the leg
// length at position count 0) from the positions absolute encoders report
// with the platform at rest on a mechanical reference: every leg on its
// lower end stop (legs.hard_min), or a fixture holding a known pose. Never
// the park pose: park is wherever the brakes held, which calibrates nothing.
//
// The drives are booted and never enabled; the platform does not move. What
// is computed: offset_i = configured_i + (reference_i - reported_i), since a
// drive reports configured_i + counts_i / counts_per_metre. Start-up code.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "stewart/hal/actuators.hpp"
#include "stewart/model/platform.hpp"

namespace stewartd {

struct ZeroCalibrationInput {
  std::array<double, 6> reference{};   // [m] each leg's true length (hard_min, or the fixture pose's)
  std::string reference_text;          // "every leg on its lower end stop (legs.hard_min = 2.4 m)"
  std::array<double, 6> configured{};  // [m] zero_offset the drives were booted with
  bool configured_given = false;       // false: a default (hard_min), so no previous calibration to compare
  double tolerance = 0.005;            // [m] largest change from a given zero_offset accepted
  double rest_tolerance = 1e-4;        // [m] largest spread of a leg's position over the window
};

struct ZeroCalibrationResult {
  bool ok = false;
  std::array<double, 6> offset{};
  std::array<double, 6> change{};   // offset - configured
  std::vector<std::string> refusals;  // one line per reason (not at rest, a change too large, a drive not ready)
  std::string toml;                 // the lines to paste into [can.drive] (also when refused, for the record)
};

// From the feedback of a window of idle cycles (every sample of every leg).
ZeroCalibrationResult calibrate_zero(const std::vector<stewart::hal::Feedback>& window, const ZeroCalibrationInput& in);

// The reference lengths of a fixture pose, or nullopt with `why` when the
// pose puts a leg outside [hard_min, hard_max].
std::optional<std::array<double, 6>> fixture_lengths(const stewart::PlatformDescription& p, const stewart::Vec6& pose, std::string& why);

}  // namespace stewartd
