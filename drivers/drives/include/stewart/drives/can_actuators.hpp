// The CANopen master and its six CiA 402 drives (cyclic synchronous torque)
// as the HAL's Actuators, on one or more CAN buses (docs/can-backend.md).
//
// Lifecycle: construct with opened transports and the drive table, boot()
// (blocking, off the real-time path: NMT reset, SDO checks and PDO mapping,
// NMT start, one priming SYNC), then the cyclic read()/write(), which never
// allocate, block, throw or log. request_enable()/request_fault_reset() only set requests:
// the CiA 402 controlword sequence advances in write(), one step per
// statusword; the runtime waits for every leg to read kEnabled.
//
// Cycle k: read() drains every bus (TPDOs answering SYNC k-1, EMCYs,
// heartbeats, error frames); write() sends RPDO1 per drive, then SYNC k on
// every bus, and the master heartbeat when due. The runtime writes
// every cycle while the drives are commanded (the output contract of
// hal/actuators.hpp); end_cycle() closes every cycle, and sends the frames
// when write() did not.
//
// The safety lines (hal::DigitalIo, docs/can-backend.md "Safety lines"): a
// drive's digital inputs 0x60FD in its TPDO3, and CiA 401 I/O modules on the
// buses (inputs 0x6000 in their TPDO1, outputs 0x6200 in their RPDO1, which
// goes out with the drives' RPDO1s), configure()d before boot().
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "stewart/can/transport.hpp"
#include "stewart/canopen/eds.hpp"
#include "stewart/canopen/canopen.hpp"
#include "stewart/canopen/cia402.hpp"
#include "stewart/canopen/scaling.hpp"
#include "stewart/drives/bus_load.hpp"
#include "stewart/hal/actuators.hpp"
#include "stewart/hal/digital_io.hpp"

