// The hardware abstraction layer for the six leg actuators, and the clock the
// control loop waits on. Firmware code talks only to these interfaces; the
// backend (CAN servo drives in drivers/, the simulated plant in sim_hal/) is
// chosen by configuration at start-up.
//
// Lifecycle (after ros2_control): construct and configure off the real-time
// path (may allocate, may block, may fail with a message), enable() arms the
// drives, then read()/write() run every cycle and never allocate, lock, block,
// throw or log.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace stewart::hal {

inline constexpr int kLegs = 6;

// What a drive says about itself. Mirrors the CiA 402 power states the loop
// cares about.
enum class DriveState : std::uint8_t {
  kOffline,    // no feedback from the drive (not booted, lost, or bus down)
  kDisabled,   // powered, not producing force
  kEnabled,    // operation enabled: tracking the force command
  kQuickStop,  // stopping on its own (drive-side quick stop / hold)
  kFault,      // the drive latched a fault (fault_code says which)
};
const char* to_string(DriveState s) noexcept;

// The state of the link to a drive, as the backend sees it (the sim backend
// always reports kNone). Any other value makes the leg's feedback
// untrustworthy: the runtime latches a bus fault or a lost heartbeat.
enum class LinkFault : std::uint8_t {
  kNone,
  kBusOff,         // the leg's bus went bus-off
  kErrorPassive,   // the leg's bus controller is error passive
  kController,     // the bus controller lost frames (receive/transmit overflow)
  kHeartbeatLost,  // the drive's heartbeat stopped
};

// Feedback of one leg, as sampled by the drive.
struct LegFeedback {
  double position = 0.0;    // leg length [m] (joint centre to joint centre)
  double velocity = 0.0;    // leg extension rate [m/s]
  double force = 0.0;       // actuator force the drive reports [N] (its torque reading, scaled)
  DriveState state = DriveState::kOffline;
  std::uint16_t fault_code = 0;  // drive error code (CiA 301 EMCY code), 0 = none
  std::int64_t stamp_ns = 0;     // when the sample was taken, on the loop's Clock
  std::uint32_t sequence = 0;    // increments with every new sample from this drive
  LinkFault link = LinkFault::kNone;
};

struct Feedback {
  std::array<LegFeedback, kLegs> leg{};
};

// Force command per leg [N]; positive extends the leg.
struct Command {
  std::array<double, kLegs> force{};
};

struct Result {
  bool ok = true;
  std::string message;  // why not, when !ok
  static Result success() { return {}; }
  static Result failure(std::string why) { return {false, std::move(why)}; }
};

class Actuators {
 public:
  virtual ~Actuators() = default;

  // Off the real-time path: bring every drive to "operation enabled". On
  // failure nothing is enabled and the message names the drive.
  virtual Result enable() = 0;
  // Remove force (drives disabled). Safe to call at any time.
  virtual void disable() noexcept = 0;
  // Ask the drives to stop and hold on their own, without the loop's commands
  // (used when feedback is lost).
  virtual void quick_stop() noexcept = 0;
  // Off the real-time path: clear latched drive faults (the CiA 402
  // fault-reset edge). Fails, naming the drive, when a fault persists.
  virtual Result reset_faults() = 0;

  // Cyclic path. read() fills the newest feedback; write() sends one command.
  virtual void read(Feedback& out) noexcept = 0;
  virtual void write(const Command& cmd) noexcept = 0;
};

// The time base of the loop. On hardware: CLOCK_MONOTONIC and
// clock_nanosleep(TIMER_ABSTIME). In simulation: simulated time, and
// sleep_until() advances the plant to the deadline, so a simulation runs as
// fast as the machine allows (or paced to wall-clock time).
class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() noexcept = 0;
  virtual void sleep_until(std::int64_t deadline_ns) noexcept = 0;
};

}  // namespace stewart::hal
