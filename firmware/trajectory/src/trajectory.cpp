// Helpers shared by every trajectory: desired leg motion and the reach check.
#include "stewart/trajectory/trajectory.hpp"

#include <cmath>

namespace stewart::trajectory {

LegMotion desired_leg_motion(const Geometry& g, const PoseSample& s) noexcept {
  return leg_motion(g, s.pose, s.rate, s.acc);
}

namespace {

void account(ReachReport& r, bool first, const LegVec& l, double t, const LegLimits& limits) {
  for (int i = 0; i < kLegs; ++i) {
    const double li = l[i];
    if (first && i == 0) {
      r.min_length = r.max_length = li;
      r.min_leg = r.max_leg = 1;
      r.min_time = r.max_time = t;
    }
    if (li < r.min_length) {
      r.min_length = li;
      r.min_leg = i + 1;
      r.min_time = t;
    }
    if (li > r.max_length) {
      r.max_length = li;
      r.max_leg = i + 1;
      r.max_time = t;
    }
    // NaN fails both comparisons, so test for "inside" and flag everything else.
    const bool inside = li >= limits.soft_min && li <= limits.soft_max;
    if (!inside && r.within_limits) {
      r.within_limits = false;
      r.violation_leg = i + 1;
      r.violation_time = t;
      r.violation_length = li;
      r.violated_limit = li < limits.soft_min ? limits.soft_min : limits.soft_max;
    }
  }
}

}  // namespace

ReachReport check_reach(const Trajectory& traj, const Geometry& g, const LegLimits& limits,
                        double t_begin, double t_end, double dt) noexcept {
  ReachReport r;
  if (!(dt > 0.0) || !(t_end >= t_begin)) {
    r.within_limits = false;
    return r;
  }
  // Times come from an index, not an accumulated sum, so a long run does not drift.
  const auto steps = static_cast<long>(std::floor((t_end - t_begin) / dt));
  bool first = true;
  for (long k = 0; k <= steps; ++k) {
    const double t = t_begin + static_cast<double>(k) * dt;
    account(r, first, leg_lengths(g, traj.sample(t).pose), t, limits);
    first = false;
  }
  account(r, first, leg_lengths(g, traj.sample(t_end).pose), t_end, limits);
  return r;
}

}  // namespace stewart::trajectory
