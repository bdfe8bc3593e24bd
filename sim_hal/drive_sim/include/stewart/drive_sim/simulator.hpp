// Six simulated CiA 402 drives (SimulatedDrive) on one or more CAN buses,
// attached to the simulated plant, in lockstep with the master's SYNC; and
// the CiA 401 I/O modules of the base's safety lines (SimulatedIoModule) on
// those buses, on the same drive clock.
//
// One cycle per SYNC (when every bus in use has delivered its SYNC k; see
// SimulatorSettings::sync_skew_wall for a bus whose SYNC does not come): each
// drive applies the RPDOs it received since SYNC k-1, its force acts on the
// plant from t_k on, it samples position/velocity/torque at t_k and sends
// its TPDOs; then the plant advances one SYNC period (0x1006 of the first
// drive when the master wrote it, else SimulatorSettings::sync_period); with
// SimulatorSettings::real_time, several when the SYNC came a slot or more
// late (a real-time master skips the cycles it woke too late for: real axes
// move on through them).
//
// The drive clock (heartbeats, timeouts, the master-heartbeat consumer) is
// the wall clock until the first SYNC; from then on it advances by one SYNC
// period per cycle (simulated time: a lockstep master runs faster than real
// time), and again with the wall clock whenever no SYNC came for
// `idle_wall` seconds (2 s) (the master is gone or paused), so heartbeats and the
// drives' own timeouts go on.
//
// Transmission: each bus has a fixed transmit queue (like a controller's
// mailboxes); a frame the transport refuses with kBusy is retried on the
// next poll(). kBusy means that nothing of the frame went out (SocketCAN's
// full transmit queue; the user-space bus takes every frame), so the retry
// repeats it to nobody. poll() and everything it calls are allocation-free.
//
// An I/O module takes its frames like a drive; a SYNC applies its RPDOs in
// the cycle of its bus (on a bus without drives: when the SYNC comes).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "stewart/can/transport.hpp"
#include "stewart/drive_sim/drive.hpp"
#include "stewart/drive_sim/io_module.hpp"
#include "stewart/model/types.hpp"
#include "stewart/sim/plant.hpp"

