// The firmware runtime: the state machine, the per-cycle checks, the
// reference, the controller and the output limits, on top of the HAL.
//
//   BOOT -> PARKED -> ENGAGING -> ENGAGED -> PARKING -> PARKED
//   any hard fault -> SAFE_STOP -> PARKED   (legs still controllable)
//                  -> FAULT_HOLD            (they are not: drives hold on their own;
//                                            also when the loop cannot be trusted:
//                                            oscillation, following error, monitors.hpp)
//
// The states that move the platform have phases (Phase):
//   ENGAGING   waiting_for_drives -> rising (park -> neutral)
//   ENGAGED    approaching (neutral -> the reference's start) -> tracking
//   PARKING,
//   SAFE_STOP  decelerating -> settling (SAFE_STOP: settle_time at rest) -> descending (to park)
// Each has one step function in runtime.cpp; enter() sets state and phase.
//
// cycle() is the whole real-time path: read feedback -> checks -> commands
// -> the state's step (reference: trajectory or setpoints, limits) -> IK ->
// controller -> the output guard -> write -> end_cycle. It keeps the HAL's
// output contract (hal/actuators.hpp): while the drives are commanded every
// cycle writes one command -- the law's forces, or the hold while the drives
// come up; where the law cannot run (feedback it cannot trust, a non-finite
// force) the fault it latches quick-stops the drives in the same cycle, and
// nothing is written. Drive requests (enable, fault reset)
// are noexcept calls that answer with a code and complete over the next
// cycles (hal/actuators.hpp). It never allocates, locks, throws or logs; faults are values
// (FaultRecord), latched, reported once through the log record and the
// `fault_latched()` edge, and cleared only by an operator reset once their
// cause is gone. The loop timing (deadlines, overruns) lives in loop.hpp.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "stewart/control/controller.hpp"
#include "stewart/control/friction.hpp"
#include "stewart/runtime/identification_record.hpp"
#include "stewart/control/hold.hpp"
#include "stewart/control/step.hpp"
#include "stewart/hal/actuators.hpp"
#include "stewart/runtime/commands.hpp"
#include "stewart/runtime/config.hpp"
#include "stewart/runtime/faults.hpp"
#include "stewart/runtime/log_record.hpp"
#include "stewart/runtime/monitors.hpp"
#include "stewart/runtime/motion.hpp"
#include "stewart/runtime/safety.hpp"

namespace stewart::runtime {

// The phase of the state (see the top of this file); kNone in BOOT, PARKED
// and FAULT_HOLD.
enum class Phase : std::uint8_t {
  kNone,
  kWaitingForDrives,  // ENGAGING: enable requested, until every drive reports "operation enabled"
  kRising,            // ENGAGING: park -> neutral
  kApproaching,       // ENGAGED: neutral -> the reference's start pose
  kTracking,          // ENGAGED: following the reference
  kDecelerating,      // PARKING, SAFE_STOP: every axis brought to rest together
  kSettling,          // PARKING, SAFE_STOP: at rest (SAFE_STOP: for settle_time)
  kDescending,        // PARKING, SAFE_STOP: down to the park pose
  kBraking,           // PARKING, SAFE_STOP: drives disabled, their brakes closing (hal::Actuators::brake_engage_time())
};
const char* to_string(Phase p) noexcept;

// Where ENGAGED takes its reference from.
class ReferenceSource {
 public:
  virtual ~ReferenceSource() = default;
  // Raw reference at time t since ENGAGED began; false when there is none
  // (stream lost): the runtime holds, then parks (watchdog.reference_*).
  virtual bool sample(double t, PoseSample& out) noexcept = 0;
  // True when the source has nothing more to give (a finished trajectory).
  virtual bool finished(double t) const noexcept = 0;
};

// A trajectory as a reference source (scripted runs).
class TrajectorySource final : public ReferenceSource {
 public:
  explicit TrajectorySource(const trajectory::Trajectory& traj) noexcept : traj_(traj) {}
  bool sample(double t, PoseSample& out) noexcept override {
    out = traj_.sample(t);
    return true;
  }
  bool finished(double t) const noexcept override { return t > traj_.duration(); }

