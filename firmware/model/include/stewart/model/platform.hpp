// The description of one Stewart platform: geometry, bodies, leg limits,
// actuator and the two named poses. A plain value type; the config loader
// (stewart/config/platform_config.hpp) fills it from a TOML file, and the
// built-in reference_platform() gives the platform of plant-reference.md.
#pragma once

#include <array>
#include <string>

#include "stewart/model/types.hpp"

namespace stewart {

// A rigid body with its centre of mass at its frame origin and principal axes
// along the frame axes.
struct RigidBodyProps {
  double mass = 0.0;                    // [kg]
  Vec3 inertia = Vec3::Zero();          // principal moments about the COM [kg m^2], along the platform frame's axes
  Vec3 com = Vec3::Zero();              // the COM in the platform frame [m] (what rides on it may sit off centre)
};

// One of the two bodies of a leg (cylinder or rod). Its COM lies on the leg
// axis, com_from_joint from the universal joint it hangs on (the base joint for
// the lower body, the top joint for the upper body). Spin about the leg axis is
// neglected: only the transverse inertia enters the dynamics.
struct LegBodyProps {
  double mass = 0.0;                // [kg]
  double inertia_transverse = 0.0;  // about the COM, perpendicular to the axis [kg m^2]
  double inertia_axial = 0.0;       // kept for completeness; unused by the dynamics
  double com_from_joint = 0.0;      // [m]
};

// The mass properties the dynamics depend on. The dynamics are linear in the
// three masses when each body's inertia scales with its mass.
struct MassProps {
  RigidBodyProps platform;
  LegBodyProps upper;  // hangs on the top (platform) joint
  LegBodyProps lower;  // hangs on the base joint
  double gravity = 9.81;  // [m/s^2], acting along -Z of the world frame
};

// Leg-length limits [m]. hard_* are the mechanical end stops; soft_* the limits
// the firmware keeps the reference inside. hard_min < soft_min < soft_max < hard_max.
struct LegLimits {
  double hard_min = 0.0;
  double soft_min = 0.0;
  double soft_max = 0.0;
  double hard_max = 0.0;
};

// Electric ball-screw actuator: converts between motor torque and leg force,
// and between encoder counts and metres.
struct ActuatorProps {
  double screw_lead = 0.010;          // [m/rev]
  double efficiency = 0.9;            // [-]
  double rated_torque = 10.0;         // [N m] (CiA 402 object 0x6076, in mN m there)
  double peak_torque_ratio = 3.0;     // peak / rated [-]
  double counts_per_metre = 13107200; // encoder counts per metre of stroke

  // Leg force per unit motor torque [N / (N m)]: F = 2 pi eta T / lead.
  double force_per_torque() const noexcept;
  // Largest force the actuator can produce [N].
  double force_limit() const noexcept { return force_per_torque() * rated_torque * peak_torque_ratio; }
};

// Joint points: base_joints[i] in the world (base) frame, top_joints[i] in the
// platform frame; leg i connects base_joints[i] to top_joints[i].
struct Geometry {
  std::array<Vec3, kLegs> base_joints{};
  std::array<Vec3, kLegs> top_joints{};
};

struct PlatformDescription {
  std::string name = "reference";
  Geometry geometry;
  MassProps mass;
  LegLimits limits;
  ActuatorProps actuator;
  Pose neutral;
  Pose park;
};

// The reference platform of ../shared/docs/plant-reference.md (MATLAB
// SimMechanics demo geometry, the paper's masses). The shipped default config
// describes the same platform; a test checks that they agree.
PlatformDescription reference_platform();

}  // namespace stewart
