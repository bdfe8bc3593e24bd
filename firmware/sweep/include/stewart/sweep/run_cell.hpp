// One cell: a scripted run of the real runtime on the simulated plant, as
// `stewartd --trajectory paper --speed max` makes it (engage, the paper's
// trajectory through the reference limiter, park), measured every cycle.
// Each call builds and owns every object it uses, so cells run in parallel.
#pragma once

#include <cstdint>
#include <string>

#include "stewart/sweep/cell_config.hpp"
#include "stewart/sweep/grid.hpp"

namespace stewart::sweep {

struct CellMetrics {
  // rt.max_abs_dq_engaged(): stewartd's figure, max |dq| while tracking,
  // against the measured (delayed, quantised, noisy) leg lengths.
  double max_dq_mm = 0.0;
  // Over the same cycles: max |q_ref - the plant's true leg length|.
  double max_dq_true_mm = 0.0;
  // Over the same cycles: max |eps_i| of the runtime's record.
  double max_eps_mm = 0.0;
  // Per cycle in a moving state (ENGAGING, ENGAGED, PARKING, SAFE_STOP)
  // whose previous cycle also wrote forces: the largest |tau_i(k) -
  // tau_i(k-1)| over the legs; RMS and max over those cycles.
  double force_step_rms_n = 0.0;
  double force_step_max_n = 0.0;
  std::uint64_t force_steps = 0;  // cycles counted
  // Tracking time in which some leg's force was at the force limit [ms]:
  // the reference asked for more than the actuators give, and no law can
  // follow it there.
  double saturated_ms = 0.0;
  // The platform mass the payload's identification found by the end of
  // ENGAGING, over the plant's [-]: 1 = exact (0: not identified, or not
  // excited by then).
  double payload_ratio = 0.0;
  bool identification = false;  // the payload's identification was on
  // |identified - plant's| centre of mass then [mm] (0 when not identified).
  double com_error_mm = 0.0;
};

struct CellResult {
  Cell cell;
  CellMetrics m;
  std::string fault = "none";    // to_string(Fault) of the latched fault, or "timeout"
  bool finished = false;         // parked (or at rest in FAULT_HOLD) before the cap
  bool feedback_timeout_raised = false;
  std::uint64_t cycles = 0;
  double sim_seconds = 0.0;
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;      // the cell's thread's CPU time (wall depends on the machine's load)
  // Largest |plant time - cycle time| the observer saw [s] (0: the plant is
  // read at the cycle's own instant).
  double worst_time_mismatch_s = 0.0;
  std::string error;             // the cell could not run (then the rest is meaningless)
};

struct RunOptions {
  double max_sim_seconds = 120.0;  // a run still going after this is a "timeout"
  std::string log_path;            // empty: no log; else the runtime's CSV log of every cycle
};

CellResult run_cell(const Cell& cell, const CellConfig& config, const RunOptions& opt);

// Whether the runtime drives the legs in this state (ENGAGING, ENGAGED,
// PARKING, SAFE_STOP).
bool moving_state(std::uint8_t state) noexcept;

}  // namespace stewart::sweep