 private:
  const trajectory::Trajectory& traj_;
};

// Counters for the status line, the log footer and tests.
struct RuntimeCounters {
  std::uint64_t cycles = 0;
  std::uint64_t controller_saturated = 0;
  std::uint64_t output_clamped = 0;   // cycles a force was clamped to the force limit
  std::uint64_t faults = 0;           // faults latched
  std::uint64_t commands = 0;         // operator commands taken (each posted kind once per cycle)
  std::uint64_t commands_superseded = 0;  // dropped for a stop or park of the same cycle (also counted in refusals)
  std::uint64_t refusals = 0;         // engage, reset and rescue commands refused (the newest: Runtime::last_refusal())
  std::uint64_t rescues = 0;          // rescue lowerings started
  // Commanded cycles (hal/actuators.hpp, contract 2) that wrote nothing: a
  // defect of the runtime, which the backend answers by repeating the last
  // command and then a quick stop. Tests hold it at 0.
  std::uint64_t unwritten = 0;
  LimiterEvents limiter;
};

class Runtime {
 public:
  // Configure: everything that allocates happens here. `reference` may be
  // null (no reference: ENGAGED holds neutral). `io`: the backend's safety
  // lines ([safety], safety.hpp), configured already; null when the
  // configuration has none (with lines configured that is an error()).
  Runtime(const RuntimeConfig& cfg, hal::Actuators& actuators, ReferenceSource* reference, hal::DigitalIo* io = nullptr);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Why the configuration cannot run (empty when it can): e.g. a bad controller.
  const std::string& error() const noexcept { return error_; }

  // One control cycle at loop time now_ns (the Clock's now at the deadline).
  void cycle(std::int64_t now_ns) noexcept;

  // Operator commands: posted from any thread (lock-free), taken by the next
  // cycle. None is lost: each is a bit of a pending set, and the next cycle
  // takes the whole set in priority order, stop first, then park, reset and
  // engage. What a stop or park of the same cycle would undo is dropped
  // (counted in counters().commands_superseded): a reset beside a stop, an
  // engage beside a stop or a park. The command that moves the platform less
  // wins, whoever posted last.
  void post(OperatorCommand c) noexcept {
    pending_.fetch_or(command_bit(c), std::memory_order_acq_rel);
  }
  // The loop reports timing faults here (overruns); latched like any other.
  void raise(Fault f, int leg, std::uint32_t code, std::int64_t now_ns) noexcept;
  // The loop's timing of the cycle that just ran, for its record: its work
  // [us, CLOCK_MONOTONIC] and the overruns so far (loop.hpp).
  void note_timing(double cycle_us, std::uint32_t overruns) noexcept {
    rec_.cycle_us = cycle_us;
    rec_.overruns = overruns;
  }

  // The newest refused command (commands.hpp), for messages.
  struct Refused {
    OperatorCommand command = OperatorCommand::kNone;
    CommandRefusal reason = CommandRefusal::kNone;
    std::int8_t leg = -1;
    std::uint32_t code = 0;
    std::int64_t stamp_ns = 0;
  };
  const Refused& last_refusal() const noexcept { return refused_; }
  // A scripted run whose engage was refused (it ends without moving).
  bool script_refused() const noexcept { return script_refused_; }

