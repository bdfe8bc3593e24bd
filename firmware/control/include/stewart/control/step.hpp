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
  bool learn = false;                      // the motion is one to learn from (tracking)
};

class ControlStep {
 public:
  // friction: null for none. Both outlive the step.
  ControlStep(Controller& law, const Geometry& geometry, FrictionCompensation* friction = nullptr) noexcept
      : law_(law), geometry_(geometry), friction_(friction) {}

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
  Controller& law_;
  Geometry geometry_;
  FrictionCompensation* friction_;
};

}  // namespace stewart::control