namespace stewart::drive_sim {

// A CiA 401 module on a bus (stewart-drive-sim --io-module BUS:NODE[:IN[:OUT]]).
struct IoModuleSpec {
  int bus = 0;                // index into the transports
  std::uint8_t node = 20;     // 1..127, no drive's on that bus
  int input_groups = 1;       // 0x6000 sub 0: 1..8
  int output_groups = 1;      // 0x6200 sub 0: 0..8
};

struct SimulatorSettings {
  std::array<int, kLegs> leg_bus{};                          // index into the transports
  std::array<std::uint8_t, kLegs> leg_node{1, 2, 3, 4, 5, 6};
  std::array<DriveScaling, kLegs> scaling{};                 // zero_offset per leg
  std::uint16_t heartbeat_ms = 20;  // 0x1017 at power-on
  double sync_period = 1e-3;        // [s] the loop period while 0x1006 is 0
  // [s] no SYNC for this long (wall clock): the drive clock follows the wall
  // clock again. Longer than a lockstep master's pauses (it waits up to
  // [can] lockstep_timeout = 1 s for a missing TPDO) and a loaded machine's
  // stalls; a hardware-in-the-loop rig with a real-time master may shorten it.
  double idle_wall = 2.0;
  // [s] a real-time master's SYNC waiting this long for the other buses'
  // runs the cycle alone. In lockstep (real_time off) the cycle waits for
  // SYNC k on every bus in use, up to idle_wall: the drive clock is then the
  // master's SYNC count however late the SYNCs of one bus come (a loaded
  // machine), which a 20 ms wall-clock rule made it not.
  double sync_skew_wall = 0.02;
  // A real-time master (not lockstep): a SYNC that comes a slot or more late
  // moves the plant through the slots the master skipped (see
  // slots_since_last_sync()). Off: one period per SYNC, whatever its timing
  // (lockstep, and a master slower than real time, e.g. in an emulated guest).
  bool real_time = false;
  // Every drive's home switch and encoder (DriveSettings::home_switch,
  // incremental_encoder): --home-switch, --encoder.
  double home_switch = 0.0;
  bool incremental_encoder = false;
  // The I/O modules, their inputs all closed at power-on (healthy), their
  // 0x1017 at power-on heartbeat_ms.
  std::vector<IoModuleSpec> io_modules;
};

// A fault knob (stewart-drive-sim --fault KIND@SECONDS[:LEG][:ARG]).
struct FaultSpec {
  enum class Kind : std::uint8_t {
    kDrop, kDelay, kHeartbeatStop, kDriveFault, kSilent, kBusOff, kGlitch, kSeize, kGain,
    // What a drive lacks or does slowly, usually from the start (@0): an
    // object (every sub-index), its boot-up message, a quick enable.
    kNoObject, kNoBootUp, kSlowEnable,
    // The encoder drifts: the positions sent run off at `arg` m/s from then on.
    kDrift,
    // Safety lines: a drive's 0x60FD bit (leg, bit, level); an I/O module's
    // input line (node, group, bit, level); a module that goes silent (node).
    kInput, kIoInput, kIoSilent,
    // The drive's DC link goes low (mains lost, the UPS running out): EMCY
    // 0x3220 as a warning; the drive goes on holding its leg.
    kUndervoltage,
    // The leg's holding brake holds only `arg` x its capacity (worn): the
    // brake test must fail it.
    kBrakeSlip,
    // The drive's DC-link voltage 0x6079 drops to `arg` volts (no EMCY).
    kDcLink
  };
  // gain's FACTOR when none is given (as stewartd --inject gain's).
  static constexpr double kDefaultGain = 8.0;
  static constexpr double kMaxGain = 100.0;
  Kind kind = Kind::kDrop;
  double at = 0.0;     // [s] simulated time (plant time since the first SYNC); <= 0: at start
  int leg = 0;         // 0-based; -1 = every leg (gain, input, undervoltage)
  double arg = 0.0;    // drop: seconds; delay: SYNC periods; drive-fault: EMCY code; glitch: metres; gain: factor;
                       // no-object: the index; slow-enable: seconds; drift: m/s;
                       // brake-slip: the brake's capacity factor; dc-link: volts
  bool persistent = false;  // drive-fault only: survives the fault reset
  int node = 0;        // io-input, io-silent: the module's node (every module of that node)
  int group = 0;       // io-input: 1..8
  int bit = 0;         // input: 0..31 (0x60FD); io-input: 0..7
  bool level = true;   // input (default 1: the function active), io-input (default 0: the circuit opened)
  bool done = false;
};
const char* to_string(FaultSpec::Kind k) noexcept;
// Parses KIND@SECONDS[:LEG][:ARG] (drive-fault also takes a last
// ":persistent"); LEG is 1..6 (default 1; gain, undervoltage: 1..6 or all, default all).
// The safety lines' kinds have fields of their own: input@SECONDS:LEG|all:BIT[:LEVEL],
// io-input@SECONDS:NODE:GROUP.BIT[:LEVEL], io-silent@SECONDS:NODE. On error
// returns false with `why` precise.
bool parse_fault(const std::string& text, FaultSpec& out, std::string& why);

// Called after every cycle (log writer): plant time and the plant.
class CycleObserver {
 public:
  virtual ~CycleObserver() = default;
  virtual void on_cycle(double t, const sim::Plant& plant) noexcept = 0;
  // An I/O module's outputs changed (t: plant time; after the cycle when a
  // SYNC applied them): the record of what the master set.
  virtual void on_io_outputs(double /*t*/, int /*bus*/, const SimulatedIoModule& /*m*/, SimulatedIoModule::OutputCause /*cause*/) noexcept {}
};

struct SimulatorCounters {
  std::uint64_t cycles = 0;          // cycles run (SYNCs seen on every bus)
  std::uint64_t syncs = 0;           // SYNC frames received, all buses
  std::uint64_t nmt = 0;             // NMT frames received
  std::uint64_t received = 0;        // data frames received, all buses
  std::uint64_t error_frames = 0;
  std::uint64_t sent = 0;            // frames the transports accepted
  std::uint64_t tx_retries = 0;      // sends refused with kBusy (retried)
  std::uint64_t tx_failed = 0;       // sends failed (frame lost)
  std::uint64_t tx_overflow = 0;     // frames lost: the transmit queue was full
  std::uint64_t faults_raised = 0;   // fault knobs applied
};

class DriveSimulator {
 public:
  static constexpr int kTxQueue = 256;

  // buses: the transports, indexed by SimulatorSettings::leg_bus (not owned;
  // they outlive the simulator). Faults are copied; at most 64.
  DriveSimulator(sim::Plant& plant, const SimulatorSettings& settings, std::span<can::Transport* const> buses,
                 std::span<const FaultSpec> faults = {});
  DriveSimulator(const DriveSimulator&) = delete;
  DriveSimulator& operator=(const DriveSimulator&) = delete;