  State state() const noexcept { return state_; }
  Phase phase() const noexcept { return phase_; }
  const FaultRecord& fault() const noexcept { return fault_; }
  // Each leg's Coulomb friction fed forward now [N]: [controller]
  // friction_compensation, then what the online identification found.
  const LegVec& friction_estimate() const noexcept { return friction_.estimate(); }
  // The payload identified on line ([controller] payload_forgetting_time,
  // control/payload.hpp): the platform mass [kg] it found (the configured one
  // until enough quasi-static motion has excited it), and the mass the model
  // feedforward uses now.
  const control::PayloadEstimator& payload() const noexcept { return friction_.payload(); }
  // Before the loop starts: the identification starts from an earlier run's
  // record (identification_record.hpp) instead of the configured values.
  // Only an identification that is on starts from it (a fixed
  // friction_compensation, or the payload with payload_forgetting_time 0,
  // stays the configured value).
  void seed_identification(const IdentificationRecord& r) noexcept {
    if (friction_.payload().adapts()) friction_.payload().restart(r.platform_mass, r.platform_com);
    if (friction_.adapts()) friction_.seed_friction(r.friction);
  }
  // The bound every force sent to the drives is held within [N].
  double force_limit() const noexcept { return force_limit_; }
  double period() const noexcept { return dt_; }  // [s]
  // The hold while the drives come up, as derived for the installation.
  const control::HoldGains& hold_gains() const noexcept { return hold_.gains(); }
  // True for exactly one cycle after a fault was latched (report it once).
  bool fault_latched() const noexcept { return fault_edge_; }
  const LogRecord& record() const noexcept { return rec_; }
  const RuntimeCounters& counters() const noexcept { return counters_; }
  // The scripted run is over: the reference finished and the platform
  // parked, or a fault left it in FAULT_HOLD (nobody is there to reset it).
  bool script_done() const noexcept { return script_done_; }
  // The platform is at rest: PARKED (on its brakes), or FAULT_HOLD once every
  // leg with live feedback has been slower than kRestVelocity for kRestTime
  // (the drives' own stop has finished), or FAULT_HOLD for kHoldLinger
  // whatever the legs report. stewartd leaves only at rest.
  bool at_rest() const noexcept { return at_rest_; }
  static constexpr double kRestVelocity = 0.002;  // [m/s]
  static constexpr double kRestTime = 0.1;        // [s]
  static constexpr double kHoldLinger = 3.0;      // [s]
  // Worst |eps| and |dq| while in SAFE_STOP (the synchronisation during a stop).
  double worst_stop_sync_error() const noexcept { return worst_stop_eps_; }
  double max_abs_dq_engaged() const noexcept { return max_dq_engaged_; }
  // Cycles max_abs_dq_engaged() was taken over (0: the run never tracked).
  std::uint64_t tracking_cycles() const noexcept { return tracking_cycles_; }
  // ENGAGED and following the reference (not on the approach to its start
  // pose): the cycles max_abs_dq_engaged() is taken over.
  bool tracking() const noexcept { return state_ == State::kEngaged && phase_ == Phase::kTracking; }
  const control::Controller& controller() const noexcept { return *controller_; }
  const SafetyMonitor& safety() const noexcept { return safety_; }
  // The outputs' states (bit i: output i's role is on), as written last.
  std::uint32_t outputs() const noexcept { return outputs_; }
  int safety_outputs() const noexcept { return static_cast<int>(cfg_.safety.outputs.size()); }
  // Parks completed this run (any thread: stewartd counts them into the
  // brake-test record, [safety] brake_test_every_parks), and the record's
  // count when the runtime started (-1: no record).
  std::uint32_t parks() const noexcept { return parks_.load(std::memory_order_relaxed); }
  int brake_test_parks_since() const noexcept { return brake_test_parks_since_.load(std::memory_order_acquire); }
  // The parks since the last test passed (the record's count at start plus
  // this run's parks since then; -1: no test recorded), any thread.
  int parks_since_test() const noexcept;
  // A holding-brake test is due ([safety] brake_test_every_parks): engage is
  // refused with kBrakeTestDue and `code` (the parks, kNoBrakeTest,
  // kParkCountLost). False when brake_test_every_parks is 0.
  bool brake_test_due(std::uint32_t* code = nullptr) const noexcept;
  bool brake_test_failed_latched() const noexcept { return brake_test_failed_; }
  // The loop's maintenance window (loop.hpp), on the loop's thread between
  // cycles: whether the drives may be handed over now (PARKED at rest, no
  // fault, no command waiting, every drive disabled and trusted, every
  // safety line heard and closed); what a brake test run in it did to the
  // record (pass: the parks count from 0 again; fail: engage refused, as
  // after a failed record); and each of its cycles for the record (state
  // `shown`, the legs as they are, the forces commanded, the test's lines).
  bool ready_for_maintenance() const noexcept;
  void brake_test_done(bool pass) noexcept;
  // The window's test could not start: a scripted run's engage no longer waits for it (and is refused).
  void brake_test_not_started() noexcept { brake_test_not_started_ = true; }
  void note_maintenance_cycle(State shown, const hal::Feedback& fb, const hal::Command& cmd, std::int64_t now_ns,
                              std::uint32_t safety_open, std::uint32_t safety_unknown) noexcept;
  // A stop is waiting for the next cycle (a maintenance window ends for it).
  bool stop_pending() const noexcept {
    return (pending_.load(std::memory_order_acquire) & command_bit(OperatorCommand::kStop)) != 0;
  }
  // A park could not be written to the record (any thread): a restart
  // would forget it, so engage is refused from now on (brake-test-due).
  void park_count_lost() noexcept { park_count_lost_.store(true, std::memory_order_relaxed); }

  // Scripted run: engage at start, park when the reference is finished.
  // Turning it off hands the runtime to an operator (and the loop runs on).
  void set_scripted(bool on) noexcept {
    scripted_ = on;
    if (!on) script_done_ = false;
  }

