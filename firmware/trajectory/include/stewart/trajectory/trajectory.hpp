// The reference-trajectory interface: at time t, the desired platform pose and
// its first and second time derivatives. sample() runs every control cycle, so
// implementations are pure, noexcept and never allocate; everything that can
// fail or allocate (parsing, validation) happens when a trajectory is built.
//
// Pose rates and accelerations are the time derivatives of the six pose
// coordinates (X, Y, Z, alpha, beta, gamma) -- not the twist. leg_motion()
// turns them into desired leg lengths, velocities and accelerations.
#pragma once

#include "stewart/model/kinematics.hpp"
#include "stewart/model/platform.hpp"
#include "stewart/model/types.hpp"

namespace stewart::trajectory {

struct PoseSample {
  Pose pose;                   // X, Y, Z [m]; alpha, beta, gamma [rad]
  Vec6 rate = Vec6::Zero();    // d/dt of (X, Y, Z, alpha, beta, gamma) [m/s, rad/s]
  Vec6 acc = Vec6::Zero();     // d2/dt2 of the same [m/s^2, rad/s^2]
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;

  // Desired pose and derivatives at trajectory time t [s] (t = 0 is the start
  // of the run). Defined for every finite t; what happens outside
  // [0, duration()] is documented by each implementation.
  virtual PoseSample sample(double t) const noexcept = 0;

  // Length of the run this trajectory describes [s]. A runner stops, or holds
  // the last pose, after it.
  virtual double duration() const noexcept = 0;

 protected:
  Trajectory() = default;
  Trajectory(const Trajectory&) = default;
  Trajectory& operator=(const Trajectory&) = default;
  Trajectory(Trajectory&&) = default;
  Trajectory& operator=(Trajectory&&) = default;
};

// Desired q, q_dot, q_ddot of every leg for one sample (inverse kinematics and
// its first two time derivatives).
LegMotion desired_leg_motion(const Geometry& g, const PoseSample& s) noexcept;

// Leg-length extremes of a trajectory sampled on a grid, and the first grid
// point where a leg leaves [limits.soft_min, limits.soft_max]. For tools and
// configure-time checks; allocation-free but not meant for the cyclic path.
struct ReachReport {
  bool within_limits = true;
  double min_length = 0.0;   // [m], over all legs and samples
  double max_length = 0.0;   // [m]
  int min_leg = 0;           // leg (1..6) and time [s] of each extreme
  double min_time = 0.0;
  int max_leg = 0;
  double max_time = 0.0;
  // First violation (valid when !within_limits).
  int violation_leg = 0;           // 1..6
  double violation_time = 0.0;     // [s]
  double violation_length = 0.0;   // [m]
  double violated_limit = 0.0;     // the soft limit it crossed [m]
};

// Samples t_begin, t_begin + dt, ..., and always t_end itself.
ReachReport check_reach(const Trajectory& traj, const Geometry& g, const LegLimits& limits,
                        double t_begin, double t_end, double dt) noexcept;

}  // namespace stewart::trajectory