namespace stewart::drives {

// How a drive watches the master, so that it stops when the master does
// ([can.drive] drive_watches_master).
enum class MasterWatch : std::uint8_t {
  kHeartbeat,     // 0x1016 sub 1: the master's node, 3 x master_heartbeat_ms; late -> the drive's comm-loss reaction
  kNodeGuarding,  // 0x1017 = 0, 0x100C = master_heartbeat_ms, 0x100D = 3: the master's guard requests, life guarding
  kNone,          // nothing written; the drive's own command timeout, if any, is all that acts when the master stops
};
const char* to_string(MasterWatch w) noexcept;

struct DriveSpec {
  int bus = 0;           // index into the transports
  std::uint8_t node = 1; // CANopen node id
  canopen::DriveScaling scaling;
  MasterWatch watch = MasterWatch::kHeartbeat;
};

// Homing (CiA 402 mode 6): what boot() writes instead of CST mode when
// `run` (stewartd --home), in the drive's units.
struct HomingOptions {
  bool run = false;
  std::int8_t method = 0;                   // 0x6098
  std::uint32_t speed = 0;                  // 0x6099 sub 1 and 2 [counts/s]
  std::uint32_t acceleration = 0;           // 0x609A [counts/s^2]
  std::uint16_t torque_permille = 0;        // 0x6072 while homing
  std::array<std::int32_t, hal::kLegs> home_offset{};  // 0x607C per leg [counts]
};

struct MasterOptions {
  double rate_hz = 1000.0;                 // the loop rate = the SYNC rate
  std::uint8_t master_node = 127;
  std::uint32_t heartbeat_ms = 20;         // drives' producer time, written to 0x1017
  std::uint32_t heartbeat_timeout_ms = 60; // the master's consumer timeout
  std::uint32_t master_heartbeat_ms = 20;  // the master's heartbeat period
  double sdo_timeout = 0.05;               // [s] per SDO request
  int sdo_retries = 0;                     // a failed SDO transfer (no answer, a broken exchange) is tried this many times more
  std::uint32_t expect_vendor = 0;         // 0x1018 sub 1 every drive must report; 0 = any
  std::uint32_t expect_product = 0;        // 0x1018 sub 2 every drive must report; 0 = any
  double boot_timeout = 2.0;               // [s] for a boot-up message, and for the priming TPDOs
  bool velocity_pdo = false;               // TPDO2 = 0x606C; false: velocity from positions (the observer below)
  double brake_engage_time = 0.0;          // [s] from a disable to the brakes holding ([can.drive] brake_engage_ms)
  double quick_stop_deceleration = 0.0;    // [m/s^2] written to 0x6085 where the drive has it; 0 = not written
  // [V] ([can.drive] dc_link_min): > 0 maps the DC-link voltage 0x6079 into
  // every drive's TPDO4 (every dc_link_every() SYNCs); below it, the leg's
  // power_warning is set until it is back above 1.05 x this. 0 = not read.
  double dc_link_min = 0.0;
  // Bandwidth [Hz] of the velocity observer (stewart/estimation/velocity_observer.hpp)
  // that estimates each drive's velocity from its positions when velocity_pdo
  // is false; 0 = rate_hz / 4.
  double velocity_bandwidth_hz = 0.0;
  // Lockstep (simulated drives): the loop's clock is the SYNC count, and the
  // drives' heartbeats are judged on it (the drives count theirs in SYNCs);
  // the master heartbeat goes out when either the SYNC count or the wall
  // clock says it is due, so a long wait for a drive's answer does not look
  // like a lost master to the others (docs/can-backend.md, "Time").
  bool lockstep = false;
  // Written to every drive at boot, before the PDOs are mapped, and read
  // back where the object is readable: the drive profile's ParameterValues
  // and [can.drive.sdo] ([can.drive] dcf; stewart/canopen/eds.hpp).
  std::vector<canopen::BootWrite> boot_writes;
  HomingOptions homing;
};

// What a drive says it is, read at boot: the identity object 0x1018
// (vendor id mandatory in CiA 301; product, revision, serial optional) and
// the device name 0x1008 (optional, a visible string by segmented upload).
struct DriveIdentity {
  std::uint32_t vendor = 0, product = 0, revision = 0, serial = 0;
  bool has_product = false, has_revision = false, has_serial = false;
  std::string name;  // "" when the drive has no 0x1008
  bool quick_stop_option = false;  // 0x605A = 6 written (false: the drive has none; its own quick stop applies)
  bool quick_stop_deceleration = false;  // 0x6085 written (false: not asked for, or the drive has none)
  bool abort_connection_option = false;  // 0x6007 = 3 written (quick stop when the master is lost)
  bool boot_up_seen = true;        // false: no boot-up message came; the drive answered an SDO probe of 0x1000
  int sdo_retries = 0;             // SDO transfers at boot tried again after one went wrong ([can] sdo_retries)
  std::string sdo_retry;           // why the last of them was tried again ("" when none was)
};
// "\"stewart-drive-sim\" vendor 0x00535457 product 0x00000402 revision 0x00010000 serial 0x00000001"
std::string describe(const DriveIdentity& id);

// The safety lines as the bus sees them: which CiA 401 modules the master
// boots and what it maps in each, and whether every drive's TPDO3 carries
// its digital inputs. Made by plan_lines() from the lines configure() gets;
// stewartd makes it before it opens the buses (bus load, receive filters).
struct IoModuleSpec {
  int bus = 0;
  std::uint8_t node = 0;
  int groups_in = 0;   // TPDO1 = 0x6000 sub 1..groups_in (the highest group an input line uses); 0: no TPDO1
  int groups_out = 0;  // RPDO1 = 0x6200 sub 1..groups_out; 0: no RPDO1
};
struct LinePlan {
  bool drive_inputs = false;  // some input is a drive's 0x60FD bit: TPDO3 = 0x60FD on every drive
  std::vector<IoModuleSpec> modules;
};
// Checks each line against what this master can serve (a drive's leg 0..5
// and bit 0..31, inputs only; a module's bus, node 1..127 that is neither a
// drive's node on that bus nor the master's, group 1..8, bit 0..7; no output
// twice; no GPIO line) and fills `plan`. A refusal names the line ("input 2
// (leg 3's digital inputs 0x60FD bit 40): ...") and what would be accepted.
hal::Result plan_lines(std::span<const hal::DigitalSource> inputs, std::span<const hal::DigitalSource> outputs,
                       const std::array<DriveSpec, hal::kLegs>& drives, int bus_count, std::uint8_t master_node, LinePlan& plan);
// What the plan adds to `bus`'s traffic (the bus-load check).
void add_line_traffic(const LinePlan& plan, int bus, BusTraffic& t);
// The identifiers the master receives on `bus`: per drive TPDO1, TPDO2,
// TPDO3 (with drive inputs), EMCY, SDO answers and heartbeat; per module
// TPDO1, EMCY, SDO answers and heartbeat. (Error frames come besides.)
// dc_link: every drive's TPDO4 (0x6079, MasterOptions::dc_link_min) too.
std::vector<can::Filter> receive_filters(const std::array<DriveSpec, hal::kLegs>& drives, const LinePlan& plan, int bus,
                                         bool dc_link = false);

// How often an event-driven input PDO (a drive's TPDO3, a module's TPDO1)
// repeats an unchanged value (its event timer), and after how many such
// periods without one its lines are unknown.
inline constexpr std::uint16_t kInputEventTimerMs = 100;
// The DC-link voltage's TPDO4 (0x6079, [can.drive] dc_link_min): synchronous,
// every N-th SYNC (transmission type N), N the SYNCs in about 100 ms (1..240).
inline int dc_link_every(double rate_hz) noexcept {
  const double n = rate_hz * 0.1 + 0.5;
  return n < 1.0 ? 1 : n > 240.0 ? 240 : static_cast<int>(n);
}
inline constexpr int kInputStalePeriods = 3;

struct BusCounters {
  std::uint64_t sent = 0, received = 0, busy = 0, send_failed = 0, error_frames = 0;
  std::uint64_t emcys = 0, heartbeats_lost = 0, bus_off = 0, error_passive = 0, controller = 0;
  std::uint64_t tpdo_missing = 0;  // cycles in which a drive's TPDO1 for the last SYNC had not arrived
  std::uint16_t last_emcy = 0;     // the latest EMCY's code, and its leg (-1: none yet)
  int last_emcy_leg = -1;
};

class CanActuators final : public hal::Actuators, public hal::DigitalIo {
 public:
  static constexpr int kMaxBuses = 8;