 private:
  // What a state's step gives the rest of the cycle.
  struct Step {
    PoseSample ref;      // the platform reference of this cycle
    bool drive = false;  // the legs are driven (the law runs and its forces are written)
  };
  // The drives' power as requested by the runtime.
  enum class Power : std::uint8_t {
    kOff,        // disabled (or never enabled)
    kRequested,  // enable requested, not yet confirmed by every drive
    kOn,         // every drive confirmed "operation enabled"
    kQuickStop,  // quick stop requested: the drives hold on their own (FAULT_HOLD)
  };
  // hal/actuators.hpp's "commanded": this cycle must write.
  bool commanded() const noexcept { return power_ == Power::kRequested || power_ == Power::kOn; }
  void quick_stop() noexcept;
  void refuse(OperatorCommand c, CommandRefusal why, int leg, std::uint32_t code, std::int64_t now_ns) noexcept;
  void check_safety(std::int64_t now_ns) noexcept;
  void write_outputs() noexcept;
  // Why an engage cannot be taken for the safety inputs (kNone: it can), with the input in `input`.
  CommandRefusal safety_refusal(int& input) const noexcept;
  void emergency_stop(int input, std::int64_t now_ns) noexcept;
  void rescue(std::int64_t now_ns) noexcept;
  // The fault a leg's feedback would latch now (kNone: every leg trusted), and the leg.
  Fault untrusted(int& leg, std::int64_t now_ns) const noexcept;
  static bool rescue_allowed(Fault f) noexcept;

  void enter(State s, Phase p, std::int64_t now_ns) noexcept;
  // The reference through the limiter, stepped through the periods since the
  // last cycle (a late cycle's skipped deadlines: ReferenceLimiter::step).
  PoseSample limit(const PoseSample& raw) noexcept { return limiter_.step(raw, periods_); }
  void start_stop(State s, std::int64_t now_ns) noexcept;  // PARKING or SAFE_STOP from the current reference
  void read_feedback() noexcept;
  bool check_feedback(std::int64_t now_ns) noexcept;
  control::LegMeasurement measure(std::int64_t now_ns) noexcept;
  void take_commands(std::int64_t now_ns) noexcept;
  void handle_command(OperatorCommand c, std::int64_t now_ns) noexcept;
  void finish_reset(std::int64_t now_ns) noexcept;
  // Every drive reports "operation enabled" in a sample from after the
  // enable; past enable_timeout (t: the state's time) not: drive-disabled.
  bool drives_came_up(double t, std::int64_t now_ns) noexcept;
  Step step_engaging(double t, std::int64_t now_ns) noexcept;
  Step step_engaged(double t) noexcept;
  Step step_stopping(double t, std::int64_t now_ns) noexcept;
  void disable_and_park(std::int64_t now_ns) noexcept;
  void parked(std::int64_t now_ns) noexcept;
  PoseSample reference(double t) noexcept;
  LegMotion align_reference(const LegMotion& want, std::int64_t now_ns) noexcept;
  bool write_hold(const control::LegMeasurement& meas, LegVec& force, std::int64_t now_ns) noexcept;
  bool control_and_write(const control::LegMeasurement& meas, const LegMotion& aligned, const PoseSample& ref,
                         LegVec& force, std::int64_t now_ns) noexcept;
  bool write_forces(LegVec& force, std::int64_t now_ns) noexcept;
  LegVec cmd_force() const noexcept {
    LegVec f;
    for (int i = 0; i < kLegs; ++i) f[i] = cmd_.force[static_cast<std::size_t>(i)];
    return f;
  }
  void record(const control::LegMeasurement& meas, const LegMotion& want, const LegMotion& aligned,
              const PoseSample& ref, const LegVec& force, std::int64_t now_ns) noexcept;
  bool cause_gone() const noexcept;
  void update_rest(std::int64_t now_ns) noexcept;
  static bool controllable(Fault f) noexcept;

  RuntimeConfig cfg_;
  hal::Actuators& act_;
  ReferenceSource* source_;
  std::unique_ptr<control::Controller> controller_;
  std::unique_ptr<Dynamics> model_;  // the A-S baseline's context, the hold's static forces, the friction's model
  std::string error_;
  ReferenceLimiter limiter_;
  double dt_;
  double force_limit_;

