// The desired trajectory of the paper's Section 4, eqs. (30)-(34) as
// ../shared/docs/paper-notes.md (beside this repository) reads them (t in s, X, Y, Z in m, alpha in rad):
//
//   X(t) = 0.1 (t <= 1), 0.2t - 0.1 (1..2), 0.3 (2..3), -0.2t + 0.9 (3..4), 0.1 (t >= 4)
//   Y(t) = 0.1 (t <= 2), 0.2t - 0.3 (2..3), 0.3 (3..4), -0.2t + 1.1 (4..5), 0.1 (t >= 5)
//   Z(t) = 0.5t + 2.5 (t <= 1), 3 (t >= 1)
//   alpha(t) = 0 (t <= 1), 0.025t - 0.025 (1..5), 0.1 (t >= 5)
//   beta = gamma = 0
//
// Every coordinate is piecewise linear, so its corners are velocity steps and
// the true acceleration is a Dirac there. Two ways to form the reference
// derivatives (CornerBlend):
//  - kNone (default, paper-faithful): the exact piecewise derivatives. At a
//    corner the rate is the one of the segment that starts there (right
//    limit); the acceleration is zero everywhere, the Diracs are dropped.
//  - kC1 / kC2: each corner is blended over a window of `window` seconds
//    centred on it, so the velocity is continuous and the acceleration finite.
//    kC1: constant acceleration dv/window inside the window (position C1,
//    acceleration a box). kC2: velocity follows a cubic smoothstep, the
//    acceleration is a continuous bump of peak 1.5 dv/window (position C2).
//    Outside the windows the position is exactly the paper's; inside, it
//    differs by at most |dv| window / 8 (kC1) or 3 |dv| window / 32 (kC2),
//    dv being that corner's velocity step (largest: 0.5 m/s, Z at t = 1).
//
// Z starts with a velocity (0.5 m/s at t = 0): the trajectory is not at rest at
// its start, and no blend changes that. For t < 0, sample() returns the pose
// of t = 0 with zero rate and acceleration (held before the run). After t = 5
// every coordinate is constant, so t > duration() holds the final pose.
#pragma once

#include <array>

#include "stewart/trajectory/trajectory.hpp"

namespace stewart::trajectory {

enum class CornerBlend : unsigned char { kNone, kC1, kC2 };
const char* to_string(CornerBlend b) noexcept;

struct PaperTrajectoryOptions {
  CornerBlend blend = CornerBlend::kNone;
  // Blend window [s], centred on each corner. Corners of one coordinate are
  // 1 s apart, so the window is clamped to [0, 1]; 0 means no blending.
  double window = 0.1;
  double duration = 10.0;  // [s], Section 4 runs 10 s
};

class PaperTrajectory final : public Trajectory {
 public:
  explicit PaperTrajectory(const PaperTrajectoryOptions& opt = {}) noexcept;

  PoseSample sample(double t) const noexcept override;
  double duration() const noexcept override { return duration_; }

  CornerBlend blend() const noexcept { return blend_; }
  double window() const noexcept { return window_; }  // after clamping

  // One coordinate as value at t = 0, slope for t < first corner, and
  // (time, slope change) per corner. Public so tests and tools can list the
  // corners; the values are the formulas above.
  struct Corner {
    double time = 0.0;         // [s]
    double slope_change = 0.0; // velocity step [unit/s]
  };
  struct Channel {
    double value0 = 0.0;
    double slope0 = 0.0;
    int corners = 0;
    std::array<Corner, 4> corner{};
  };
  // Channels in pose order X, Y, Z, alpha, beta, gamma.
  static const std::array<Channel, 6>& channels() noexcept;

 private:
  CornerBlend blend_;
  double window_;
  double duration_;
};

}  // namespace stewart::trajectory
