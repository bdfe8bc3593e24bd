// The simulated-plant backend of the HAL: six simulated drives on a Plant,
// with the sensor model of the drives (position quantisation, seeded noise,
// feedback latency in control cycles, the velocity exact or estimated from
// the reported positions as the CAN master does), and a Clock on simulated
// time.
//
// The firmware sees only hal::Actuators and hal::Clock, so it cannot tell this
// backend from the CAN drives. SimClock::sleep_until() advances the plant to
// the deadline, so a simulation runs faster than real time; with a pace
// factor it sleeps on the wall clock as well.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "stewart/estimation/velocity_observer.hpp"
#include "stewart/hal/actuators.hpp"
#include "stewart/sim/drive_mechanics.hpp"
#include "stewart/sim/plant.hpp"

namespace stewart::sim {

class SimClock final : public hal::Clock {
 public:
  // pace <= 0: as fast as possible; 1: wall-clock time; 2: twice as fast, etc.
  explicit SimClock(Plant& plant, double pace = 0.0) noexcept;
  std::int64_t now_ns() noexcept override;
  void sleep_until(std::int64_t deadline_ns) noexcept override;

 private:
  static std::int64_t now_ns_unpaced(const Plant& plant) noexcept;
  Plant& plant_;
  double pace_;
  std::int64_t wall_origin_ns_ = 0;
};

// What one simulated drive received in a cycle, as its CiA 402 twin would
// see it on the bus: the request in force (the controlword's meaning), the
// force commanded, and whether the loop wrote it this cycle or the backend
// repeated the last one (hal::Actuators' output contract). `state` is the
// drive's own state once the cycle's command took effect.
enum class DriveRequest : std::uint8_t { kDisable, kEnable, kQuickStop, kFaultReset };
struct DriveInput {
  DriveRequest request = DriveRequest::kDisable;
  hal::DriveState state = hal::DriveState::kDisabled;
  double force = 0.0;    // [N] the command (what a drive in kEnabled applies, before a fault knob's scaling)
  bool written = false;  // write() gave it this cycle (false: repeated, or no write needed)
};
// Called from end_cycle(), on the loop's thread: allocation-free, non-blocking.
class DriveInputObserver {
 public:
  virtual ~DriveInputObserver() = default;
  virtual void on_cycle(double plant_time, const std::array<DriveInput, kLegs>& in) noexcept = 0;
};

class SimActuators final : public hal::Actuators {
 public:
  // control_period: the loop's period; feedback latency is latency_cycles of
  // it (after a stalled loop the drives still deliver their latest sample),
  // and with [sim.sensor] velocity = "estimated" it is the velocity
  // observer's sample period (velocity_bandwidth_hz = 0: 1 / (8 period)).
  explicit SimActuators(Plant& plant, double control_period = 1e-3) noexcept;

  hal::RequestResult request_enable() noexcept override;
  void disable() noexcept override;
  double brake_engage_time() const noexcept override { return mechanics_[0].brake_engage_delay(); }
  void quick_stop() noexcept override;
  bool hold_brakes(bool closed) override;
  // A worn brake: it holds `factor` x its capacity (2 x the force limit) before it slips.
  void weaken_brake(int leg, double factor) noexcept;
  hal::RequestResult request_fault_reset() noexcept override;
  void read(hal::Feedback& out) noexcept override;
  void write(const hal::Command& cmd) noexcept override;
  // The output contract (hal/actuators.hpp): a commanded cycle without
  // write() keeps the last command once (it is what the plant gets until the
  // next write), a second one in a row quick-stops every drive.
  void end_cycle() noexcept override;
  hal::OutputCounters output_counters() const noexcept override { return output_; }
  // What the drives received, cycle by cycle (tests, stewartd --drive-record).
  void set_observer(DriveInputObserver* o) noexcept { input_observer_ = o; }

