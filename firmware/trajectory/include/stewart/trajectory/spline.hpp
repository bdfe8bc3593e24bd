// A trajectory through sampled poses: one cubic spline per pose coordinate
// (C2: position, rate and acceleration continuous inside the samples' span).
// Built once (allocates), sampled allocation-free: a binary search for the
// segment and one cubic evaluation per coordinate.
//
// Before the first sample time and after the last, sample() holds the end pose
// with zero rate and acceleration. Only with SplineEnd::kClampedRest is the
// rate continuous there too; with the other end conditions it steps to zero.
//
// Angles are interpolated componentwise, so the samples must not wrap (no
// jump of 2 pi between rows).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "stewart/trajectory/trajectory.hpp"

namespace stewart::trajectory {

enum class SplineEnd : unsigned char {
  // Third derivative continuous at the second and the second-to-last sample:
  // reproduces any cubic exactly; the most faithful to the data. (3 samples:
  // the parabola through them; 2 samples: the line.)
  kNotAKnot,
  // Zero second derivative at both ends: reproduces a line exactly.
  kNatural,
  // Zero first derivative at both ends: starts and ends at rest, so the rate is
  // continuous into the holds before and after. Bends the data near the ends
  // if the file starts or ends moving.
  kClampedRest,
};
const char* to_string(SplineEnd e) noexcept;

class SplineTrajectory final : public Trajectory {
 public:
  // times strictly increasing, all values finite, at least 2 samples, as many
  // poses as times (pose vector: X, Y, Z, alpha, beta, gamma). Returns nullopt
  // if these do not hold (the CSV loader checks them first, with line numbers).
  static std::optional<SplineTrajectory> build(std::span<const double> times,
                                               std::span<const Vec6> poses,
                                               SplineEnd end = SplineEnd::kNotAKnot);

  PoseSample sample(double t) const noexcept override;
  // The last sample time. The first one, start_time(), may be > 0: the run
  // then holds the first pose until it.
  double duration() const noexcept override { return times_.back(); }
  double start_time() const noexcept { return times_.front(); }

  std::size_t size() const noexcept { return times_.size(); }
  SplineEnd end_condition() const noexcept { return end_; }
  const std::vector<double>& times() const noexcept { return times_; }
  const std::vector<Vec6>& poses() const noexcept { return values_; }

 private:
  SplineTrajectory() = default;
  std::vector<double> times_;
  std::vector<Vec6> values_;   // sample poses
  std::vector<Vec6> moments_;  // second derivatives at the samples
  SplineEnd end_ = SplineEnd::kNotAKnot;
};

}  // namespace stewart::trajectory
