// Fixed-size types shared by the model, the controllers and the HAL.
//
// Units are SI throughout (m, rad, s, kg, N). Orientation convention, used
// everywhere in the project: the pose angles (alpha, beta, gamma) are rotations
// about the world X, Y and Z axes, composed as R = Rz(gamma) * Ry(beta) * Rx(alpha).
// Angular velocities (omega) are expressed in the world frame.
#pragma once

#include <array>
#include <cstddef>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stewart/common/legs.hpp"

namespace stewart {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;
using Mat64 = Eigen::Matrix<double, 6, 4>;
using Quat = Eigen::Quaterniond;

// One value per leg, leg i at index i-1.
using LegVec = Vec6;

// Platform pose: position of the platform origin in the world frame and the
// X-Y-Z fixed-axis angles (see the convention above).
struct Pose {
  Vec3 position = Vec3::Zero();
  Vec3 angles = Vec3::Zero();  // alpha, beta, gamma [rad]

  static Pose from_vec(const Vec6& x) { return Pose{x.head<3>(), x.tail<3>()}; }
  Vec6 as_vec() const {
    Vec6 x;
    x << position, angles;
    return x;
  }
};

// R = Rz(gamma) Ry(beta) Rx(alpha).
Mat3 rotation_from_angles(const Vec3& angles) noexcept;

// Inverse of rotation_from_angles, with beta in [-pi/2, pi/2].
Vec3 angles_from_rotation(const Mat3& R) noexcept;

// E(angles): omega = E * d/dt(alpha, beta, gamma). Columns are the world-frame
// axes of the three elementary rotations.
Mat3 euler_rate_matrix(const Vec3& angles) noexcept;

// d/dt E * angle_rates, the term that turns angle accelerations into omega_dot:
// omega_dot = E * angle_acc + euler_rate_matrix_dot_times(angles, angle_rates).
Vec3 euler_rate_matrix_dot_times(const Vec3& angles, const Vec3& angle_rates) noexcept;

// Cyclic neighbours of a per-leg vector: next_leg(x)[i] = x[i+1] (leg 7 is
// leg 1), prev_leg(x)[i] = x[i-1] (leg 0 is leg 6) -- the nearest-neighbour
// coupling of the synchronised controllers.
inline LegVec next_leg(const LegVec& x) noexcept {
  LegVec y;
  for (int i = 0; i < kLegs; ++i) y[i] = x[(i + 1) % kLegs];
  return y;
}
inline LegVec prev_leg(const LegVec& x) noexcept {
  LegVec y;
  for (int i = 0; i < kLegs; ++i) y[i] = x[(i + kLegs - 1) % kLegs];
  return y;
}

// Skew-symmetric cross-product matrix: skew(a) * b == a.cross(b).
inline Mat3 skew(const Vec3& a) noexcept {
  Mat3 S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

}  // namespace stewart
