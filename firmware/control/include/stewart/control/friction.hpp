// Online identification of each leg's Coulomb friction, the one stewart-qualify
// makes in its turn-around run, while the platform tracks: half the
// difference of the force a leg needs beyond the rigid-body model
// (gravity and inertia of the measured motion) moving up and moving down.
//
//   r_i = u_i - tau_i(measured pose, twist, twist rate)    (leg i's residual)
//   up_i   <- up_i   + k dt (r_i - up_i)     while q_dot_i >  gate_velocity
//   down_i <- down_i + k dt (r_i - down_i)   while q_dot_i < -gate_velocity
//   F_i = clamp((up_i - down_i) / 2, 0, max)
//
// A constant model error (a payload heavier or lighter than the model, a
// force offset) is in both means and cancels; an inertia error averages out
// over a motion that goes up and down alike; the lag of the law does not
// enter at all (unlike an estimate driven by the tracking error, which
// reads the law's own lag at high frequency as friction). What does enter
// is the lag of the measured acceleration behind the force (a velocity
// estimated from positions, differenced): its inertia error is in phase
// with the velocity and pulls the estimate down in proportion to the
// acceleration. So only quasi-static motion is used: a leg whose reference
// acceleration has stayed below accel_gate over the last accel_window
// (the slow, small motion where friction shows; 300 N of friction read
// 203 N with the observer's velocity before, 12 Hz sines included). Until a
// leg has moved both ways (each for at least one time constant 1/k) its
// estimate stays the configured one. Allocation-free, noexcept.
//
// FrictionCompensation is what the runtime's control step does with it each
// cycle: the estimate fed forward on the reference velocity, and the
// residual it learns from, formed from the forces written in the last cycles
// (the motion a leg's sample shows answers a force written as many cycles
// before as the sample is old: each leg by its own age) and the rigid-body
// model of the measured motion. The same residual, less the friction fed
// forward, identifies the payload (payload.hpp) where that is configured:
// the model's platform mass is then the identified one, in the residual as
// in the feedforward.
#pragma once

#include <array>

#include "stewart/control/payload.hpp"
#include "stewart/model/dynamics.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/model/types.hpp"

namespace stewart::control {

struct FrictionEstimatorOptions {
  double initial = 0.0;          // [N] the estimate until a leg has moved both ways
  double max = 1000.0;           // [N] the estimate's upper bound
  double rate = 0.0;             // [1/s] k, the running means' bandwidth; 0 = no adaptation
  double gate_velocity = 0.005;  // [m/s] slower than this a leg's sample is not used (friction's sign unknown)
  double accel_gate = 0.5;       // [m/s^2] faster-accelerating motion is not used (see above)
  double accel_window = 0.5;     // [s] how long a leg's peak reference acceleration counts
  double fraction = 0.9;         // of the identified friction fed forward (full compensation overshoots at a reversal)
};

class FrictionEstimator {
 public:
  explicit FrictionEstimator(const FrictionEstimatorOptions& o = {}) noexcept : opt_(o) {
    initial_.setConstant(o.initial);
    estimate_ = initial_;
  }
  // Each leg's starting value instead of the configured one (a record of an
  // earlier run's estimate), within [0, max].
  void seed(const LegVec& friction) noexcept;
  bool adapts() const noexcept { return opt_.rate > 0.0; }
  // One sample per leg: its force residual r [N], its measured velocity
  // [m/s] and its reference acceleration [m/s^2].
  void update(const LegVec& residual, const LegVec& qd, const LegVec& qdd_ref, double dt) noexcept;
  const LegVec& estimate() const noexcept { return estimate_; }

 private:
  FrictionEstimatorOptions opt_;
  LegVec estimate_ = LegVec::Zero();
  LegVec initial_ = LegVec::Zero();
  LegVec up_ = LegVec::Zero(), down_ = LegVec::Zero();
  LegVec up_time_ = LegVec::Zero(), down_time_ = LegVec::Zero();  // [s] of samples each way, up to 1/k
  LegVec accel_peak_ = LegVec::Zero();                             // [m/s^2] decaying over accel_window
};

struct FrictionCompensationOptions {
  FrictionEstimatorOptions estimator;
  PayloadEstimatorOptions payload;  // forgetting_time 0: the model's platform mass, not identified
  double velocity_scale = 2e-3;  // [m/s] v_s: the feed-forward is F tanh(q'_ref / v_s)
};

class FrictionCompensation {
 public:
  // The oldest sample (in cycles) whose force the history still holds.
  static constexpr int kHistory = 20;

  FrictionCompensation(const Dynamics& model, const Geometry& geometry, const FrictionCompensationOptions& o) noexcept
      : model_(&model), geometry_(geometry), opt_(o), estimator_(o.estimator), payload_(o.payload) {}

  bool adapts() const noexcept { return estimator_.adapts(); }
  // The payload's identification (payload.hpp); its fed_forward() is the
  // platform mass of every model force the step computes.
  const PayloadEstimator& payload() const noexcept { return payload_; }
  PayloadEstimator& payload() noexcept { return payload_; }
  void seed_friction(const LegVec& friction) noexcept { estimator_.seed(friction); }
  // Each leg's Coulomb friction fed forward now [N].
  const LegVec& estimate() const noexcept { return estimator_.estimate(); }
  // The force each leg gets on top of its law's: F_i tanh(q'_ref,i / v_s).
  LegVec feedforward(const LegVec& qd_ref) const noexcept;

  // Once per cycle in which the law runs, before its forces are written:
  // `pose` from the measured legs `q_dot` (fresh: every leg's sample is new
  // this cycle), each leg's sample age in cycles, and its reference
  // acceleration. `learn`: the motion is one to learn the friction from
  // (tracking); `learn_payload`: the payload (engaging and tracking), whose
  // model takes the reference's twist rate `twist_dot_ref` (quasi-static
  // samples only: it is the measured one's, without the noise of a
  // difference of measured velocities, which would enter the regressor
  // itself and bias the mass low).
  void identify(const Pose& pose, const LegVec& q_dot, const std::array<double, kLegs>& age_cycles, bool fresh,
                const LegVec& qdd_ref, const Vec6& twist_dot_ref, bool learn, bool learn_payload, double dt) noexcept;
  // What the cycle wrote; not_written() when it wrote nothing (the history
  // of consecutive writes restarts).
  void written(const LegVec& force) noexcept;
  void not_written() noexcept { written_run_ = 0; }

 private:
  const Dynamics* model_;
  Geometry geometry_;
  FrictionCompensationOptions opt_;
  FrictionEstimator estimator_;
  PayloadEstimator payload_;
  std::array<LegVec, kHistory + 2> force_hist_{};
  int head_ = 0;
  int written_run_ = 0;  // consecutive cycles with forces written (up to the history)
  Vec6 prev_twist_ = Vec6::Zero();
  bool have_prev_twist_ = false;
};

}  // namespace stewart::control
