// On-board motion cueing: the classical washout of Reid & Nahon (UTIAS
// reports 296/307/319; Nahon & Reid, J. Guidance 13(2), 1990). A host in MDA
// mode sends what the vehicle's occupant would feel -- the specific force f
// and the angular rate omega, both in the vehicle's axes (x forward, y left,
// z up: at rest f = (0, 0, +g)) -- and the washout turns them into a pose of
// the platform about its neutral pose that presents as much of them as the
// platform's travel allows:
//
//   translational channel (per axis x, y, z): the scaled specific force less
//     gravity, rotated into the platform's world frame by the platform's
//     attitude, through a third-order high-pass
//         X(s) / a(s) = s / ((s^2 + 2 zeta wn s + wn^2) (s + wb)),
//     i.e. the second-order high-pass on the acceleration, integrated twice,
//     with a first-order break wb: a sustained acceleration returns the
//     translation to neutral;
//   tilt coordination (x, y): the low-frequency part of the specific force
//     (second-order low-pass wn, zeta) presented by tilting the platform so
//     that gravity gives it: pitch beta = -asin(f_x / g) (nose up for a
//     forward acceleration), roll alpha = asin(f_y / g); the tilt is rate-
//     and acceleration-limited below what the occupant's vestibular system
//     notices as rotation (3 deg/s, 20 deg/s^2 typical);
//   rotational channel (roll, pitch, yaw): the scaled angular rate through a
//     second-order high-pass, turned into pose-angle rates at the platform's
//     attitude and integrated: a sustained rate returns to neutral.
//
// The pose angles are this project's (alpha, beta, gamma about the world X,
// Y, Z; R = Rz Ry Rx: stewart/model/types.hpp); roll and pitch are the sums of
// the tilt and the rotational channel. The linear filters are discretised
// exactly for a held input (zero-order hold) at construction; step() runs
// every control cycle: allocation-free, noexcept.
#pragma once

#include <array>

#include <Eigen/Core>

#include "stewart/model/kinematics.hpp"
#include "stewart/model/platform.hpp"
#include "stewart/model/types.hpp"

namespace stewart::cueing {

// [washout] (stewart/cueing/washout_config.hpp reads it). Per-axis arrays:
// x, y, z for the translational channel, roll, pitch, yaw for the rotational
// one; the tilt's low-pass is the same for f_x and f_y.
struct WashoutConfig {
  double gravity = 9.81;          // [m/s^2] the g of the specific force the host sends
  double force_scale = 0.5;       // [-] specific force (less gravity) scale
  double rotation_scale = 0.7;    // [-] angular rate scale
  Eigen::Vector3d translation_omega{2.5, 2.5, 2.5};  // [rad/s] high-pass natural frequency
  Eigen::Vector3d translation_zeta{1.0, 1.0, 1.0};   // [-]
  Eigen::Vector3d translation_break{0.5, 0.5, 0.5};  // [rad/s] first-order break
  double tilt_omega = 2.0;             // [rad/s] low-pass of f_x and f_y
  double tilt_zeta = 1.0;              // [-]
  double tilt_rate_max = 3.0;          // [deg/s]
  double tilt_acceleration_max = 20.0; // [deg/s^2]
  Eigen::Vector3d rotation_omega{1.5, 1.5, 1.5};  // [rad/s] high-pass natural frequency
  Eigen::Vector3d rotation_zeta{1.0, 1.0, 1.0};   // [-]
};

// What the host sends in MDA mode, in the vehicle's axes.
struct CueInput {
  Vec3 specific_force = Vec3(0.0, 0.0, 9.81);  // [m/s^2] x forward, y left, z up
  Vec3 angular_rate = Vec3::Zero();             // [rad/s] about x, y, z (roll, pitch, yaw rates)
};

// The washout's pose about neutral and its first two derivatives.
struct CuePose {
  Vec6 offset = Vec6::Zero();  // X, Y, Z [m], alpha, beta, gamma [rad] added to the neutral pose
  Vec6 rate = Vec6::Zero();    // d/dt
  Vec6 acc = Vec6::Zero();     // d2/dt2
};

// One linear single-input filter of order <= 3 in controllable canonical
// form, discretised for a zero-order-hold input at the loop period:
// x+ = Ad x + Bd u; outputs y_k = C_k x + D_k u.
struct HeldFilter {
  Eigen::Matrix3d ad = Eigen::Matrix3d::Zero();
  Eigen::Vector3d bd = Eigen::Vector3d::Zero();
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
};

class Washout {
 public:
  // period [s] of step(). The configuration must be valid (washout_config.hpp checks it).
  Washout(const WashoutConfig& cfg, double period);

  // One period with this input held: the new pose about neutral.
  const CuePose& step(const CueInput& in) noexcept;
  const CuePose& output() const noexcept { return out_; }
  // Back to neutral, every filter at rest (the input at rest: f = (0, 0, g), omega = 0).
  void reset() noexcept;

  // Components of the last step, for tests and logs.
  const Vec3& tilt() const noexcept { return tilt_; }             // alpha, beta of the tilt [rad] (gamma 0)
  const Vec3& tilt_rate() const noexcept { return tilt_rate_; }   // [rad/s]
  const Vec3& rotation() const noexcept { return rot_angle_; }    // alpha, beta, gamma of the rotational channel [rad]
  const WashoutConfig& config() const noexcept { return cfg_; }

 private:
  WashoutConfig cfg_;
  double dt_;
  std::array<HeldFilter, 3> translation_{};  // x, y, z: states z1, z2 = X, z3 = dX/dt
  std::array<Eigen::Vector3d, 3> translation_denominator_{};  // d0, d1, d2 per axis
  std::array<HeldFilter, 2> tilt_lp_{};      // x, y: second-order low-pass (states y, dy/dt)
  std::array<HeldFilter, 3> rotation_hp_{};  // roll, pitch, yaw: second-order high-pass states
  std::array<Eigen::Vector3d, 3> rotation_denominator_{};
  Vec3 tilt_ = Vec3::Zero(), tilt_rate_ = Vec3::Zero();
  Vec3 rot_angle_ = Vec3::Zero(), rot_rate_ = Vec3::Zero();
  Vec3 angle_rate_prev_ = Vec3::Zero();
  CuePose out_;
};

// Envelope scaling: the largest lambda in [0, 1] such that the neutral pose
// plus lambda x offset has every leg within [leg_min, leg_max] and every axis
// within [pose_min, pose_max] (absolute poses); rate and acc scale with it.
// A pose outside is brought toward neutral along its own direction, never
// clipped axis by axis (which would change the cue's direction). 1 when the
// pose is inside; 0 when even neutral is not. Allocation-free (bisection).
struct Envelope {
  Pose neutral;
  Vec6 pose_min = Vec6::Constant(-1e9), pose_max = Vec6::Constant(1e9);
  double leg_min = 0.0, leg_max = 1e9;  // [m]
};
double scale_into_envelope(const Geometry& g, const Envelope& e, CuePose& pose) noexcept;

}  // namespace stewart::cueing
