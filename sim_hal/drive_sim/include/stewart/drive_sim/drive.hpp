// One simulated CiA 402 servo drive in cyclic synchronous torque mode, as
// seen from the CAN bus: the CiA 301 node it is (SimulatedNode: object
// dictionary, SDO server, NMT slave, heartbeat producer and consumer,
// EMCY producer, four RPDOs and four TPDOs mapped the way the master writes
// them, synchronous or event-driven), the CiA 402 power state machine
// (canopen::DrivePowerMachine), its digital inputs 0x60FD (the home switch,
// and the limit switches, interlock and STO bits the fault knobs set), and
// the communication watchdog of docs/can-backend.md (master heartbeat lost
// -> EMCY 0x8130, no SYNC/RPDO for 5 periods while enabled -> EMCY 0x8250;
// both quick stop the drive, then it drops to "switch on disabled").
//
// Pure protocol and drive logic: no transport, no clock, no plant. Frames go
// out through a FrameSink; time comes in as `now` [s] on the drive clock the
// owner keeps (DriveSimulator: simulated time while SYNCs flow). The physics
// side is actuator_force() (what the drive applies to its leg: the target
// torque scaled to a force, a position hold in quick stop, or the holding
// brake: sim::DriveMechanics, the model sim::SimActuators uses) and transmit() (feedback
// sampled from the plant). Everything after construction is allocation-free.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "stewart/can/frame.hpp"
#include "stewart/canopen/canopen.hpp"
#include "stewart/canopen/cia402.hpp"
#include "stewart/canopen/scaling.hpp"
#include "stewart/drive_sim/node.hpp"
#include "stewart/sim/drive_mechanics.hpp"

namespace stewart::drive_sim {

// The drive's units are the master's (stewart/canopen/scaling.hpp):
// max_torque_permille is 0x6072 at power-on, rated_torque 0x6076.
using canopen::DriveScaling;

struct DriveSettings {
  std::uint8_t node = 1;
  DriveScaling scaling;
  std::uint16_t heartbeat_ms = 20;   // 0x1017 at power-on and after a reset
  double sync_period = 1e-3;         // [s] the SYNC period while 0x1006 is 0
  int watchdog_periods = 5;          // no SYNC / RPDO for this many periods while enabled -> EMCY 0x8250
  double comm_stop_hold = 0.05;      // [s] quick stop after a communication loss, then "switch on disabled"
  double brake_capacity = 3.4e4;     // [N] holding brake force limit (SimActuators: 2 x the force limit)
  double brake_engage_delay = 0.0;   // [s] from letting go of the leg to the brake holding ([sim.drive])
  double dc_link = 560.0;            // [V] 0x6079 (a 400 V three-phase drive's rectified mains) until --fault dc-link
  std::uint32_t device_type = 0x00020192;     // 0x1000: CiA 402, servo drive
  std::uint32_t supported_modes = (1u << 5) | (1u << 7) | (1u << 8) | (1u << 9);  // 0x6502: homing, CSP, CSV, CST
  // Homing (mode 6, methods 19, 21, 37): the leg length [m] at which the
  // leg's home switch turns on, active above it (0: no switch), and the
  // encoder. An incremental one counts from 0 wherever the leg is at power-on
  // (and at a reset of the application: NMT reset node) until homing sets
  // it; an absolute one counts from zero_offset from the start. Homing sets
  // either so that the home position reads 0x607C.
  double home_switch = 0.0;
  bool incremental_encoder = false;
  std::uint32_t vendor_id = 0x00535457;  // 0x1018 sub 1 ("STW")
  std::uint32_t product_code = 0x00000402;
  std::uint32_t revision = 0x00010000;
  // Visible strings, read by segmented upload (longer than 4 bytes).
  const char* device_name = "stewart-drive-sim";  // 0x1008
  const char* hardware_version = "simulated";     // 0x1009
  const char* software_version = "0.1.0";         // 0x100A
  // false: its boot-up message never reaches the master (sent before the
  // master listened, or lost): only an SDO probe of 0x1000 finds it.
  bool sends_boot_up = true;
};

// The plant's truth for one leg at a SYNC, and what the drive does to it:
// the one drive mechanics model of the sim backend too.
using sim::LegSample;
using sim::Mechanics;

using DriveCounters = NodeCounters;

class SimulatedDrive final : public SimulatedNode {
 public:
  static constexpr int kMaxDelayedFrames = 512;
  // Manufacturer-specific: two UNSIGNED32 of user data (sub 1, 2), kept
  // until a reset of the application, as drives keep an installation's
  // values; what a DCF writes at boot (firmware/config/drives/).
  static constexpr std::uint16_t kUserData = 0x2000;

  SimulatedDrive(const DriveSettings& settings, FrameSink& sink) noexcept;

