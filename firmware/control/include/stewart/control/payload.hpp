// Online identification of what rides on the platform: its mass (the
// platform body's, inertia scaled alike), by recursive least squares with
// exponential forgetting on the force the legs need beyond the model.
//
// The model's inverse dynamics are linear in the platform's mass:
//   tau(x, twist, twist') = tau_model + (m - m_model) y(x, twist, twist')
// with y the leg forces per kilogram of platform (Dynamics::
// inverse_dynamics_and_platform_column: gravity and the plate's inertia).
// The residual r = u - tau_model of the measured motion (u the forces
// written, each leg's by its own sample's age: friction.hpp) less the
// friction fed forward is y (m - m_model) + noise. The estimate θ = m -
// m_model minimises sum_k e^{-(t - t_k)/T} |r_k - y_k θ|^2 dt:
//   R <- e^{-dt/T} R + y^T y dt          (information)
//   θ <- θ + y^T (r - y θ) dt / R
// Only quasi-static samples are used (every leg's reference acceleration
// below accel_gate over accel_window, as for the friction): the measured
// acceleration is a difference of measured velocities and lags the force,
// and it is gravity -- the same at every pose up to the legs' angles -- that
// carries the mass. So the rise from park and the hold at neutral give the
// estimate before tracking starts. Until the information reaches
// `excitation` the configured mass stays in use (an estimate from too few
// samples is noise); the estimate is kept within [min, max]; and what the
// feedforward uses reaches it through a first-order lag (handover_time), so
// that the moment the estimate becomes usable is no force step.
// Allocation-free, noexcept.
#pragma once

#include "stewart/model/types.hpp"

namespace stewart::control {

struct PayloadEstimatorOptions {
  double nominal = 0.0;          // [kg] the model's platform mass ([platform] mass)
  double min = 0.0;              // [kg] the estimate's bounds
  double max = 0.0;
  double forgetting_time = 0.0;  // [s] T, the least squares' memory; 0 = no identification (the nominal mass)
  double excitation = 8.0;       // [(N/kg)^2 s] information before the estimate is used: about half a
                                 // second of the platform held against gravity (|y|^2 ~ g^2/6 there)
  double handover_time = 0.5;    // [s] the time constant from the estimate to the mass fed forward
  double accel_gate = 0.5;       // [m/s^2] a sample counts while every leg's reference acceleration
  double accel_window = 0.5;     // [s] has stayed below accel_gate this long
};

class PayloadEstimator {
 public:
  explicit PayloadEstimator(const PayloadEstimatorOptions& o = {}) noexcept;
  bool adapts() const noexcept { return opt_.forgetting_time > 0.0; }
  const PayloadEstimatorOptions& options() const noexcept { return opt_; }

  // A fresh identification (an engage: what rides may have changed while
  // parked), starting from `fed_forward` [kg] (the last estimate, or the
  // nominal mass).
  void restart(double fed_forward) noexcept;
  // One sample: the residual r [N] and the platform column y [N/kg] of the
  // measured motion, every leg's reference acceleration [m/s^2].
  void update(const LegVec& residual, const LegVec& column, const LegVec& qdd_ref, double dt) noexcept;
  // Once per cycle the law runs: the mass fed forward moves towards the
  // estimate (once it is usable).
  void advance(double dt) noexcept;

  // [kg] the identified mass: the nominal one until excited().
  double estimate() const noexcept { return excited() ? opt_.nominal + theta_ : opt_.nominal; }
  // [kg] the mass the feedforward uses now.
  double fed_forward() const noexcept { return fed_; }
  bool excited() const noexcept { return information_ >= opt_.excitation; }
  double information() const noexcept { return information_; }  // [(N/kg)^2 s]

 private:
  PayloadEstimatorOptions opt_;
  double theta_ = 0.0;        // m - m_model [kg]
  double information_ = 0.0;  // R
  double fed_ = 0.0;          // [kg]
  double accel_peak_ = 0.0;   // [m/s^2] decaying over accel_window
};

}  // namespace stewart::control
