// The built-in reference platform (../shared/docs/plant-reference.md) and actuator helpers.
#include <cmath>
#include <numbers>

#include "stewart/model/platform.hpp"

namespace stewart {

double ActuatorProps::force_per_torque() const noexcept {
  return 2.0 * std::numbers::pi * efficiency / screw_lead;
}

PlatformDescription reference_platform() {
  constexpr double kDeg = std::numbers::pi / 180.0;
  constexpr double kBaseAngles[kLegs] = {-2.5, 2.5, 117.5, 122.5, -122.5, -117.5};
  constexpr double kTopAngles[kLegs] = {-50.0, 50.0, 70.0, 170.0, -170.0, -70.0};
  constexpr double kBaseRadius = 3.0, kTopRadius = 1.0;
  constexpr double kNominalLeg = 3.1538;  // L0, neutral leg length

  PlatformDescription d;
  d.name = "reference";
  for (int i = 0; i < kLegs; ++i) {
    const double b = kBaseAngles[i] * kDeg, t = kTopAngles[i] * kDeg;
    d.geometry.base_joints[static_cast<std::size_t>(i)] = {kBaseRadius * std::cos(b), kBaseRadius * std::sin(b), 0.0};
    d.geometry.top_joints[static_cast<std::size_t>(i)] = {kTopRadius * std::cos(t), kTopRadius * std::sin(t), 0.0};
  }
  d.mass.gravity = 9.81;
  d.mass.platform = {1216.9, Vec3(304.48, 304.48, 608.46)};
  d.mass.upper = {51.81, 24.17, 0.023, 0.375 * kNominalLeg};
  d.mass.lower = {92.11, 43.02, 0.156, 0.375 * kNominalLeg};
  d.limits = {2.40, 2.50, 4.60, 4.70};
  d.actuator = {};
  d.neutral = Pose{Vec3(0.0, 0.0, 2.0), Vec3::Zero()};
  d.park = Pose{Vec3(0.0, 0.0, 1.8), Vec3::Zero()};
  return d;
}

}  // namespace stewart