  // Power on: every object to its default, boot-up message, pre-operational.
  void power_on(double now) noexcept;
  // SYNC k: applies the RPDOs received since SYNC k-1, steps the power
  // machine, runs the watchdog. (on_frame() takes a SYNC only as a frame;
  // the owner calls this when the cycle runs.)
  void on_sync(double now) noexcept;
  // The force this drive applies to its leg from now (`now` [s]) until the next SYNC.
  double actuator_force(const LegSample& s, double now) noexcept;
  // Samples the feedback at this SYNC and sends the TPDOs due.
  void transmit(const LegSample& s, double now) noexcept;
  // Timers between SYNCs: heartbeat producer, master-heartbeat consumer,
  // watchdog, event-driven TPDOs (0x60FD in TPDO3 changed, its event timer).
  void tick(double now) noexcept;

  // Fault knobs.
  void raise_fault(std::uint16_t code, bool persistent) noexcept;
  // The DC link low (CiA 402 EMCY 0x3220, "DC link undervoltage") as a
  // warning: the drive stays in its power state and goes on holding its leg.
  void warn_undervoltage() noexcept { send_emcy(0x3220); }
  // The DC-link voltage 0x6079 reads `volts` from now on (--fault dc-link:
  // the mains gone and the capacitors or a UPS running down, with no EMCY).
  void set_dc_link(double volts) noexcept { dc_link_mv_ = volts <= 0.0 ? 0u : static_cast<std::uint32_t>(volts * 1e3 + 0.5); }
  // A worn holding brake: it holds `factor` x its capacity before it slips
  // (--fault brake-slip; the brake test must fail it).
  void weaken_brake(double factor) noexcept { mech_.set_brake_capacity(factor * settings_.brake_capacity); }
  // CiA 402 0x60FE sub 1 bit 0 "set brake", enabled by sub 2 (bit mask) bit 0:
  // the brake stays closed whatever the power state (the brake test).
  bool brake_set() const noexcept { return (outputs_ & outputs_mask_ & 1u) != 0; }
  // "Enable operation" takes `seconds` of drive time to take effect (it stays
  // "switched on" meanwhile), as a drive that releases its brake first.
  void enable_delay(double seconds) noexcept { enable_delay_ = seconds; }
  void drop_tpdos_until(double t) noexcept { drop_until_ = t; }
  void delay_tpdos(int periods) noexcept;
  // The next sample sent reports the position `metres` off (one glitch).
  void glitch_position(double metres) noexcept { glitch_ = metres; }
  // From the next sample on, the positions sent run off at `rate` m/s (an
  // encoder that drifts or slips: no jump, a reading that leaves the truth).
  void drift_position(double rate) noexcept {
    drift_rate_ = rate;
    drift_started_ = false;
  }
  // The leg seizes (or its brake did not release): from now on the brake
  // holds it at `position` (where it is; where the brake already holds it if
  // it is on), whatever the power state, which goes on saying "operation
  // enabled" and taking torque targets that move nothing.
  void seize(double position) noexcept;
  // The motor makes `factor` x the torque commanded (a wrong torque scaling:
  // 0x6076 misconfigured, a gearbox ratio entered wrong).
  void scale_torque(double factor) noexcept { torque_factor_ = factor; }
  // 0x60FD bit `bit` (0..31) reads `level` from now on, whatever the drive
  // would report there itself (bit 2: its home switch), until set again: a
  // limit switch reached (bits 0, 1), the interlock (bit 3), STO active
  // (bit 31 on Beckhoff drives). A wired input: NMT resets keep it.
  void set_digital_input(int bit, bool level) noexcept;

  // 0x60FD as the drive reports it now.
  std::uint32_t digital_inputs() const noexcept;
  canopen::PowerState power_state() const noexcept { return machine_.state(); }
  // The controlword the power machine applied last (0x6040).
  std::uint16_t controlword() const noexcept { return machine_.last_controlword(); }
  std::uint16_t statusword() const noexcept;
  std::int16_t target_torque() const noexcept { return target_torque_; }
  // An RPDO came since the SYNC before the last one and was applied at the
  // last SYNC (false: the drive went on with what it had).
  bool rpdo_applied() const noexcept { return rpdo_applied_; }
  Mechanics mechanics() const noexcept;
  bool fault_active() const noexcept { return fault_code_ != 0; }
  double sync_period() const noexcept;  // 0x1006 when set, else the setting
  const DriveSettings& settings() const noexcept { return settings_; }

 private:
  struct Delayed {
    can::Frame f;
    std::uint64_t release = 0;  // sync count at which it goes out
  };

  // SimulatedNode: the CiA 402 objects and what the drive does with them.
  std::uint32_t app_info(std::uint16_t index, std::uint8_t sub, ObjInfo& out) const noexcept override;
  std::uint32_t app_read(std::uint16_t index, std::uint8_t sub) const noexcept override;
  std::uint32_t app_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, double now) noexcept override;
  void apply_rpdo(const canopen::PdoMap& map, std::span<const std::int64_t> values) noexcept override;
  void communication_defaults() noexcept override;
  void reset_application() noexcept override;
  std::uint8_t error_register() const noexcept override;
  void on_master_lost(double now) noexcept override { comm_loss(0x8130, now); }
  void on_master_back() noexcept override { comm_error_ = false; }
  void send_tpdo(const can::Frame& f) noexcept override;