  // drives[leg]; clock: the loop's (its time stamps feedback and heartbeats).
  CanActuators(std::vector<std::unique_ptr<can::Transport>> buses, std::array<DriveSpec, hal::kLegs> drives,
               const MasterOptions& options, hal::Clock* clock);
  ~CanActuators() override;

  void set_clock(hal::Clock* clock) noexcept { clock_ = clock; }

  // The safety lines (hal::DigitalIo), before boot(): checked by
  // plan_lines(); a drive input makes boot() map TPDO3 on every drive, a
  // module line makes it boot that module. Again before boot() replaces them.
  hal::Result configure(std::span<const hal::DigitalSource> inputs, std::span<const hal::DigitalSource> outputs) override;

  // Boots every drive and every I/O module (docs/can-backend.md, "Boot").
  // On failure the message names the leg (or module), node, bus, object and
  // the SDO abort text; no RPDO with enable bits was sent.
  hal::Result boot();

  hal::RequestResult request_enable() noexcept override;
  void disable() noexcept override;
  double brake_engage_time() const noexcept override { return opt_.brake_engage_time; }
  // The brake test (hal::Actuators::hold_brakes): by SDO, to every drive,
  // 0x60FE sub 2 (bit mask) bit 0 and sub 1 bit 0 "set brake" = closed.
  // False when a drive refuses it (hold_brakes_error() says which and why);
  // then none is left set. Off the cyclic path: frames that come meanwhile
  // are taken as in a cycle.
  bool hold_brakes(bool closed) override;
  std::string hold_brakes_error() const override { return hold_brakes_error_; }
  void quick_stop() noexcept override;
  // Homing mode (boot() with MasterOptions::homing.run): while `on`, every
  // enabled drive gets controlword bit 4 (homing operation start) with its
  // "enable operation", all in the same cycle; off stops them.
  void start_homing(bool on) noexcept { homing_start_ = on; }
  hal::RequestResult request_fault_reset() noexcept override;
  void read(hal::Feedback& out) noexcept override;
  void write(const hal::Command& cmd) noexcept override;
  // Cyclic, from what the last read() received: a line is known once its
  // PDO came and while its node is operational, its heartbeat not lost, its
  // bus without a link fault and its PDO no older than kInputStalePeriods x
  // kInputEventTimerMs; stamp: when its newest PDO came (loop clock).
  void read_inputs(std::span<hal::InputLevel> out) noexcept override;
  // Cyclic: the modules' output lines, sent in each cycle's RPDO1s (all low until set).
  void write_outputs(std::span<const bool> levels) noexcept override;

