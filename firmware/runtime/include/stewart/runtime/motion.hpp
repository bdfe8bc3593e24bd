// Reference shaping for the runtime, allocation-free and noexcept:
//  - MovePath: a synchronised point-to-point move in pose space (all six axes
//    start and arrive together, on a straight line, quintic timing within the
//    velocity and acceleration limits): engage, park, approach.
//  - StopPath: a synchronised stop from a moving reference: every axis
//    decelerates along its current direction so that all reach rest at the
//    same instant, keeping the platform on one path (no twist).
//  - ReferenceLimiter: projects a raw reference (trajectory or host
//    setpoints) into the pose box and the leg-length soft limits, and limits
//    its velocity, acceleration and jerk, counting every intervention.
#pragma once

#include <cstdint>

#include "stewart/model/kinematics.hpp"
#include "stewart/model/platform.hpp"
#include "stewart/runtime/config.hpp"
#include "stewart/trajectory/trajectory.hpp"

namespace stewart::runtime {

using trajectory::PoseSample;

class MovePath {
 public:
  MovePath() = default;
  // From `from` to `to`, peak speed <= v_max and peak acceleration <= a_max on
  // every axis (m and rad alike). Duration 0 when from == to.
  MovePath(const Pose& from, const Pose& to, double v_max, double a_max) noexcept;
  PoseSample sample(double t) const noexcept;
  double duration() const noexcept { return duration_; }

 private:
  Vec6 from_ = Vec6::Zero(), delta_ = Vec6::Zero();
  double duration_ = 0.0;
};

class StopPath {
 public:
  StopPath() = default;
  // Starts at `start` (pose, rate, acc) and decelerates every axis at a rate
  // proportional to its speed, so that all axes stop at the same time; the
  // axis that is fastest decelerates at `decel`.
  StopPath(const PoseSample& start, double decel) noexcept;
  PoseSample sample(double t) const noexcept;
  double duration() const noexcept { return duration_; }

 private:
  Vec6 p0_ = Vec6::Zero(), v0_ = Vec6::Zero();
  double duration_ = 0.0;
};

struct LimiterEvents {
  std::uint64_t pose_clamped = 0;     // cycles the raw pose was outside the pose box
  std::uint64_t legs_projected = 0;   // cycles the reference was projected into the soft leg limits
  std::uint64_t rate_limited = 0;     // cycles velocity, acceleration or jerk limits were active
};

class ReferenceLimiter {
 public:
  ReferenceLimiter(const PlatformDescription& platform, const LimitsConfig& limits, double dt) noexcept;
  // Starts the limiter at rest at `pose` (which must be inside the limits).
  void reset(const Pose& pose) noexcept;
  // One cycle: the limited reference that follows `raw`.
  PoseSample step(const PoseSample& raw) noexcept;
  // `periods` cycles' worth (a late cycle: the loop skipped the deadlines it
  // missed, and the platform moved on meanwhile): the filter is stepped
  // through the skipped periods on `raw` taken back along its own rate and
  // acceleration, then on `raw`, so that the reference keeps to the clock
  // and does not fall behind by a period per deadline skipped. At most
  // kMaxCatchUp periods (a longer stall is the loop watchdog's: a fault).
  static constexpr int kMaxCatchUp = 16;
  PoseSample step(const PoseSample& raw, int periods) noexcept;
  const PoseSample& current() const noexcept { return out_; }
  const LimiterEvents& events() const noexcept { return events_; }
  // True when the pose is inside the box and every leg inside the soft limits.
  bool admissible(const Pose& pose) const noexcept;

 private:
  Geometry geometry_;
  LegLimits legs_;
  LimitsConfig lim_;
  double dt_;
  double omega_ = 40.0;  // bandwidth of the tracking filter [rad/s]
  Vec6 x_ = Vec6::Zero(), v_ = Vec6::Zero(), a_ = Vec6::Zero();
  PoseSample out_;
  LimiterEvents events_;
};

}  // namespace stewart::runtime
