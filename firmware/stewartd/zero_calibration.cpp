#include "zero_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "stewart/model/kinematics.hpp"

namespace stewartd {

namespace {

std::string mm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%+.3f mm", m * 1e3);
  return b;
}

std::string metres(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.7f", m);  // 0.1 um: finer than any encoder of the reference actuator (76 nm)
  return b;
}

}  // namespace

ZeroCalibrationResult calibrate_zero(const std::vector<stewart::hal::Feedback>& window, const ZeroCalibrationInput& in) {
  ZeroCalibrationResult r;
  if (window.empty()) {
    r.refusals.push_back("no feedback was received");
    return r;
  }
  for (int i = 0; i < 6; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    double lo = INFINITY, hi = -INFINITY, sum = 0.0;
    bool ready = true;
    for (const stewart::hal::Feedback& f : window) {
      const stewart::hal::LegFeedback& l = f.leg[ui];
      ready = ready && l.state != stewart::hal::DriveState::kOffline && l.state != stewart::hal::DriveState::kFault &&
              l.link == stewart::hal::LinkFault::kNone && std::isfinite(l.position);
      lo = std::min(lo, l.position);
      hi = std::max(hi, l.position);
      sum += l.position;
    }
    if (!ready) {
      r.refusals.push_back("leg " + std::to_string(i + 1) + ": its drive is offline, in fault or cut off during the window");
      continue;
    }
    if (hi - lo > in.rest_tolerance)
      r.refusals.push_back("leg " + std::to_string(i + 1) + " is not at rest: its position spans " + mm(hi - lo).substr(1) +
                           " over the window (at most " + mm(in.rest_tolerance).substr(1) + ")");
    const double reported = sum / static_cast<double>(window.size());
    r.offset[ui] = in.configured[ui] + (in.reference[ui] - reported);
    r.change[ui] = r.offset[ui] - in.configured[ui];
    if (in.configured_given && std::abs(r.change[ui]) > in.tolerance)
      r.refusals.push_back("leg " + std::to_string(i + 1) + ": the offset moves " + mm(r.change[ui]) + " from the configured " +
                           metres(in.configured[ui]) + " m (at most " + mm(in.tolerance).substr(1) +
                           "): is the platform on its reference, and the right drive on this leg? (--zero-tolerance to accept)");
  }
  std::string z = "zero_offset = [";
  std::string c = "# change from the ";
  c += in.configured_given ? "configured zero_offset:" : "default (hard_min; no zero_offset configured):";
  for (int i = 0; i < 6; ++i) {
    z += (i ? ", " : "") + metres(r.offset[static_cast<std::size_t>(i)]);
    c += (i ? ", " : " ") + mm(r.change[static_cast<std::size_t>(i)]);
  }
  r.toml = "# stewartd --calibrate-zero: " + in.reference_text + ", " + std::to_string(window.size()) +
           " samples per leg\n[can.drive]\n" + z + "]  # [m]\n" + c + "\n";
  r.ok = r.refusals.empty();
  return r;
}

std::optional<std::array<double, 6>> fixture_lengths(const stewart::PlatformDescription& p, const stewart::Vec6& pose, std::string& why) {
  const stewart::LegVec l = stewart::leg_lengths(p.geometry, stewart::Pose::from_vec(pose));
  std::array<double, 6> out{};
  for (int i = 0; i < 6; ++i) {
    if (!(l(i) >= p.limits.hard_min && l(i) <= p.limits.hard_max)) {
      why = "the fixture pose puts leg " + std::to_string(i + 1) + " at " + metres(l(i)) + " m, outside the end stops [" +
            metres(p.limits.hard_min) + ", " + metres(p.limits.hard_max) + "] m";
      return std::nullopt;
    }
    out[static_cast<std::size_t>(i)] = l(i);
  }
  return out;
}

}  // namespace stewartd
