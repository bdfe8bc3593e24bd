// The hardware abstraction layer for the six leg actuators, and the clock the
// control loop waits on. Firmware code talks only to these interfaces; the
// backend (CAN servo drives in drivers/, the simulated plant in sim_hal/) is
// chosen by configuration at start-up.
//
// Lifecycle (after ros2_control): construct and configure off the real-time
// path (may allocate, may block, may fail with a message); then everything
// runs on the cyclic path and never allocates, locks, blocks, throws or logs:
// read()/write()/end_cycle() every cycle, and the requests (enable, fault
// reset, disable, quick stop), which the backend completes over the next
// cycles (the feedback's DriveState shows when). A refused request is a value
// (RequestResult), turned into text by describe() off that path.
//
// THE OUTPUT CONTRACT (the same on every backend; tests/hal_contract proves
// it on each, from what the drives receive):
//
//  1. A cycle is read(), at most one write(), then end_cycle(). The backend
//     delivers the cycle's command to the drives at end_cycle() at the
//     latest (the CAN master: RPDO1 per drive, then SYNC).
//  2. "Commanded" means: request_enable() was accepted and neither disable()
//     nor quick_stop() has been asked since (whether or not the drives
//     already report kEnabled). While the drives are commanded, the loop
//     writes exactly one Command every cycle, every force finite and within
//     the force limit. Torque 0 to a commanded drive is never what the loop
//     says when it has nothing to say: where its law cannot run it writes a
//     defined hold (the runtime: the static leg forces and a damped hold
//     while the drives come up) or asks for quick_stop() (feedback it cannot
//     trust: each drive then holds its leg on its own loop, then its brake).
//  3. A backend that sees a commanded cycle end without a write() delivers
//     the last command written once more, and counts it
//     (OutputCounters::repeated). A second such cycle in a row is a loop
//     that has stopped driving: the backend quick-stops every drive itself
//     (OutputCounters::stopped) -- the drives hold, and report kQuickStop.
//     Before the first write() after an enable, "the last command" is the
//     force each drive holds (bumpless).
//  4. Outside "commanded" (parked on the brakes, disabling, quick-stopping)
//     the force of a command is ignored: the drives are not in torque mode,
//     and a cycle without write() is normal.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "stewart/common/legs.hpp"

namespace stewart::hal {

using ::stewart::kLegs;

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
  std::uint16_t drive_status = 0;  // the drive's own status word as it sent it (CiA 402 0x6041); 0 = the backend has none
  std::int64_t stamp_ns = 0;     // when the sample was taken, on the loop's Clock
  std::uint32_t sequence = 0;    // increments with every new sample from this drive
  LinkFault link = LinkFault::kNone;
  // The drive's supply is failing while the drive itself goes on: its last
  // EMCY was one of the DC-link group 0x32xx (0x3220 undervoltage), not yet
  // cleared by an EMCY 0x0000. Not a fault: state stays what the drive says
  // (kEnabled while it still holds its leg) and fault_code carries that
  // EMCY's code (unless a fault latched first); the runtime reacts as to a
  // lost power input (a controlled park while the DC link still has
  // energy). A drive that faults on it reports kFault as for any other
  // fault. Backends without such a report leave it false.
  bool power_warning = false;
};

struct Feedback {
  std::array<LegFeedback, kLegs> leg{};
};

// Force command per leg [N]; positive extends the leg.
struct Command {
  std::array<double, kLegs> force{};
};

// The outcome of a configuration step off the cyclic path (boot, opening a
// device): a message names what failed.
struct Result {
  bool ok = true;
  std::string message;  // why not, when !ok
  static Result success() { return {}; }
  static Result failure(std::string why) { return {false, std::move(why)}; }
};

// Why a drive refused a request.
enum class Refusal : std::uint8_t {
  kNone,
  kBusDown,        // the leg's bus is down (code: its LinkFault)
  kHeartbeatLost,  // the drive's heartbeat stopped
  kNoFeedback,     // no sample from the drive yet
  kDriveFault,     // the drive is in fault (code: its error code)
  kFaultPersists,  // a fault reset did not clear it (code: its error code)
};
const char* to_string(Refusal r) noexcept;

// A request's answer, from the cyclic path: no text.
struct RequestResult {
  Refusal refusal = Refusal::kNone;
  std::int8_t leg = -1;     // the first leg (0..5) that refused
  std::uint16_t code = 0;   // the LinkFault or the drive's error code
  constexpr bool ok() const noexcept { return refusal == Refusal::kNone; }
  static constexpr RequestResult accepted() noexcept { return {}; }
  static constexpr RequestResult refused(Refusal r, int leg, std::uint16_t code = 0) noexcept {
    return {r, static_cast<std::int8_t>(leg), code};
  }
};
// "leg 3: in fault (code 0x2310)": for messages, off the cyclic path.
std::string describe(const RequestResult& r);

// What a backend counted of the loop keeping the contract (2, 3 above).
struct OutputCounters {
  std::uint64_t repeated = 0;  // commanded cycles that ended without write(): the last command went out again
  std::uint64_t stopped = 0;   // times a second such cycle in a row made the backend quick-stop every drive
};

class Actuators {
 public:
  virtual ~Actuators() = default;

  // Ask every drive for "operation enabled" (bumpless: from the force it
  // holds). Refused, naming the first leg that cannot, when a drive is in
  // fault, offline or cut off; then nothing is requested.
  virtual RequestResult request_enable() noexcept = 0;
  // Remove force (drives disabled). Safe to call at any time.
  virtual void disable() noexcept = 0;
  // [s] from disable() until every drive's holding brake holds its leg (the
  // brakes' engage delay, which the drives sequence); the loop reports
  // PARKED, and a process may leave, only after it. 0: at once.
  virtual double brake_engage_time() const noexcept { return 0.0; }
  // Ask the drives to stop and hold on their own, without the loop's commands
  // (used when feedback is lost).
  virtual void quick_stop() noexcept = 0;
  // The holding-brake test (docs/safety.md): while `closed`, every drive
  // keeps its brake closed even when enabled (CiA 402 0x60FE "set brake"
  // with its mask), so a torque commanded in CST acts against the brake;
  // false hands the brakes back to the drives. Off the cyclic path (may
  // block: SDO on CAN). False when this backend or a drive cannot, and
  // hold_brakes_error() says why.
  virtual bool hold_brakes(bool closed) { (void)closed; return false; }
  virtual std::string hold_brakes_error() const { return "this backend cannot hold the brakes closed with the drives enabled"; }
  // Ask the drives to clear their latched faults (the CiA 402 fault-reset
  // edge) and the backend its latched link faults. Refused, naming the leg,
  // when a fault is known to persist.
  virtual RequestResult request_fault_reset() noexcept = 0;

  // Cyclic path. read() fills the newest feedback; write() sends one
  // command; end_cycle() closes the cycle (contract 1, 3 above).
  virtual void read(Feedback& out) noexcept = 0;
  virtual void write(const Command& cmd) noexcept = 0;
  virtual void end_cycle() noexcept = 0;
  virtual OutputCounters output_counters() const noexcept = 0;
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