  // Once per cycle, after it (the runtime calls it; the backend's clock
  // calls it too before it sleeps, for the programs that cycle the drives
  // without a runtime): when nothing was written in this cycle, sends RPDO1
  // with the sequencer's controlword, then SYNC, so SYNC stays periodic and
  // the power sequence advances. Drives that are not commanded get torque 0
  // (they are not in torque mode); commanded ones the last command, as the
  // output contract says (hal/actuators.hpp). A no-op after write() or
  // outside a cycle.
  void end_cycle() noexcept override;
  hal::OutputCounters output_counters() const noexcept override { return output_; }

  // Lockstep: receive until every drive has answered the last SYNC or
  // wall-clock timeout_ns passed. True when all answered.
  bool wait_for_answers(std::int64_t timeout_ns) noexcept;

  // Bus traffic per cycle of one bus with this mapping.
  BusTraffic traffic(int bus) const;
  int bus_count() const noexcept;
  const std::string& bus_name(int bus) const noexcept;
  BusCounters counters(int bus) const noexcept;
  // "vcan0: sent 1234, received 2345, busy 0, EMCYs 0, heartbeats lost 0; vcan1: ..."
  std::string summary() const;
  std::uint32_t syncs_sent() const noexcept { return sync_count_; }
  // Read by boot() (empty before).
  const DriveIdentity& identity(int leg) const noexcept;

 private:
  struct Drive;
  struct Bus;
  struct Module;
  struct InLine;
  struct OutLine;
  void process(int bus, const can::Frame& f, std::int64_t now) noexcept;
  void process_module(Bus& b, const canopen::CobInfo& ci, const can::Frame& f, std::int64_t now) noexcept;
  void drain(std::int64_t now) noexcept;
  void send_cycle(const hal::Command* cmd) noexcept;
  // The master's heartbeat on every bus, and a guard request to each drive that is node-guarded.
  void send_master_watch() noexcept;
  bool all_answered() const noexcept;
  std::string who(int leg) const;
  hal::Result boot_bus(int bus);
  hal::Result boot_drive(int leg);
  hal::Result boot_module(int m);
  // NMT reset communication, then the node's boot-up message or an answer to an SDO probe of 0x1000.
  hal::Result reset_and_find(can::Transport& t, std::uint8_t node, const std::string& name, canopen::NmtState* nmt,
                             bool& boot_up_seen);
  std::string who_module(int m) const;
  hal::Result prime();

  std::vector<Bus> buses_;
  std::array<DriveSpec, hal::kLegs> spec_;
  MasterOptions opt_;
  hal::Clock* clock_;
  std::string hold_brakes_error_;
  std::unique_ptr<std::array<Drive, hal::kLegs>> drive_;
  canopen::PdoMap rpdo1_, tpdo1_, tpdo2_, tpdo3_, tpdo4_;
  // The safety lines (configure()).
  LinePlan plan_;
  std::vector<Module> modules_;
  std::vector<InLine> in_;
  std::vector<OutLine> out_;
  bool booted_ = false;
  std::uint32_t sync_count_ = 0;
  static constexpr std::uint32_t kGiveUpAfter = 10;  // SYNCs without an answer before lockstep stops waiting
  std::int64_t last_sync_ns_ = 0;
  std::int64_t last_master_hb_ns_ = 0, last_master_hb_wall_ = 0;
  bool first_read_ = true;
  bool cyclic_started_ = false;
  bool cycle_open_ = false;  // read() ran, write()/end_cycle() not yet
  bool homing_start_ = false;
  // The output contract: commanded (enable accepted, no disable, quick stop
  // or fault reset since), the last command written, the run of cycles
  // without one.
  bool commanded_ = false;
  hal::Command last_cmd_{};
  int unwritten_run_ = 0;
  hal::OutputCounters output_;
};

// hal::DriveState of a CiA 402 power state.
hal::DriveState drive_state(canopen::PowerState s) noexcept;

}  // namespace stewart::drives
