// Force <-> motor torque in 0.1 % of rated (CiA 402 0x6071/0x6077) and
// encoder counts <-> leg length (0x6064/0x606C), from the [can.drive]
// configuration. One formula each way (docs/can-backend.md, "Scaling").
#pragma once

#include <cstdint>

namespace stewart::drives {

struct DriveScaling {
  double lead = 0.010;                 // [m/rev]
  double efficiency = 0.9;             // [-]
  double rated_torque = 10.0;          // [N m]
  int max_torque_permille = 3000;      // [0.1 % of rated], the saturation of the command
  double counts_per_metre = 13107200;  // [counts/m]
  double zero_offset = 0.0;            // [m] leg length at count 0

  // Leg force of one unit of 0x6071 [N per 0.1 %]: F = 2 pi eta T / lead.
  double newtons_per_permille() const noexcept;
  // round(F / newtons_per_permille), saturated to +-max_torque_permille; 0
  // for a non-finite force (a NaN must never reach a drive).
  std::int16_t force_to_permille(double force) const noexcept;
  double permille_to_force(std::int32_t permille) const noexcept;
  double counts_to_metres(std::int32_t counts) const noexcept { return zero_offset + counts / counts_per_metre; }
  double count_rate_to_mps(double counts_per_s) const noexcept { return counts_per_s / counts_per_metre; }
  // The drive side of the same formulas (simulated drives, tests).
  std::int32_t metres_to_counts(double metres) const noexcept;
};

}  // namespace stewart::drives
