// The interface every leg-force control law implements, and the value types it
// exchanges with the loop: measured and desired leg motion in, one force per
// leg out, plus a read-only view of the law's internal state for logs.
//
// Units: SI (m, m/s, m/s^2, N, s). Leg i is at index i-1; a positive force
// extends the leg; Δq = q_desired - q_measured (a leg that is too short has
// Δq > 0).
//
// step() is the cyclic path: noexcept, no allocation, no locks, no logging.
// Construction and the factory (factory.hpp) may allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "stewart/model/types.hpp"

namespace stewart::control {

using stewart::LegVec;
using stewart::Mat3;
using stewart::Vec3;
using stewart::Vec6;

// Desired leg motion, from inverse kinematics of the desired pose.
struct LegReference {
  LegVec q = LegVec::Zero();    // q^d [m]
  LegVec qd = LegVec::Zero();   // dq^d/dt [m/s]
  LegVec qdd = LegVec::Zero();  // d²q^d/dt² [m/s^2]
  // The model-based feedforward ([controller] feedforward = "model"): the
  // leg forces the platform's inverse dynamics give for the reference motion
  // (gravity and inertia of the plate and the twelve leg bodies) [N]. With
  // model_force a decentralised law feeds this forward in place of its own
  // feedforward of the reference acceleration (the proposed law's KM q̈d; its
  // KM keeps acting on the rest of w, the feedback part) and adds it inside
  // its force limit; the adaptive bias then carries only what the model
  // misses. Without it, force is ignored.
  LegVec force = LegVec::Zero();
  bool model_force = false;
};

// Measured leg motion (drive encoders).
struct LegMeasurement {
  LegVec q = LegVec::Zero();   // [m]
  LegVec qd = LegVec::Zero();  // [m/s]
};

// Platform-level state for the model-based A-S baseline. The decentralised
// laws ignore it. The runner fills the measured pose from forward kinematics
// of the measured leg lengths, the measured twist from J^-1 * q_dot, and the
// desired twist and its derivative from the trajectory.
struct PlatformContext {
  Vec3 position = Vec3::Zero();   // measured platform origin, world frame [m]
  Mat3 rotation = Mat3::Identity();
  Vec6 twist = Vec6::Zero();          // measured [v; omega], world frame [m/s, rad/s]
  Vec6 twist_ref = Vec6::Zero();      // desired [v; omega]
  Vec6 twist_dot_ref = Vec6::Zero();  // desired d/dt [v; omega] [m/s^2, rad/s^2]
};

// Result of one step. Codes below 16 are informational (the force is valid);
// codes from 16 up are faults: the force is zero on every leg and the law's
// state is left as it was before the step. Zero rather than hold-last because
// a fault means the inputs (or the law) cannot be trusted, and the force that
// was right a cycle ago is not known to be right now; the runtime decides what
// the drives do next (brake, quick stop) and latches the fault. The controller
// itself does not latch: the next step with good inputs runs normally.
enum class ControlStatus : std::uint8_t {
  kOk = 0,
  kDtClamped = 1,     // dt outside (0, kMaxDt]: integrated with the clamped value
  kSaturated = 2,     // at least one leg force hit the law's force limit
  kFaultNonFiniteInput = 16,   // measurement, reference, context or dt not finite
  kFaultMissingContext = 17,   // a model-based law was stepped without a PlatformContext
  kFaultNonFiniteOutput = 18,  // the law produced a non-finite force or state
  kFaultInvalidReference = 19, // desired leg length too small for c_i = q_ref / q^d_i (< 1 mm)
};
const char* to_string(ControlStatus s) noexcept;
inline bool is_fault(ControlStatus s) noexcept { return static_cast<std::uint8_t>(s) >= 16; }

struct ControlOutput {
  LegVec force = LegVec::Zero();  // [N], positive extends the leg
  ControlStatus status = ControlStatus::kOk;
  // Leg the status concerns (0..5), or -1 when it concerns no single leg.
  std::int8_t leg = -1;
};

// Integration step limits: explicit Euler on the adaptive laws and integrals
// is only meaningful for steps much shorter than the closed-loop time
// constants; a longer gap (a missed cycle, a paused simulation) is integrated
// as kMaxDt so that one late sample cannot kick the adapted gains. dt <= 0
// (a repeated sample) computes the force but does not advance the state.
inline constexpr double kMaxDt = 0.010;  // [s]

// Internal state for logs, refreshed by every successful step. Fields a law
// does not have stay zero. Per-leg vectors, index = leg - 1.
struct ControllerView {
  LegVec position_error = LegVec::Zero();    // Δq [m]
  LegVec coupling_coeff = LegVec::Zero();    // c_i [-]
  LegVec sync_error = LegVec::Zero();        // ε_i = c_i Δq_i - c_{i+1} Δq_{i+1} [m]
  LegVec coupling_integral = LegVec::Zero(); // ∫(ε_i - ε_{i-1}) dt [m s]
  LegVec sync_integral = LegVec::Zero();     // proposed: ∫ε_i dt [m s] (the coupling integral is its ring difference)
  LegVec cross_coupling_error = LegVec::Zero();  // e_i [m]
  LegVec command = LegVec::Zero();           // u_i [m/s]
  LegVec generalized_error = LegVec::Zero(); // r_i = u_i - c_i q̇_i [m/s]
  LegVec sliding = LegVec::Zero();           // s_i = r_i / c_i [m/s]
  LegVec ff_acc = LegVec::Zero();            // w_i [m/s^2]
  LegVec ff_vel = LegVec::Zero();            // v_i [m/s]
  LegVec kr_hat = LegVec::Zero();            // K̂r_i [N s/m]
  LegVec dm_hat = LegVec::Zero();            // D̂M_i [kg]
  LegVec dc_hat = LegVec::Zero();            // D̂C_i [N s/m]
  LegVec dg_hat = LegVec::Zero();            // D̂G_i [N]
  LegVec bias_hat = LegVec::Zero();          // adaptive gravity/bias term K̂G_i [N]
  LegVec integral = LegVec::Zero();          // PID: ∫Δq dt [m s]
  LegVec feedforward = LegVec::Zero();       // model/feedforward part of the force [N]
  LegVec feedback = LegVec::Zero();          // feedback part of the force [N]
  Vec3 theta_hat = Vec3::Zero();             // A-S: [m_platform, m_upper, m_lower] [kg]
  Vec3 p_diag = Vec3::Zero();                // A-S: diagonal of the adaptation gain P
  double prediction_error = 0.0;             // A-S: |Y_f θ̂ - τ_f| [N]
  double dt = 0.0;                           // the dt the last step integrated with [s]
  std::uint64_t steps = 0;                   // successful steps since reset
};

// A gain that failed validation: the key (as a config file would name it),
// the value, and what would be accepted.
struct GainIssue {
  std::string key;
  double value = 0.0;
  std::string accepted;
};
// "key = value: accepted" (for a loader to prefix with file and line).
std::string to_string(const GainIssue& issue);

// One key of a law's gains table ([controller.NAME] in stewartd.toml): the
// name a file and validate()'s issues use, and the member it is (a number or
// a 3-vector). Each law lists its keys once, in the order describe() writes
// them (proposed_gain_keys(), pid_gain_keys(), as_gain_keys()); the loader,
// describe() and validate() all take the names from that list.
template <typename Gains>
struct GainKey {
  const char* key;
  double Gains::*number = nullptr;
  Vec3 Gains::*vector = nullptr;
};

template <typename Gains, std::size_t N>
constexpr const char* key_of(const GainKey<Gains> (&keys)[N], double Gains::*m) noexcept {
  for (const auto& k : keys)
    if (k.number == m) return k.key;
  return "?";
}
template <typename Gains, std::size_t N>
constexpr const char* key_of(const GainKey<Gains> (&keys)[N], Vec3 Gains::*m) noexcept {
  for (const auto& k : keys)
    if (k.vector == m) return k.key;
  return "?";
}

class Controller {
 public:
  virtual ~Controller() = default;
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // One control cycle. Checks every input is finite, clamps dt, runs the law,
  // checks the output; see ControlStatus for what a fault does.
  ControlOutput step(const LegMeasurement& m, const LegReference& ref, double dt) noexcept;
  // Same, with the platform state the A-S baseline needs.
  ControlOutput step(const LegMeasurement& m, const LegReference& ref, const PlatformContext& ctx,
                     double dt) noexcept;

  // Back to the configured initial state (initial gains, integrals zero).
  virtual void reset() noexcept = 0;
  // Tell the law the force that holds the platform right now (e.g. the drives'
  // force readings at enable, or a static load estimate) so that its first
  // output does not drop the load. PID: integrator preload; proposed: the
  // adaptive bias term; A-S ignores it (its model carries the load).
  virtual void preload(const LegVec& holding_force) noexcept = 0;

  virtual const char* name() const noexcept = 0;
  virtual bool requires_platform_context() const noexcept { return false; }
  const ControllerView& view() const noexcept { return view_; }

 protected:
  Controller() = default;
  // The law itself; inputs are finite and dt is in [0, kMaxDt]. ctx is null
  // when the caller gave none. Writes the force, returns kOk/kSaturated or a
  // fault; must update its state only when it returns a non-fault status and
  // only after computing the force.
  virtual ControlStatus compute(const LegMeasurement& m, const LegReference& ref,
                                const PlatformContext* ctx, double dt, LegVec& force) noexcept = 0;

  ControllerView view_;

 private:
  ControlOutput run(const LegMeasurement& m, const LegReference& ref, const PlatformContext* ctx,
                    double dt) noexcept;
};

}  // namespace stewart::control