  void apply_controlword(std::uint16_t cw) noexcept;
  void comm_loss(std::uint16_t code, double now) noexcept;
  void check_watchdog(double now) noexcept;
  void after_power_change(canopen::PowerState before) noexcept;

  DriveSettings settings_;
  canopen::DrivePowerMachine machine_;

  // Homing (mode 6): controlword bit 4's rising edge in operation enabled
  // starts it; the drive's own velocity loop moves the leg at 0x6099 sub 1
  // (ramped by 0x609A) toward the home switch's edge, its force limited by
  // 0x6072 (the low force a parallel mechanism needs); at the edge the
  // position becomes 0x607C and the leg is held. Homing error: the leg
  // lags its ramp by kHomingLag (stalled at the force limit) or travels
  // kHomingTravel without finding the edge.
  enum class Homing : std::uint8_t { kIdle, kRunning, kAttained, kError };
  static constexpr double kHomingLag = 0.005;     // [m]
  static constexpr double kHomingTravel = 0.5;    // [m]
  bool home_switch_on(double position) const noexcept {
    return settings_.home_switch > 0.0 && position > settings_.home_switch;
  }
  void start_homing(const LegSample& s) noexcept;
  void step_homing(const LegSample& s) noexcept;
  double homing_force(const LegSample& s) const noexcept;
  void set_home(double position) noexcept;
  Homing homing_ = Homing::kIdle;
  std::int8_t homing_method_ = 0;              // 0x6098
  std::array<std::uint32_t, 2> homing_speed_{};  // 0x6099 sub 1, 2 [counts/s]
  std::uint32_t homing_acceleration_ = 0;      // 0x609A [counts/s^2]
  std::int32_t home_offset_ = 0;               // 0x607C [counts]
  std::int64_t encoder_shift_ = 0;             // [counts] added to the count of the leg's length
  bool encoder_unset_ = false;                 // incremental: the next sample counts 0
  bool homing_bit_ = false;                    // controlword bit 4, last seen
  bool homing_start_ = false;                  // its rising edge came: homing starts at the next cycle
  bool homing_switch_at_start_ = false;
  double homing_dir_ = 0.0, homing_v_ = 0.0, homing_target_ = 0.0, homing_from_ = 0.0, homing_ff_ = 0.0;
  bool last_switch_ = false;                   // 0x60FD bit 2 at the last sample
  std::uint32_t inputs_forced_ = 0;            // 0x60FD bits the knob set ...
  std::uint32_t inputs_level_ = 0;             // ... and what they read

  // Application objects.
  std::int8_t mode_ = 0;
  std::int16_t quick_stop_option_ = 6;  // 0x605A: quick stop ramp, stay in quick stop active
  std::uint32_t quick_stop_deceleration_ = 0;  // 0x6085 [counts/s^2]; 0: the hold stops the leg at once
  std::array<std::uint32_t, 2> user_data_{};  // 0x2000 sub 1, 2
  std::uint32_t outputs_ = 0, outputs_mask_ = 0;  // 0x60FE sub 1 (physical outputs), sub 2 (bit mask)
  std::uint32_t dc_link_mv_ = 0;                  // 0x6079 [mV]
  double enable_delay_ = 0.0;       // [s] see enable_delay()
  double enable_asked_at_ = -1.0;   // drive time "enable operation" first came while switched on; -1: not asked
  std::int16_t target_torque_ = 0;
  std::uint16_t max_torque_ = 0;
  std::int32_t position_counts_ = 0;
  std::int32_t velocity_counts_ = 0;
  std::int16_t torque_actual_ = 0;

  // Faults.
  std::uint16_t fault_code_ = 0;  // 0x603F (latched drive fault)
  bool persistent_ = false;
  bool comm_error_ = false;       // error register bit 4
  bool comm_stop_ = false;        // quick stop after a communication loss in progress
  double comm_stop_until_ = 0.0;

  // Timers [s, drive clock].
  double last_sync_ = 0.0;
  double enabled_at_ = 0.0;
  bool watchdog_tripped_ = false;

  // What the drive does to its leg (hold and brake positions where each began; seized).
  sim::DriveMechanics mech_;

  // Fault knobs.
  double drop_until_ = -1.0;
  double glitch_ = 0.0;  // [m] added to the next position sample sent
  bool rpdo_applied_ = false;
  double drift_rate_ = 0.0;  // [m/s] see drift_position()
  double drift_since_ = 0.0;
  bool drift_started_ = false;
  double torque_factor_ = 1.0;
  int delay_periods_ = 0;
  std::array<Delayed, kMaxDelayedFrames> delayed_{};
  int delayed_head_ = 0;
  int delayed_count_ = 0;
};

}  // namespace stewart::drive_sim
