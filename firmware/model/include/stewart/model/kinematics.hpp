// Inverse and forward kinematics of the 6-UPS Stewart platform, and the
// Jacobian. Pure functions of the geometry and the pose: no clock, no HAL, no
// allocation. Leg i runs from base joint b_i (world) to top joint
// a_i = p + R a_i^P; its length is l_i = |a_i - b_i| and its unit vector
// s_i = (a_i - b_i) / l_i.
//
// Velocities: the platform twist is [v; omega] (both world frame), and
// l_dot = J * twist with J's row i = [s_i^T, (R a_i^P x s_i)^T].
#pragma once

#include "stewart/model/platform.hpp"
#include "stewart/model/types.hpp"

namespace stewart {

// Everything inverse kinematics computes at one pose, for reuse by the
// Jacobian, the dynamics and the controllers.
struct LegGeometry {
  LegVec length = LegVec::Zero();                // l_i [m]
  std::array<Vec3, kLegs> unit{};                // s_i
  std::array<Vec3, kLegs> arm{};                 // R a_i^P: platform origin -> top joint, world frame
};

// Core form, on a rotation matrix (used by the plant, which keeps a quaternion).
void inverse_kinematics(const Geometry& g, const Vec3& p, const Mat3& R, LegGeometry& out) noexcept;
// Convenience form on a Pose.
LegGeometry inverse_kinematics(const Geometry& g, const Pose& pose) noexcept;
LegVec leg_lengths(const Geometry& g, const Pose& pose) noexcept;

// Jacobian from the twist [v; omega] to leg rates.
Mat6 jacobian(const LegGeometry& legs) noexcept;

// Jacobian from pose rates (x_dot, y_dot, z_dot, alpha_dot, beta_dot, gamma_dot)
// to leg rates: J * diag(I, E(angles)). This is what forward kinematics iterates on.
Mat6 pose_jacobian(const LegGeometry& legs, const Vec3& angles) noexcept;

// Leg lengths and their first two time derivatives for a pose moving with the
// given pose rates and pose accelerations (derivatives of X, Y, Z, alpha, beta,
// gamma). Used for the controllers' desired q, q_dot, q_ddot.
struct LegMotion {
  LegVec q = LegVec::Zero();
  LegVec qd = LegVec::Zero();
  LegVec qdd = LegVec::Zero();
};
LegMotion leg_motion(const Geometry& g, const Pose& pose, const Vec6& pose_rate,
                     const Vec6& pose_acc) noexcept;

// Same, from the twist and its derivative (world-frame omega and omega_dot).
LegMotion leg_motion_twist(const Geometry& g, const Vec3& p, const Mat3& R, const Vec6& twist,
                           const Vec6& twist_dot) noexcept;

// Converts pose rates / accelerations into the twist and its time derivative.
Vec6 twist_from_pose_rate(const Vec3& angles, const Vec6& pose_rate) noexcept;
Vec6 twist_dot_from_pose_acc(const Vec3& angles, const Vec6& pose_rate, const Vec6& pose_acc) noexcept;

// Forward kinematics: the pose whose leg lengths are `lengths`, by
// Newton-Raphson on the analytic pose Jacobian, started from `guess` (warm
// start: the previous cycle's pose). Never returns a silently wrong pose: a
// result is `ok()` only when the leg-length residual is below tolerance and
// the platform lies above the base plane.
enum class FkStatus : unsigned char {
  kConverged,
  kMaxIterations,  // iteration cap reached before the residual met tolerance
  kSingular,       // the Jacobian could not be inverted (singular configuration)
  kNonFinite,      // an input or an iterate was not finite
  kWrongBranch,    // converged to an assembly mode with the platform below the base
};
const char* to_string(FkStatus s) noexcept;

struct FkOptions {
  int max_iterations = 20;
  double tolerance = 1e-12;    // max |l_i(pose) - lengths_i| [m]
  double max_step = 0.5;       // largest Newton step in any coordinate (m or rad), damps wild guesses
};

struct FkResult {
  Pose pose;
  FkStatus status = FkStatus::kMaxIterations;
  int iterations = 0;
  double residual = 0.0;  // max |l_i(pose) - lengths_i| [m]
  bool ok() const noexcept { return status == FkStatus::kConverged; }
};

FkResult forward_kinematics(const Geometry& g, const LegVec& lengths, const Pose& guess,
                            const FkOptions& opt = {}) noexcept;

}  // namespace stewart
