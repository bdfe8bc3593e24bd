// Online identification of what rides on the platform: its mass and its
// centre of mass (the platform body's; its inertia about the centre of mass
// scaled with the mass), by least squares with exponential forgetting on the
// force the legs need beyond the model.
//
// The model's inverse dynamics are linear in the platform's mass m and first
// moment h = m c (c the centre of mass in the platform frame), up to terms
// quadratic in the offset that vanish at rest:
//   tau(x, twist, twist') = tau_model + Y(x, twist, twist') (θ - θ_model),  θ = [m; h]
// with Y the leg forces per unit of each (Dynamics::
// inverse_dynamics_and_platform_regressor). The residual r = u - tau_model
// of the measured motion (u the forces written, each leg's by its own
// sample's age: friction.hpp) less the friction fed forward is Y Δθ + noise.
// Δθ minimises sum_k e^{-(t - t_k)/T} |r_k - Y_k Δθ|^2 dt + Δθ^T P Δθ:
//   R <- e^{-dt/T} R + Y^T Y dt      b <- e^{-dt/T} b + Y^T r dt
//   Δθ = (R + P)^-1 b
// P, a weak prior on the configured values, keeps a direction the motion
// does not excite where the configuration put it. The COM's height has a
// strong one: at a level pose gravity has no moment about a vertical
// offset, so it is seen only when the platform tilts, and then weakly; it is
// the configured one ([platform.bodies.platform] com). Only quasi-static samples are used (every leg's
// reference acceleration below accel_gate over accel_window, as for the
// friction): gravity -- its force and its moment about the origin -- carries
// the mass and the horizontal COM, so the rise from park and the hold at
// neutral give them before tracking starts. Until the mass's information
// R(0,0) reaches `excitation` the configured values stay in use; the mass is
// kept within [min, max] and the COM within com_max of the configured one on
// each axis; and what the feedforward uses reaches the estimate through a
// first-order lag (handover_time), so that the moment it becomes usable is no
// force step. Allocation-free, noexcept.
#pragma once

#include <Eigen/Core>

#include "stewart/model/types.hpp"

namespace stewart::control {

struct PayloadEstimatorOptions {
  double nominal = 0.0;          // [kg] the model's platform mass ([platform] mass)
  Vec3 nominal_com = Vec3::Zero();  // [m] the model's centre of mass, platform frame
  double min = 0.0;              // [kg] the mass's bounds
  double max = 0.0;
  double com_max = 0.5;          // [m] the COM's bound off the configured one, per axis
  double forgetting_time = 0.0;  // [s] T, the least squares' memory; 0 = no identification (the configured values)
  double excitation = 8.0;       // [(N/kg)^2 s] the mass's information before the estimate is used: about half a
                                 // second of the platform held against gravity (|y|^2 ~ g^2/6 there)
  double handover_time = 0.5;    // [s] the time constant from the estimate to the values fed forward
  double accel_gate = 0.5;       // [m/s^2] a sample counts while every leg's reference acceleration
  double accel_window = 0.5;     // [s] has stayed below accel_gate this long
};

class PayloadEstimator {
 public:
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  using Mat4 = Eigen::Matrix<double, 4, 4>;

  explicit PayloadEstimator(const PayloadEstimatorOptions& o = {}) noexcept;
  bool adapts() const noexcept { return opt_.forgetting_time > 0.0; }
  const PayloadEstimatorOptions& options() const noexcept { return opt_; }

  // A fresh identification (an engage: what rides may have changed while
  // parked), starting from the mass and COM fed forward last.
  void restart() noexcept;
  // A fresh identification starting from these (a record of an earlier run).
  void restart(double mass, const Vec3& com) noexcept;
  // One sample: the residual r [N] and the platform regressor Y of the
  // measured motion (columns: per kg, per kg m of h along X, Y, Z), every
  // leg's reference acceleration [m/s^2].
  void update(const LegVec& residual, const Mat64& regressor, const LegVec& qdd_ref, double dt) noexcept;
  // Once per cycle the law runs: the values fed forward move towards the
  // estimate (once it is usable).
  void advance(double dt) noexcept;

  bool excited() const noexcept { return information_(0, 0) >= opt_.excitation; }
  double information() const noexcept { return information_(0, 0); }  // [(N/kg)^2 s], the mass's
  // The identified mass [kg] and COM [m, platform frame]: the configured
  // ones until excited().
  double estimate() const noexcept { return excited() ? estimate_mass_ : opt_.nominal; }
  Vec3 com() const noexcept { return excited() ? estimate_com_ : opt_.nominal_com; }
  // What the feedforward uses now.
  double fed_forward() const noexcept { return fed_mass_; }
  Vec3 fed_com() const noexcept { return fed_com_; }
  // [m - m_model; h - h_model] of the values fed forward (what the
  // regressor multiplies).
  Vec4 fed_delta() const noexcept;

 private:
  PayloadEstimatorOptions opt_;
  Mat4 information_ = Mat4::Zero();  // R
  Vec4 moment_ = Vec4::Zero();       // b
  Mat4 prior_ = Mat4::Zero();        // P
  double estimate_mass_ = 0.0;
  Vec3 estimate_com_ = Vec3::Zero();
  double fed_mass_ = 0.0;
  Vec3 fed_com_ = Vec3::Zero();
  double accel_peak_ = 0.0;  // [m/s^2] decaying over accel_window
};

}  // namespace stewart::control