  // Power on every drive and module: boot-up messages, pre-operational. Faults at <= 0 s apply here.
  void start(std::int64_t wall_ns) noexcept;
  // Drains every bus, runs the cycles whose SYNCs arrived, the timers, and
  // the transmit queues. Returns the number of frames taken off the buses.
  int poll(std::int64_t wall_ns) noexcept;
  // Runs one cycle now, as if every bus had delivered SYNC (tests, the
  // pure-simulation use); the same path poll() takes.
  void run_cycle(std::int64_t wall_ns) noexcept;

  // A fault knob now (the scheduled ones call this).
  void apply_fault(const FaultSpec& f) noexcept;

  void set_observer(CycleObserver* o) noexcept { observer_ = o; }
  SimulatedDrive& drive(int leg) noexcept { return *drives_[static_cast<std::size_t>(leg)]; }
  const SimulatedDrive& drive(int leg) const noexcept { return *drives_[static_cast<std::size_t>(leg)]; }
  int io_modules() const noexcept { return static_cast<int>(modules_.size()); }
  SimulatedIoModule& io_module(int i) noexcept { return *modules_[static_cast<std::size_t>(i)].module; }
  const SimulatedIoModule& io_module(int i) const noexcept { return *modules_[static_cast<std::size_t>(i)].module; }
  int io_module_bus(int i) const noexcept { return modules_[static_cast<std::size_t>(i)].bus; }
  sim::Plant& plant() noexcept { return plant_; }
  double clock() const noexcept { return clock_; }         // the drive clock [s]
  double sim_time() const noexcept { return sim_time_; }   // time since the first SYNC [s]
  bool synced() const noexcept { return synced_; }
  std::int64_t last_activity_wall_ns() const noexcept { return last_activity_ns_; }  // last SYNC or NMT
  std::size_t buses() const noexcept { return bus_.size(); }
  bool bus_in_use(int b) const noexcept { return bus_[static_cast<std::size_t>(b)].drives > 0; }
  bool bus_off(int b) const noexcept { return bus_[static_cast<std::size_t>(b)].off; }
  std::size_t tx_pending(int b) const noexcept { return static_cast<std::size_t>(bus_[static_cast<std::size_t>(b)].count); }
  // The bus holds a SYNC whose cycle waits for the other buses' SYNCs: its
  // frames after that SYNC stay unread until the cycle runs (a caller that
  // polls the bus's descriptor would wake for them and spin).
  bool sync_pending(int b) const noexcept { return bus_[static_cast<std::size_t>(b)].sync_pending; }
  const SimulatorCounters& counters() const noexcept { return counters_; }
  const SimulatorSettings& settings() const noexcept { return settings_; }

 private:
  struct Bus final : FrameSink {
    can::Transport* transport = nullptr;
    SimulatorCounters* counters = nullptr;
    std::array<can::Frame, kTxQueue> queue{};
    int head = 0;
    int count = 0;
    int drives = 0;
    int modules = 0;
    bool off = false;
    bool sync_pending = false;
    bool cycle_sync = false;  // its SYNC is the one the running cycle takes
    std::int64_t sync_wall_ns = 0;
    void send(const can::Frame& f) noexcept override;
    void flush() noexcept;
  };

  void advance_clock(std::int64_t wall_ns) noexcept;
  void dispatch(int bus, const can::Frame& f, std::int64_t wall_ns) noexcept;
  void maybe_run_cycle(std::int64_t wall_ns) noexcept;
  // Periods the plant advances for the SYNC that came at wall_ns (real_time).
  std::int64_t slots_since_last_sync(std::int64_t wall_ns, double period) noexcept;
  void apply_due_faults() noexcept;
  LegSample sample(int leg) noexcept;
  // Hands the modules' output changes to the observer.
  void report_io() noexcept;
  struct Module {
    int bus = 0;
    std::unique_ptr<SimulatedIoModule> module;
  };

  sim::Plant& plant_;
  SimulatorSettings settings_;
  std::vector<Bus> bus_;
  std::vector<std::unique_ptr<SimulatedDrive>> drives_;
  std::vector<Module> modules_;
  std::vector<FaultSpec> faults_;
  CycleObserver* observer_ = nullptr;
  SimulatorCounters counters_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};

  double clock_ = 0.0;
  double sim_time_ = 0.0;
  double plant_target_ = 0.0;  // [s] plant time the next cycle advances to
  bool synced_ = false;
  std::int64_t wall_prev_ns_ = 0;
  std::int64_t last_sync_ns_ = 0;
  std::int64_t last_activity_ns_ = 0;
  // The master's SYNC slots (slots_since_last_sync()).
  bool slot_started_ = false;
  std::int64_t slot_ = 0;
  std::int64_t slot_origin_ns_ = 0;
};

}  // namespace stewart::drive_sim