  // Drives that are not enabled hold their leg with a holding brake (a stiff
  // spring-damper about the length where the brake engaged).
  //
  // Fault knobs for tests: latch a drive fault on one leg (it stops producing
  // force, its brake engages, it reports kFault with `code`), or make a leg's
  // feedback stop updating.
  void inject_drive_fault(int leg, std::uint16_t code, bool persistent = false) noexcept;
  void freeze_feedback(int leg, bool frozen) noexcept;
  // The next sample of `leg` reads `offset` metres off (one glitch), or
  // every sample reads NaN while `on`.
  void glitch_position(int leg, double offset) noexcept;
  // From now on the samples of `leg` run off at `rate` m/s (an encoder that
  // drifts: no jump, a reading that leaves the truth).
  void drift_position(int leg, double rate) noexcept;
  // The drive of `leg` leaves "operation enabled" on its own (brake engages).
  void drop_enable(int leg) noexcept;
  void report_nan(int leg, bool on) noexcept;
  // The drive of `leg` (-1: every leg) reports its DC link low (a CAN
  // drive's EMCY 0x3220 warning: hal::LegFeedback::power_warning) and goes
  // on holding its leg, until restore_power() (the CAN drive's EMCY 0000,
  // or its 0x6079 back above [can.drive] dc_link_min): a reset does not clear it.
  void warn_undervoltage(int leg) noexcept;
  void restore_power(int leg) noexcept;
  // From now on the samples of `leg` arrive `cycles` control cycles later
  // than the others (on top of the sensor latency; 0 = on time again), each
  // with the stamp of when it was taken: a drive whose frames are delayed.
  void delay_feedback(int leg, int cycles) noexcept;
  // The leg seizes (or its brake did not release): from now on its brake
  // holds it at the length it has now, while the drive goes on reporting
  // "operation enabled" and taking commands that move nothing.
  void seize(int leg) noexcept;
  // The drive applies `factor` x the commanded force (a wrong torque scaling:
  // 0x6076 misconfigured, a gearbox ratio entered wrong); leg -1: every leg.
  void scale_force(int leg, double factor) noexcept;
  // The drive of `leg` (-1: every leg) takes `seconds` of plant time to reach
  // "operation enabled" after request_enable() (brake release, a slow
  // firmware): it reports "disabled" until then.
  void delay_enable(int leg, double seconds) noexcept;

  Plant& plant() noexcept { return plant_; }

 private:
  void apply_drive_side_forces() noexcept;

  Plant& plant_;
  double period_;
  SensorConfig sensor_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::array<hal::DriveState, kLegs> state_{};
  std::array<std::uint16_t, kLegs> fault_code_{};
  std::array<bool, kLegs> frozen_{};
  std::array<bool, kLegs> persistent_{};
  std::array<double, kLegs> glitch_{};
  std::array<double, kLegs> drift_rate_{};   // [m/s] see drift_position()
  std::array<double, kLegs> drift_since_{};  // [s plant time]
  std::array<bool, kLegs> nan_{};  // fault survives request_fault_reset()
  std::array<bool, kLegs> power_warning_{};  // see warn_undervoltage()
  std::array<int, kLegs> extra_delay_{};  // [cycles] per leg, see delay_feedback()
  LegVec force_scale_ = LegVec::Ones();   // see scale_force()
  LegVec enable_delay_ = LegVec::Zero();  // [s] see delay_enable()
  LegVec enable_at_ = LegVec::Constant(-1.0);  // [s plant time] a pending enable; < 0: none
  std::array<std::uint32_t, kLegs> sequence_{};
  // velocity = "estimated": each leg's velocity from its reported positions,
  // one sample per read() that takes a new one (a frozen leg takes none).
  bool estimated_ = false;
  std::array<estimation::VelocityObserver, kLegs> observer_{};
  // Latency line: ring of past samples, newest at head_.
  std::array<hal::Feedback, SensorConfig::kMaxLatency + 1> history_{};
  std::array<std::int64_t, SensorConfig::kMaxLatency + 1> history_time_{};
  int head_ = 0;
  int filled_ = 0;
  hal::Feedback last_out_{};
  LegVec command_ = LegVec::Zero();
  // What each drive does to its leg: force, quick-stop hold or holding
  // brake (the drive model drive_sim::SimulatedDrive uses too), seized or not.
  std::array<DriveMechanics, kLegs> mechanics_{};
  // The output contract: the drives are commanded (enable accepted, no
  // disable or quick stop since), this cycle's write, the run of cycles
  // without one, and what the drives were asked this cycle.
  bool commanded_ = false;
  bool wrote_ = false;
  int unwritten_run_ = 0;
  hal::OutputCounters output_;
  std::array<DriveRequest, kLegs> request_{};
  bool reset_edge_ = false;
  DriveInputObserver* input_observer_ = nullptr;
};

}  // namespace stewart::sim
