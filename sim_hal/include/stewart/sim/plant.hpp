// The simulated plant: the full coupled rigid-body dynamics of the platform
// and its twelve leg bodies (stewart::Dynamics), integrated with fixed-step
// RK4, with leg end stops, friction and a first-order drive force lag per leg.
// It is the ground truth of every tracking figure in this project.
//
// State: platform position, orientation (unit quaternion, renormalised every
// step), twist [v; omega] (world frame) and the six actuator forces (the drive
// lag is part of the integrated state, so power balance holds to RK4 accuracy).
// Time advances only when step()/advance_to() is called.
#pragma once

#include <array>
#include <cstdint>

#include "stewart/model/dynamics.hpp"
#include "stewart/model/platform.hpp"
#include "stewart/sim/plant_config.hpp"

namespace stewart::sim {

class Plant {
 public:
  Plant(const PlatformDescription& platform, const PlantConfig& config) noexcept;

  // Puts the platform at `pose` with `twist`; the actuator forces start at
  // `force` (e.g. the static forces, as if the drives were holding it).
  void reset(const Pose& pose, const Vec6& twist, const LegVec& force) noexcept;
  // At rest at `pose`, drives holding it with the static forces.
  void reset_at_rest(const Pose& pose) noexcept;

  // Force command per leg [N]; clamped to the drive's force limit, a
  // non-finite value commands zero. Takes effect through the force lag.
  void set_force_command(const LegVec& force) noexcept;

  void step() noexcept;                     // one RK4 step of 1/rate_hz
  void advance_to_step(std::int64_t n) noexcept;  // step until step_count() == n
  void advance(double seconds) noexcept;    // whole steps covering `seconds`

  std::int64_t step_count() const noexcept { return steps_; }
  double time() const noexcept { return static_cast<double>(steps_) * dt_; }
  double dt() const noexcept { return dt_; }

  Pose pose() const noexcept;
  RigidState rigid_state() const noexcept;
  const LegVec& leg_length() const noexcept { return length_; }
  const LegVec& leg_velocity() const noexcept { return velocity_; }
  const LegVec& actuator_force() const noexcept { return force_; }
  const LegVec& force_command() const noexcept { return command_; }
  double force_limit() const noexcept { return force_limit_; }

  // Energy: kinetic + gravity potential + end-stop spring energy [J].
  double kinetic_energy() const noexcept;
  double potential_energy() const noexcept;
  double total_energy() const noexcept { return kinetic_energy() + potential_energy(); }
  // Power the actuators put in: sum of actuator force * leg velocity [W].
  double actuator_power() const noexcept { return force_.dot(velocity_); }

  // How many times each leg entered an end stop, and whether it is in one now.
  const std::array<std::uint32_t, kLegs>& end_stop_hits() const noexcept { return hits_; }
  std::uint32_t total_end_stop_hits() const noexcept;
  bool in_end_stop(int leg) const noexcept { return contact_[static_cast<std::size_t>(leg)]; }

  const Dynamics& dynamics() const noexcept { return dyn_; }
  const PlantConfig& config() const noexcept { return cfg_; }
  const LegLimits& limits() const noexcept { return limits_; }

 private:
  struct State {
    Vec3 p;
    Eigen::Vector4d q;  // quaternion (w, x, y, z)
    Vec6 twist;
    LegVec force;
  };
  struct Deriv {
    Vec3 p;
    Eigen::Vector4d q;
    Vec6 twist;
    LegVec force;
  };
  Deriv derivative(const State& s) const noexcept;
  Deriv derivative(const State& s, const ForwardTerms& terms) const noexcept;  // terms at s
  LegVec passive_force(const LegVec& l, const LegVec& ld) const noexcept;  // end stops + friction
  void update_outputs() noexcept;

  Dynamics dyn_;
  PlantConfig cfg_;
  LegLimits limits_;
  double dt_;
  double force_limit_;
  State x_{};
  LegVec command_ = LegVec::Zero();
  std::int64_t steps_ = 0;
  // Outputs at the current state, and the dynamics there: update_outputs()
  // computes them once for the outputs and the next step's first RK4 stage.
  ForwardTerms terms_{};
  LegVec length_ = LegVec::Zero();
  LegVec velocity_ = LegVec::Zero();
  LegVec force_ = LegVec::Zero();
  std::array<std::uint32_t, kLegs> hits_{};
  std::array<bool, kLegs> contact_{};
};

}  // namespace stewart::sim
