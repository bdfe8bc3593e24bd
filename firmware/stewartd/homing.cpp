#include "homing.hpp"

#include <cmath>
#include <cstdio>

#include "stewart/canopen/cia402.hpp"

namespace stewartd {

namespace {
std::string mm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f mm", m * 1e3);
  return b;
}
std::string hex4(unsigned v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04X", v);
  return b;
}
}  // namespace

HomingVerdict HomingMonitor::fail(std::string why) {
  why_ = std::move(why);
  return HomingVerdict::kFailed;
}

HomingVerdict HomingMonitor::update(const stewart::hal::Feedback& fb, double t) {
  namespace sw = stewart::canopen::statusword;
  std::array<double, 6> prev = last_;
  for (int i = 0; i < 6; ++i) last_[static_cast<std::size_t>(i)] = fb.leg[static_cast<std::size_t>(i)].position;
  if (!started_) {
    started_ = true;
    prev = last_;
  }
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const stewart::hal::LegFeedback& f = fb.leg[k];
    const std::string leg = "leg " + std::to_string(i + 1);
    if (f.state != stewart::hal::DriveState::kEnabled)
      return fail(leg + " left operation enabled while homing (" + stewart::hal::to_string(f.state) + ", statusword " + hex4(f.drive_status) + ")");
    if ((f.drive_status & sw::kHomingError) != 0)
      return fail(leg + ": the drive reports a homing error (statusword " + hex4(f.drive_status) + ", bit 13) after " +
                  mm(travel(i)) + ": it could not follow at homing_force, or found no home switch within its travel");
    if (homed_[k]) continue;
    if ((f.drive_status & sw::kHomingAttained) != 0) {
      homed_[k] = true;  // (this sample's position is the home one: not travel)
      homed_at_[k] = t;
    } else {
      travel_[k] += last_[k] - prev[k];
    }
  }
  // The legs still on their way move together, or the platform twists.
  int lo = -1, hi = -1;
  for (int i = 0; i < 6; ++i) {
    if (homed_[static_cast<std::size_t>(i)]) continue;
    if (lo < 0 || travel(i) < travel(lo)) lo = i;
    if (hi < 0 || travel(i) > travel(hi)) hi = i;
  }
  if (lo >= 0 && travel(hi) - travel(lo) > in_.spread)
    return fail("legs " + std::to_string(lo + 1) + " and " + std::to_string(hi + 1) + " moved apart while homing (" + mm(travel(lo)) +
                " and " + mm(travel(hi)) + "; homing_spread " + mm(in_.spread) + "): one is stalled at homing_force or held");
  for (int i = 0; i < 6; ++i)
    if (std::abs(travel(i)) > in_.travel)
      return fail("leg " + std::to_string(i + 1) + " travelled " + mm(travel(i)) + " without finding its home position (at most " +
                  mm(in_.travel) + ")");
  bool all = true;
  for (bool h : homed_) all = all && h;
  if (!all) {
    if (t > in_.timeout) {
      std::string legs;
      for (int i = 0; i < 6; ++i)
        if (!homed_[static_cast<std::size_t>(i)]) legs += (legs.empty() ? "" : ", ") + std::to_string(i + 1);
      char b[64];
      std::snprintf(b, sizeof b, "%.1f s", in_.timeout);
      return fail("not homed within " + std::string(b) + " (homing_timeout): leg(s) " + legs);
    }
    return HomingVerdict::kRunning;
  }
  // Homed: each drive took its home offset (0x607C).
  for (int i = 0; i < 6; ++i) {
    const double want = in_.home_length[static_cast<std::size_t>(i)];
    if (std::abs(position(i) - want) > in_.home_tolerance) {
      char b[200];
      std::snprintf(b, sizeof b, "leg %d reports homing attained but reads %.4f m, not its home_length %.4f m (did the drive take 0x607C?)",
                    i + 1, position(i), want);
      return fail(b);
    }
  }
  return HomingVerdict::kHomed;
}

}  // namespace stewartd
