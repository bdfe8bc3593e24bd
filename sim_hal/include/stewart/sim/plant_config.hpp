// Parameters of the simulated plant: integrator rate, leg end stops,
// friction, drive and sensor models. Defaults are those of
// ../shared/docs/plant-reference.md; the [sim] table of a config file
// overrides them (stewart/sim/config_loader.hpp).
#pragma once

#include <cstdint>

#include "stewart/model/types.hpp"

namespace stewart::sim {

struct EndStopConfig {
  double stiffness = 1.0e8;  // [N/m] spring when a leg is beyond a hard limit
  double damping = 1.0e5;    // [N s/m] damper while in contact
};

struct FrictionConfig {
  LegVec viscous = LegVec::Zero();        // [N s/m]
  LegVec coulomb = LegVec::Zero();        // [N]
  double coulomb_smoothing = 1.0e-4;      // [m/s] tanh(v / this) replaces sign(v)
};

struct DriveConfig {
  double force_limit = 0.0;   // [N]; <= 0 means "take the actuator's peak force"
  double force_lag = 0.5e-3;  // first-order lag time constant [s]; 0 = none
  // [s] from a drive letting go of its leg (disabled, faulted) to its
  // holding brake holding it (sim::DriveMechanics); 0 = at once.
  double brake_engage_delay = 0.0;
  // [m/s^2] a drive's quick stop slows its leg at this rate, then holds
  // (the CAN master writes [can.drive] quick_stop_deceleration to 0x6085);
  // 0 = it holds where the stop began at once.
  double quick_stop_deceleration = 20.0;
};

// Where the velocity a simulated drive reports comes from: the plant's exact
// leg velocity (plus velocity_noise), or an estimate from the quantised
// positions (stewart/estimation/velocity_observer.hpp), as the CAN master
// makes when the drives send positions only.
enum class VelocitySource : std::uint8_t { kExact, kEstimated };
// Inline: the config loader (stewart_sim_config) uses it without linking the
// plant (stewart_sim).
inline const char* to_string(VelocitySource v) noexcept {
  switch (v) {
    case VelocitySource::kExact: return "exact";
    case VelocitySource::kEstimated: return "estimated";
  }
  return "unknown";
}

struct SensorConfig {
  double position_quantum = 1.0 / 13107200.0;  // [m]; 0 = none
  double position_noise = 0.0;                 // standard deviation [m]
  double velocity_noise = 0.0;                 // standard deviation [m/s]
  int latency_cycles = 0;                      // feedback delay in control cycles (0..kMaxLatency)
  VelocitySource velocity = VelocitySource::kExact;
  double velocity_bandwidth_hz = 0.0;          // estimator bandwidth [Hz]; 0 = the loop rate / 4
  std::uint64_t seed = 1;                      // noise generator seed
  static constexpr int kMaxLatency = 16;
};

// What rides on the simulated platform that [platform] does not say: the
// plant's platform body (not the controller's model) with its mass and
// inertia scaled and its centre of mass moved, to see the payload's online
// identification at work.
struct PayloadConfig {
  double mass_scale = 1.0;     // [-] on [platform]'s platform mass and inertia
  Vec3 com = Vec3::Zero();     // [m] added to its centre of mass, platform frame
};

struct PlantConfig {
  double rate_hz = 10000.0;  // RK4 steps per second
  EndStopConfig end_stop;
  FrictionConfig friction;
  PayloadConfig payload;
  DriveConfig drive;
  SensorConfig sensor;
};

}  // namespace stewart::sim
