// The one scaling of a CiA 402 drive of the motion base, used by both ends
// of the bus: the master (drivers/drives) and the simulated drives
// (sim_hal/drive_sim). Force <-> motor torque in 0.1 % of rated (0x6071 /
// 0x6077), encoder counts <-> leg length (0x6064 / 0x606C). One formula each
// way (docs/can-backend.md, "Scaling"): F = 2 pi eta T / lead.
#pragma once

#include <cstdint>

namespace stewart::canopen {

struct DriveScaling {
  double lead = 0.010;                 // [m/rev] screw lead
  double efficiency = 0.9;             // [-] screw efficiency
  double rated_torque = 10.0;          // [N m] motor rated torque (0x6076 in mN m)
  int max_torque_permille = 3000;      // [0.1 % of rated] 0x6072, the saturation of the command
  double counts_per_metre = 13107200;  // [counts/m] position counts per metre of leg
  double zero_offset = 0.0;            // [m] leg length at count 0

  // Leg force of one unit of 0x6071 / 0x6077 [N per 0.1 %].
  double newtons_per_permille() const noexcept;
  // round(F / newtons_per_permille), saturated to +-max_torque_permille; 0
  // for a non-finite force (a NaN must never reach a drive).
  std::int16_t force_to_permille(double force) const noexcept;
  double permille_to_force(std::int32_t permille) const noexcept;
  double counts_to_metres(std::int32_t counts) const noexcept { return zero_offset + counts / counts_per_metre; }
  double count_rate_to_mps(double counts_per_s) const noexcept { return counts_per_s / counts_per_metre; }
  // The drive side of the same formulas: rounded, saturated to int32, 0 for
  // a non-finite length or speed.
  std::int32_t metres_to_counts(double metres) const noexcept;
  std::int32_t mps_to_count_rate(double mps) const noexcept;
};

}  // namespace stewart::canopen
