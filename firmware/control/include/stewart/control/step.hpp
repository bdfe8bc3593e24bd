// The control step: what runs every cycle the legs are driven, in the
// runtime (firmware/runtime) and in stewart-paper's scenarios on the plant
// (sim_hal/scenario) alike -- the law on the legs' measurement against their
// reference, given the platform context a model-based law needs (the
// measured pose, its twist from the legs' rates, the reference twist and its
// rate), plus the legs' Coulomb friction fed forward and identified on line
// where there is a FrictionCompensation. What goes round it is the caller's:
// the runtime aligns the reference with each sample's instant, keeps the
// force of a leg whose sample did not come, and sends every force through
// the output guard (output.hpp); the paper's scenario does none of that (its
// Section 4 has no delay model, and its ideal plant no force limit).
// noexcept, allocation-free.
#pragma once

#include <array>

#include "stewart/control/controller.hpp"
#include "stewart/control/friction.hpp"
#include "stewart/model/kinematics.hpp"

namespace stewart::control {

// The platform's reference at this instant (pose, its rate and acceleration
// in pose coordinates), for the model-based law's context.
struct PlatformReference {
  Pose pose;
  Vec6 rate = Vec6::Zero();
  Vec6 acc = Vec6::Zero();
};

// The friction identification's view of this cycle's samples.
struct SampleTiming {
  std::array<double, kLegs> age_cycles{};  // how old each leg's sample is [cycles]
  bool fresh = true;                       // every leg's sample is new this cycle
  bool learn = false;                      // the motion is one to learn the friction from (tracking)
  bool learn_payload = false;              // ... the payload from (engaging and tracking)
};

class ControlStep {
 public:
  // friction: null for none. feedforward: the platform model whose inverse
  // dynamics of the reference the law feeds forward (LegReference::force,
  // [controller] feedforward = "model"); null for the law's own,
  // decentralised feedforward. All three outlive the step.
  ControlStep(Controller& law, const Geometry& geometry, FrictionCompensation* friction = nullptr,
              const Dynamics* feedforward = nullptr) noexcept
      : law_(law),
        geometry_(geometry),
        friction_(friction),
        feedforward_(feedforward),
        fed_model_(feedforward != nullptr ? *feedforward : Dynamics(geometry, MassProps{})) {}

  bool model_feedforward() const noexcept { return feedforward_ != nullptr; }
  // The law's preload (Controller::preload) for a platform held at rest at
  // `pose` by `holding`: with the model fed forward, the law carries only
  // what the model's static forces there do not.
  void preload(const LegVec& holding, const Pose& pose) noexcept;
  // The leg forces that hold the platform at rest at `pose` with the
  // platform body the identification feeds forward. Only with
  // model_feedforward().
  LegVec static_forces(const Pose& pose) noexcept;
  // An engage: the payload's identification starts afresh (what rides may
  // have changed while parked), from the mass it fed forward last.
  void restart_identification() noexcept;

  // One step: out.force is the law's force plus the friction fed forward
  // (out.status a fault: zero, the caller stops the drives).
  ControlOutput run(const LegMeasurement& m, const LegReference& ref, const Pose& measured, const PlatformReference& platform,
                    const SampleTiming& timing, double dt) noexcept;
  // The forces that went out this cycle (the friction's identification
  // learns from them), or that none did.
  void written(const LegVec& force) noexcept {
    if (friction_ != nullptr) friction_->written(force);
  }
  void not_written() noexcept {
    if (friction_ != nullptr) friction_->not_written();
  }

 private:
  // The model's force for the platform at `s` accelerating at twist_dot,
  // with the platform mass and COM the identification feeds forward.
  LegVec model_force(const RigidState& s, const Vec6& twist_dot) noexcept;

  Controller& law_;
  Geometry geometry_;
  FrictionCompensation* friction_;
  const Dynamics* feedforward_;
  Dynamics fed_model_;  // *feedforward_ with the platform body the identification feeds forward
};

}  // namespace stewart::control