  State state_ = State::kBoot;
  Phase phase_ = Phase::kNone;
  std::int64_t state_since_ns_ = 0;
  std::optional<std::int64_t> start_ns_;  // the first cycle's time
  FaultRecord fault_;
  bool fault_edge_ = false;
  static constexpr std::uint8_t command_bit(OperatorCommand c) noexcept {
    return static_cast<std::uint8_t>(c == OperatorCommand::kNone ? 0u : 1u << static_cast<unsigned>(c));
  }
  std::atomic<std::uint8_t> pending_{0};  // a set of command_bit()s
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free);
  bool scripted_ = false;
  bool script_done_ = false;
  Power power_ = Power::kOff;
  // After the enable request, the drives' statuswords take a few cycles to
  // say "operation enabled" (longer over CAN); ENGAGING waits for all six,
  // counting only samples taken after this instant.
  std::int64_t enabled_at_ns_ = 0;
  // A reset was asked for and the drives' faults were reset: the fault is
  // cleared once the feedback shows the cause gone, before this instant.
  std::optional<std::int64_t> reset_until_ns_;
  static constexpr std::int64_t kResetWindow = 200'000'000;  // [ns]
  // The drives were disabled; their brakes hold from this instant (Phase::kBraking).
  std::int64_t brakes_hold_at_ns_ = 0;

  // Per-cycle data.
  hal::Feedback fb_{};
  hal::Command cmd_{};
  std::array<std::uint32_t, kLegs> last_seq_{};
  std::array<bool, kLegs> fresh_{};  // a new sample of the leg arrived this cycle
  bool wrote_last_cycle_ = false;     // forces were written in the previous cycle
  // Each leg's Coulomb friction, fed forward and identified on line
  // ([controller] friction_*), and the hold while the drives come up
  // (firmware/control: friction.hpp, hold.hpp).
  control::FrictionCompensation friction_;
  control::LegHold hold_;
  std::unique_ptr<control::ControlStep> step_;  // the law and the friction (made with the law)
  LegVec last_q_ = LegVec::Zero();
  std::array<std::int64_t, kLegs> last_stamp_{};
  bool have_last_q_ = false;
  Pose pose_;           // measured, from FK
  MovePath move_;       // engage / park / approach / descend
  StopPath stop_;
  double engaged_t0_ = 0.0;                // when the reference clock started [s, state time]
  std::optional<double> ref_missing_since_;  // state time the reference stream was lost
  double stop_settle_t_ = 0.0;             // state time the descent began

  // The leg reference of the last kRefHistory cycles, newest at
  // ref_hist_head_: a sample is compared with the reference of its own instant.
  static constexpr int kRefHistory = ControllerConfig::kMaxFeedbackDelayCycles + 2;
  std::array<LegMotion, kRefHistory> ref_hist_{};
  int ref_hist_head_ = 0;
  int ref_hist_filled_ = 0;
  Monitors monitors_;  // following error, oscillation (monitors.hpp)

  // The safety lines (safety.hpp).
  hal::DigitalIo* io_ = nullptr;
  SafetyMonitor safety_;
  std::array<hal::InputLevel, kMaxSafetyInputs> levels_{};
  std::array<bool, kMaxSafetyOutputs> out_levels_{};
  std::uint32_t outputs_ = 0;

  LogRecord rec_{};
  RuntimeCounters counters_;
  Refused refused_;
  bool script_refused_ = false;
  bool rescuing_ = false;  // PARKING: the rescue lowering (from FAULT_HOLD, the fault still latched)
  bool script_engage_ = false;  // a scripted run's engage, waiting for its safety lines to be heard
  bool brake_test_failed_ = false;  // [safety] brake_test_record says the last test failed: engage refused
  std::atomic<int> brake_test_parks_since_{-1};  // the record's parks since its test (-1: no record); 0 after a test passed here
  std::optional<std::int64_t> last_cycle_ns_;  // the previous cycle's loop time
  int periods_ = 1;                            // periods since it (1, or more after a late cycle)
  bool brake_test_not_started_ = false;  // the maintenance window's test could not start
  std::atomic<std::uint32_t> parks_at_test_{0};  // parks_ when a test run here passed
  std::atomic<std::uint32_t> parks_{0};  // PARKED reached after a park, a safe stop or a rescue, this run
  std::atomic<bool> park_count_lost_{false};  // a park could not be counted into the record: engage refused
  double worst_stop_eps_ = 0.0;
  bool at_rest_ = false;
  std::optional<std::int64_t> still_since_ns_;  // FAULT_HOLD: since when no live leg moves
  double max_dq_engaged_ = 0.0;
  std::uint64_t tracking_cycles_ = 0;
};

}  // namespace stewart::runtime
