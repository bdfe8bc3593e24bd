// Closed-loop runs of a controller on the simulated plant, through the HAL
// (SimActuators, SimClock) exactly as the firmware's loop sees it: read
// feedback, sample the reference, step the controller, write the force,
// sleep until the next deadline (which advances the plant).
//
// This is what the paper comparison (stewart-paper), the closed-loop tests and
// the tuning of the firmware default are built on. Errors are measured against
// the plant's true state, never against what the sensors report.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "stewart/control/factory.hpp"
#include "stewart/sim/plant_config.hpp"
#include "stewart/trajectory/trajectory.hpp"

namespace stewart::scenario {

// The two plants of the paper comparison.
enum class PlantVariant : unsigned char {
  kIdeal,      // no delay, no quantisation, no force lag, no force limit (like the paper's model)
  kRealistic,  // one-cycle feedback delay (as over CAN), encoder quantisation, 0.5 ms force lag, actuator force limit
};
const char* to_string(PlantVariant v) noexcept;
sim::PlantConfig plant_config(PlantVariant v, const PlatformDescription& platform);

struct RunSpec {
  std::string controller = "proposed-paper";  // a name control::make_controller accepts
  control::ControllerGains gains = control::default_gains("proposed-paper");
  sim::PlantConfig plant;
  double duration = 10.0;        // [s]
  double control_rate = 1000.0;  // [Hz]
  bool start_at_reference = true;  // start at the trajectory's t = 0 pose (else: neutral), at rest
  bool record = true;              // keep one Row per control cycle
  // The platform's inverse dynamics of the reference fed forward
  // ([controller] feedforward = "model", control/step.hpp), with the model's
  // masses (the plant's: what the payload's identification converges to).
  bool model_feedforward = false;
};

// One control cycle, sampled before the plant advances.
struct Row {
  double t = 0.0;
  Vec6 pose = Vec6::Zero();      // true X, Y, Z, alpha, beta, gamma
  Vec6 pose_ref = Vec6::Zero();  // desired
  LegVec q = LegVec::Zero();     // true leg lengths
  LegVec q_ref = LegVec::Zero(); // desired leg lengths
  LegVec qdot = LegVec::Zero();  // true leg velocities
  LegVec dq = LegVec::Zero();    // q_ref - q
  LegVec eps = LegVec::Zero();   // dq_i - dq_{i+1}
  LegVec tau = LegVec::Zero();   // commanded force
  control::ControllerView view;
};

// Max |error| over t >= from (Table 2 uses from = 1 s).
struct MaxErrors {
  Vec6 pose = Vec6::Zero();
  LegVec dq = LegVec::Zero();
  LegVec eps = LegVec::Zero();
  double dq_max() const noexcept { return dq.maxCoeff(); }
  double eps_max() const noexcept { return eps.maxCoeff(); }
};

// Extremes of the proposed law's adaptive state over a run (per leg).
struct GainExtremes {
  LegVec kr_min = LegVec::Constant(1e300), kr_max = LegVec::Constant(-1e300);
  LegVec dm_max = LegVec::Constant(-1e300), dc_max = LegVec::Constant(-1e300), dg_max = LegVec::Constant(-1e300);
  LegVec bias_min = LegVec::Constant(1e300), bias_max = LegVec::Constant(-1e300);
  void add(const control::ControllerView& v) noexcept;
};

struct RunResult {
  std::string error;  // non-empty: the run could not start (bad controller or gains)
  control::ControlStatus worst_status = control::ControlStatus::kOk;
  std::uint64_t fault_cycles = 0;   // cycles whose status was a fault
  std::uint64_t saturated_cycles = 0;
  std::uint32_t end_stop_hits = 0;
  bool diverged = false;            // a leg left the hard limits or a value went non-finite
  MaxErrors max_after_1s;
  double max_force = 0.0;           // max |tau| [N]
  GainExtremes gains;               // over every cycle of the run
  double wall_seconds = 0.0;
  std::vector<Row> rows;
};

// Runs `spec` along `traj` on `platform`.
RunResult run(const PlatformDescription& platform, const trajectory::Trajectory& traj, const RunSpec& spec);

// Updates max errors with one row, for t >= from.
void accumulate(MaxErrors& m, const Row& r, double from = 1.0) noexcept;

// The CSV log of a run: a header row, then one row per cycle. Columns: t,
// X..gamma, Xd..gammad, q1..q6, qd1..qd6 (desired lengths), qdot1..qdot6,
// dq1..dq6, eps1..eps6, tau1..tau6, then the adaptive state (Kr1..6, DM1..6,
// DC1..6, DG1..6, KG1..6, theta_platform, theta_upper, theta_lower).
// Returns an error message, empty on success.
std::string write_log(const std::string& path, const RunResult& r);

}  // namespace stewart::scenario
