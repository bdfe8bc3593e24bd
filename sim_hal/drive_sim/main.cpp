// stewart-drive-sim: six simulated CiA 402 servo drives (cyclic synchronous
// torque) on CAN, attached to the simulated plant, and the CiA 401 I/O
// modules of the base's safety lines: the other end of stewartd's CAN
// backend (docs/can-backend.md). On a second PC on a real CAN
// bus it is a hardware-in-the-loop rig for the controller PC; on the
// user-space bus (udp:PATH) or vcan it closes the loop in one machine.
//
// Interface (also in docs/can-backend.md, section "stewart-drive-sim"):
//
//   stewart-drive-sim [--config FILE] [--bus SPEC]... [--leg-bus B,B,B,B,B,B]
//                     [--leg-node N,N,N,N,N,N] [--heartbeat-ms MS]
//                     [--start-pose park|neutral|end-stops] [--sync-idle S] [--log FILE]
//                     [--exit-after-idle S] [--fault KIND@SECONDS[:LEG][:ARG]]...
//                     [--io-module BUS:NODE[:GROUPS_IN[:GROUPS_OUT]]]... [--record-inputs FILE]
//
// --config: stewartd's configuration file; its [platform], [sim] (the
//   plant), [loop] rate_hz (the SYNC period until the master writes 0x1006)
//   and, once its loader exists, [can] (buses, leg -> bus/node, drive
//   scaling, heartbeat) are used. --bus (repeatable, one per bus, in bus
//   index order), --leg-bus and --leg-node override [can]. Defaults are
//   those of docs/can-backend.md: one bus "can0", nodes 1..6.
// Each drive: boot-up message at start and after NMT reset, heartbeats
//   (0x1017, power-on value --heartbeat-ms), SDO server, PDOs in
//   operational only, EMCY on faults, the CiA 402 power state machine.
// Lockstep: one plant step of one SYNC period per SYNC (on every bus in
//   use); before the first SYNC and whenever SYNCs stop for --sync-idle seconds (default lockstep_timeout + 1 s) the
//   drives' timers run on the wall clock, otherwise on simulated time.
// --fault KIND@SECONDS[:LEG][:ARG] (the grammar of stewart/common/injection.hpp,
//   which stewartd --inject shares), SECONDS on simulated time (plant time
//   since the first SYNC; 0 = at start, before boot-up), LEG 1..6 (default 1):
//     drop@S:L:SECONDS        the leg's TPDOs are not sent for SECONDS (default 0.1)
//     delay@S:L:N             the leg's TPDOs go out N SYNC periods late (1..100, default 2)
//     heartbeat-stop@S:L      the leg's heartbeat stops; PDOs and SDO go on
//     drive-fault@S:L:CODE[:persistent]  latch a drive fault, EMCY CODE (default
//                             0x2310); statusword fault bit; the master's
//                             fault-reset edge clears it unless persistent
//     silent@S:L              the leg's drive sends nothing at all from then on
//     bus-off@S:L             every drive on the leg's bus stops sending; on the
//                             user-space bus an error frame (CAN_ERR_BUSOFF) is sent
//     glitch@S:L:METRES       the leg's next position sample reads METRES off (default 0.02)
//     drift@S:L:M_PER_S       the leg's positions run off at M_PER_S from then on (default 0.2)
//     seize@S:L               the leg seizes (or its brake did not release): the brake holds it
//                             where it is, while the drive reports "operation enabled"
//     gain@S[:L][:FACTOR]     the motor makes FACTOR x the torque commanded (a wrong torque
//                             scaling, 0x6076 or a gearbox ratio), FACTOR in (0, 100], default 8;
//                             L 1..6 or all (default all): gain@S:all:FACTOR for every leg
//     no-object@0:L:INDEX     the drive lacks object INDEX (every sub-index aborts), e.g. 0x1016
//     no-boot-up@0:L          no boot-up message (found only by the master's SDO probe)
//     slow-enable@0:L:SECONDS "enable operation" takes SECONDS (default 1.5) to take effect
//     input@S:L:BIT[:LEVEL]   the leg's 0x60FD bit BIT (0..31) reads LEVEL (default 1: the
//                             function active, e.g. bit 1 the positive limit switch reached);
//                             L 1..6 or all (STO on every drive: input@S:all:31)
//     io-input@S:NODE:GROUP.BIT[:LEVEL]  the line of I/O module NODE (0x6000 sub GROUP,
//                             bit BIT) reads LEVEL (default 0: the circuit opened)
//     io-silent@S:NODE        I/O module NODE sends nothing at all from then on (no heartbeat,
//                             no PDO; at 0: not there)
//     undervoltage@S[:L]      the drive's DC link goes low: EMCY 0x3220, the drive holds on;
//                             L 1..6 or all (default all)
//     brake-slip@S:L[:FACTOR] the leg's holding brake holds only FACTOR (default 0.05) x its
//                             capacity: the brake test (0x60FE "set brake") must fail it
//     dc-link@S[:L|all]:VOLTS  the drive's DC-link voltage 0x6079 (560 V until then) reads VOLTS
//                             from then on, with no EMCY ([can.drive] dc_link_min watches it)
// --io-module BUS:NODE[:GROUPS_IN[:GROUPS_OUT]] (repeatable): a CiA 401 module on bus
//   index BUS, node 1..127 (no drive's on that bus), GROUPS_IN 1..8 input groups
//   (default 1, every line closed: healthy), GROUPS_OUT 0..8 output groups (default 1).
// --log FILE: CSV of the plant's truth after every SYNC cycle:
//   t,l1..l6,X,Y,Z,alpha,beta,gamma (s, m, rad).
// --record-inputs FILE: CSV of what each drive received per SYNC cycle
//   (t,leg,controlword,torque_permille,rpdo,statusword); with I/O modules a
//   second CSV next to it, FILE with "-io" before its extension (rec.csv ->
//   rec-io.csv): t,clock,bus,node,outputs,cause, one row per module at power-on
//   and one at every change of its outputs (outputs hex, group 1 in the low
//   byte; cause power-on, rpdo, sdo, master-lost, nmt; t plant time, clock the
//   drive clock [s]).
// --exit-after-idle S: exit 0 once no SYNC or NMT frame came for S seconds
//   (counted from start until the master first appears).
// Output: one line at start naming the buses, nodes and I/O modules
//   ("stewart-drive-sim: ready: bus 0 udp:/tmp/b (legs 1-6 = nodes 1-6) ..."),
//   one summary line at exit. SIGINT/SIGTERM: exit 0.
// Exit codes: 0 clean; 1 a bus could not be opened; 2 bad arguments or configuration.
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "stewart/common/programs.hpp"
#include "stewart/model/kinematics.hpp"

#include "stewart/can/transport.hpp"
#include "stewart/common/clock.hpp"
#include "stewart/drive_sim/simulator.hpp"
#include "stewart/config/platform_config.hpp"
#include "stewart/drives/can_config.hpp"
#include "stewart/sim/config_loader.hpp"
#include "stewart/sim/plant.hpp"

using namespace stewart;

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

struct Plan {
  std::vector<std::string> buses{"can0"};
  std::array<int, kLegs> leg_bus{0, 0, 0, 0, 0, 0};
  std::array<int, kLegs> leg_node{1, 2, 3, 4, 5, 6};
  std::uint16_t heartbeat_ms = 20;
  double lockstep_timeout = 1.0;  // the longest a lockstep master waits for TPDOs [s]
  drives::CanDriveConfig drive;  // scaling, zero_offset per leg
};

// What stewart-drive-sim reads of stewartd's file, with the readers stewartd
// uses: [platform] (or platform_file), [loop] rate_hz (the SYNC period),
// [sim] (the plant) and [can] (buses, nodes, scaling, timing). The other
// tables are stewartd's: not read, not judged here.
struct DriveSimConfig {
  PlatformDescription platform;
  double rate_hz = 1000.0;
  sim::PlantConfig sim;
  drives::CanConfig can;
};

config::LoadResult<DriveSimConfig> load_drive_sim_config(const std::string& path) {
  config::ConfigErrors errors, included;
  const config::Document doc = config::Document::load(path, errors);
  DriveSimConfig c;
  const std::size_t before = errors.size();
  const auto platform = config::read_platform_or_file(doc, std::filesystem::path(path).parent_path().string(), included);
  if (platform) c.platform = *platform;
  const config::Table loop = doc.root().optional_table("loop");
  c.rate_hz = loop.optional_double("rate_hz", c.rate_hz, config::Range::closed(100.0, 10000.0));
  for (const std::string& k : loop.keys()) loop.accept({k});  // the rest of [loop] is stewartd's
  if (auto s = sim::read_plant_config(doc)) c.sim = *s;
  drives::read_can_config(doc,
                          config::BackendContext{.platform = c.platform, .rate_hz = c.rate_hz, .selected = true,
                                                 .base_dir = std::filesystem::path(path).parent_path().string()},
                          c.can);
  doc.report_unknown_keys(false);
  errors.sort_by_line();
  config::LoadResult<DriveSimConfig> r;
  r.errors = errors.lines();
  r.errors.insert(r.errors.end(), included.lines().begin(), included.lines().end());
  if (r.errors.empty() && doc.ok() && platform && errors.size() == before) r.value = std::move(c);
  return r;
}

std::string leg_list(const std::vector<int>& legs) {
  std::string s;
  for (int l : legs) s += (s.empty() ? "" : ",") + std::to_string(l + 1);
  return s;
}

// Plant truth per cycle. stdio with a large buffer: no allocation per line.
class CsvLog final : public drive_sim::CycleObserver {
 public:
  explicit CsvLog(std::FILE* f) : f_(f) {
    std::setvbuf(f_, nullptr, _IOFBF, 1 << 20);
    std::fprintf(f_, "t,l1,l2,l3,l4,l5,l6,X,Y,Z,alpha,beta,gamma\n");
  }
  ~CsvLog() override { std::fclose(f_); }
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;
  void on_cycle(double t, const sim::Plant& plant) noexcept override {
    const LegVec& l = plant.leg_length();
    const Pose p = plant.pose();
    std::fprintf(f_, "%.6f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n", t, l[0], l[1], l[2], l[3], l[4], l[5], p.position.x(),
                 p.position.y(), p.position.z(), p.angles.x(), p.angles.y(), p.angles.z());
  }

 private:
  std::FILE* f_;
};

// --record-inputs: what each drive received and did, SYNC by SYNC: the
// controlword and the target torque it applied, whether an RPDO came for
// that SYNC, and its statusword after (the conformance tests of the HAL's
// output contract read it: tests/hal_contract).
class InputRecord final : public drive_sim::CycleObserver {
 public:
  InputRecord(std::FILE* f, const drive_sim::DriveSimulator& sim) : f_(f), sim_(sim) {
    std::setvbuf(f_, nullptr, _IOFBF, 1 << 20);
    std::fprintf(f_, "t,leg,controlword,torque_permille,rpdo,statusword\n");
  }
  ~InputRecord() override { std::fclose(f_); }
  InputRecord(const InputRecord&) = delete;
  InputRecord& operator=(const InputRecord&) = delete;
  void on_cycle(double t, const sim::Plant&) noexcept override {
    for (int i = 0; i < kLegs; ++i) {
      const drive_sim::SimulatedDrive& d = sim_.drive(i);
      std::fprintf(f_, "%.6f,%d,0x%04X,%d,%d,0x%04X\n", t, i + 1, d.controlword(), d.target_torque(), d.rpdo_applied() ? 1 : 0,
                   d.statusword());
    }
  }

 private:
  std::FILE* f_;
  const drive_sim::DriveSimulator& sim_;
};

// --record-inputs with I/O modules: each module's outputs as the master set
// them, a row at power-on and at every change.
class IoRecord final : public drive_sim::CycleObserver {
 public:
  IoRecord(std::FILE* f, const drive_sim::DriveSimulator& sim) : f_(f), sim_(sim) {
    std::setvbuf(f_, nullptr, _IOFBF, 1 << 16);
    std::fprintf(f_, "t,clock,bus,node,outputs,cause\n");
  }
  ~IoRecord() override { std::fclose(f_); }
  IoRecord(const IoRecord&) = delete;
  IoRecord& operator=(const IoRecord&) = delete;
  void on_cycle(double, const sim::Plant&) noexcept override {}
  void on_io_outputs(double t, int bus, const drive_sim::SimulatedIoModule& m, drive_sim::SimulatedIoModule::OutputCause cause) noexcept override {
    std::fprintf(f_, "%.6f,%.6f,%d,%d,0x%0*llX,%s\n", t, sim_.clock(), bus, m.node(), 2 * m.output_groups(),
                 static_cast<unsigned long long>(m.outputs()), drive_sim::to_string(cause));
  }

 private:
  std::FILE* f_;
  const drive_sim::DriveSimulator& sim_;
};

// The second CSV of --record-inputs: rec.csv -> rec-io.csv.
std::string io_record_path(const std::string& path) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + "-io" + p.extension().string())).string();
}

// --io-module BUS:NODE[:GROUPS_IN[:GROUPS_OUT]]; false with the reason.
bool parse_io_module(const std::string& text, drive_sim::IoModuleSpec& out, std::string& why) {
  std::vector<std::string> parts;
  for (std::size_t pos = 0;;) {
    const auto colon = text.find(':', pos);
    parts.push_back(text.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos));
    if (colon == std::string::npos) break;
    pos = colon + 1;
  }
  if (parts.size() < 2 || parts.size() > 4) {
    why = "expected BUS:NODE[:GROUPS_IN[:GROUPS_OUT]]";
    return false;
  }
  auto whole = [](const std::string& s, int lo, int hi, int& v) {
    char* end = nullptr;
    if (s.empty() || s[0] == '-' || s[0] == '+') return false;
    const long n = std::strtol(s.c_str(), &end, 10);
    if (end != s.c_str() + s.size() || n < lo || n > hi) return false;
    v = static_cast<int>(n);
    return true;
  };
  int node = 0;
  if (!whole(parts[0], 0, 63, out.bus)) {
    why = "bus '" + parts[0] + "' must be a bus index 0, 1, ... (--bus / [can] buses)";
    return false;
  }
  if (!whole(parts[1], 1, 127, node)) {
    why = "node '" + parts[1] + "' must be 1..127";
    return false;
  }
  out.node = static_cast<std::uint8_t>(node);
  if (parts.size() > 2 && !whole(parts[2], 1, 8, out.input_groups)) {
    why = "input groups '" + parts[2] + "' must be 1..8 (0x6000 sub 0)";
    return false;
  }
  if (parts.size() > 3 && !whole(parts[3], 0, 8, out.output_groups)) {
    why = "output groups '" + parts[3] + "' must be 0..8 (0x6200 sub 0)";
    return false;
  }
  return true;
}

// Both observers at once.
class Observers final : public drive_sim::CycleObserver {
 public:
  void add(drive_sim::CycleObserver* o) { list_.push_back(o); }
  void on_cycle(double t, const sim::Plant& plant) noexcept override {
    for (drive_sim::CycleObserver* o : list_) o->on_cycle(t, plant);
  }
  void on_io_outputs(double t, int bus, const drive_sim::SimulatedIoModule& m, drive_sim::SimulatedIoModule::OutputCause cause) noexcept override {
    for (drive_sim::CycleObserver* o : list_) o->on_io_outputs(t, bus, m, cause);
  }

 private:
  std::vector<drive_sim::CycleObserver*> list_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stewart-drive-sim: six simulated CiA 402 servo drives (cyclic synchronous torque) on CAN, on the simulated plant.\n"
               "The other end of stewartd's CAN backend (docs/can-backend.md); on a second PC a hardware-in-the-loop rig.\n"
               "Exit codes: 0 clean (also after SIGINT/SIGTERM or --exit-after-idle), 1 a bus could not be opened,\n"
               "2 bad arguments or configuration."};
  std::string config_path = stewart::default_config_file("stewart-drive-sim.toml");
  std::vector<std::string> bus_specs;
  std::vector<int> leg_bus, leg_node;
  int heartbeat_ms = -1;
  std::string start_pose = "park";
  std::string log_path;
  std::string record_path;
  double exit_after_idle = 0.0;
  double sync_idle = 0.0;
  bool real_time = false;
  double home_switch = 0.0;
  std::string encoder = "absolute";
  std::vector<std::string> fault_texts;
  std::vector<std::string> io_texts;
  app.add_option("--config", config_path, std::string("stewartd's configuration file: [platform], [sim], [loop] rate_hz, [can]") + stewart::default_config_help("stewart-drive-sim.toml"));
  app.add_option("--bus", bus_specs, "Bus spec, repeatable or comma-separated (bus 0, 1, ...): socketcan:IFNAME, IFNAME or udp:PATH; overrides [can] buses");
  app.add_option("--leg-bus", leg_bus, "Bus index of legs 1..6, comma-separated (default [can] leg_bus, else all 0)")
      ->delimiter(',')
      ->expected(6);
  app.add_option("--leg-node", leg_node, "CANopen node of legs 1..6, comma-separated (default [can] leg_node, else 1..6)")
      ->delimiter(',')
      ->expected(6)
      ->check(CLI::Range(1, 127));
  app.add_option("--heartbeat-ms", heartbeat_ms, "Heartbeat producer time (0x1017) at power-on [ms]; the master rewrites it (default [can] heartbeat_ms, else 20)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--start-pose", start_pose, "Where the plant starts, at rest on its brakes")->capture_default_str()->check(CLI::IsMember({"park", "neutral", "end-stops"}));
  app.add_option("--sync-idle", sync_idle,
                 "Wall-clock seconds without SYNC after which the drives' timers (heartbeat, master-heartbeat consumer, SYNC "
                 "watchdog) run on the wall clock again (default [can] lockstep_timeout + 1 s: longer than a lockstep master's "
                 "wait for TPDOs); shorten for a real-time master")
      ->check(CLI::Range(0.001, 60.0));
  app.add_flag("--real-time", real_time,
               "The master runs in real time (not lockstep): a SYNC one or more periods late moves the plant through the "
               "cycles the master skipped, as real axes would (default: one SYNC period per SYNC, whatever its timing)");
  app.add_option("--home-switch", home_switch,
                 "Leg length [m] above which every leg's home switch is on (0x60FD bit 2), for homing (mode 6, methods 19 and 21); "
                 "0 = no switch")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--encoder", encoder,
                 "absolute (counts from [can.drive] zero_offset from the start) or incremental (counts from 0 wherever the leg "
                 "is at power-on, until homing sets it)")
      ->capture_default_str()
      ->check(CLI::IsMember({"absolute", "incremental"}));
  app.add_option("--log", log_path, "CSV of the plant's truth per SYNC cycle: t,l1..l6,X,Y,Z,alpha,beta,gamma");
  app.add_option("--record-inputs", record_path,
                 "CSV of what each drive received per SYNC cycle: t,leg,controlword,torque_permille,rpdo (1: an RPDO came for "
                 "this SYNC),statusword (after it); with --io-module also FILE-io (before the extension: rec.csv -> rec-io.csv), "
                 "each module's outputs at power-on and at every change: t,clock,bus,node,outputs (hex, group 1 in the low byte),"
                 "cause (power-on, rpdo, sdo, master-lost, nmt)");
  app.add_option("--io-module", io_texts,
                 "A CiA 401 I/O module, BUS:NODE[:GROUPS_IN[:GROUPS_OUT]]: bus index, node 1..127 (no drive's on that bus), "
                 "input groups 1..8 (default 1; every line closed at start), output groups 0..8 (default 1); repeatable");
  app.add_option("--exit-after-idle", exit_after_idle, "Exit 0 when no SYNC/NMT frame came for this many seconds (0 = never)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--fault", fault_texts,
                 "Fault knob on simulated time, KIND@SECONDS[:LEG][:ARG]: drop@S:L:SECONDS, delay@S:L:PERIODS, heartbeat-stop@S:L, "
                 "drive-fault@S:L:CODE[:persistent], silent@S:L, bus-off@S:L, glitch@S:L:METRES, drift@S:L:M_PER_S, seize@S:L (held on its brake, the drive still "
                 "enabled), gain@S[:L|all][:FACTOR] (the motor makes FACTOR x the torque, default every leg, 8), no-object@0:L:INDEX, "
                 "no-boot-up@0:L, slow-enable@0:L:SECONDS (a drive without an object, without boot-up message, slow to enable), "
                 "input@S:L|all:BIT[:LEVEL] (0x60FD bit, default 1 = active), io-input@S:NODE:GROUP.BIT[:LEVEL] (an I/O module's "
                 "line, default 0 = opened), io-silent@S:NODE (the module sends nothing), undervoltage@S[:L|all] (EMCY 0x3220), "
                 "brake-slip@S:L[:FACTOR] (the brake holds FACTOR x its capacity, default 0.05), dc-link@S[:L|all]:VOLTS (0x6079 "
                 "reads VOLTS, 560 until then); repeatable");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  std::vector<drive_sim::FaultSpec> faults;
  for (const std::string& t : fault_texts) {
    drive_sim::FaultSpec f;
    std::string why;
    if (!drive_sim::parse_fault(t, f, why)) {
      std::fprintf(stderr, "stewart-drive-sim: --fault %s: %s\n", t.c_str(), why.c_str());
      return 2;
    }
    faults.push_back(f);
  }
  if (faults.size() > 64) {
    std::fprintf(stderr, "stewart-drive-sim: --fault: at most 64 (got %zu)\n", faults.size());
    return 2;
  }

  config::LoadResult<DriveSimConfig> loaded = load_drive_sim_config(config_path);
  if (!loaded.ok()) {
    for (const std::string& e : loaded.errors) std::fprintf(stderr, "%s\n", e.c_str());
    std::fprintf(stderr, "stewart-drive-sim: %zu error(s) in %s\n", loaded.errors.size(), config_path.c_str());
    return 2;
  }
  const DriveSimConfig& cfg = *loaded.value;

  // [can] (its drive scaling defaults to the platform's actuator).
  Plan plan;
  plan.buses = cfg.can.buses;
  plan.leg_bus = cfg.can.leg_bus;
  plan.leg_node = cfg.can.leg_node;
  plan.heartbeat_ms = static_cast<std::uint16_t>(cfg.can.heartbeat_ms);
  plan.lockstep_timeout = cfg.can.lockstep_timeout;
  plan.drive = cfg.can.drive;
  if (!bus_specs.empty()) {
    // Repeatable, and each may be a comma-separated list like [can] buses.
    plan.buses.clear();
    for (const std::string& text : bus_specs)
      for (std::size_t pos = 0; pos <= text.size();) {
        std::size_t end = text.find(',', pos);
        if (end == std::string::npos) end = text.size();
        std::string one = text.substr(pos, end - pos);
        one.erase(0, one.find_first_not_of(" \t"));
        one.erase(one.find_last_not_of(" \t") + 1);
        if (one.empty()) {
          std::fprintf(stderr, "stewart-drive-sim: --bus '%s': an empty bus spec\n", text.c_str());
          return 2;
        }
        plan.buses.push_back(one);
        pos = end + 1;
      }
  }
  if (!leg_bus.empty()) std::copy(leg_bus.begin(), leg_bus.end(), plan.leg_bus.begin());
  if (!leg_node.empty()) std::copy(leg_node.begin(), leg_node.end(), plan.leg_node.begin());
  if (heartbeat_ms >= 0) plan.heartbeat_ms = static_cast<std::uint16_t>(heartbeat_ms);
  for (int i = 0; i < kLegs; ++i) {
    const int b = plan.leg_bus[static_cast<std::size_t>(i)];
    if (b < 0 || b >= static_cast<int>(plan.buses.size())) {
      std::fprintf(stderr, "stewart-drive-sim: leg %d is on bus %d, but %zu bus(es) are given (--bus / [can] buses)\n", i + 1, b,
                   plan.buses.size());
      return 2;
    }
    for (int j = 0; j < i; ++j)
      if (plan.leg_bus[static_cast<std::size_t>(j)] == b && plan.leg_node[static_cast<std::size_t>(j)] == plan.leg_node[static_cast<std::size_t>(i)]) {
        std::fprintf(stderr, "stewart-drive-sim: legs %d and %d are both node %d on bus %d (nodes must be unique per bus)\n", j + 1, i + 1,
                     plan.leg_node[static_cast<std::size_t>(i)], b);
        return 2;
      }
  }

  // The I/O modules: on a given bus, clear of the drives and of each other.
  std::vector<drive_sim::IoModuleSpec> io_modules;
  for (const std::string& t : io_texts) {
    drive_sim::IoModuleSpec m;
    std::string why;
    if (!parse_io_module(t, m, why)) {
      std::fprintf(stderr, "stewart-drive-sim: --io-module %s: %s\n", t.c_str(), why.c_str());
      return 2;
    }
    if (m.bus >= static_cast<int>(plan.buses.size())) {
      std::fprintf(stderr, "stewart-drive-sim: --io-module %s: bus %d, but %zu bus(es) are given (--bus / [can] buses)\n", t.c_str(), m.bus,
                   plan.buses.size());
      return 2;
    }
    for (int i = 0; i < kLegs; ++i)
      if (plan.leg_bus[static_cast<std::size_t>(i)] == m.bus && plan.leg_node[static_cast<std::size_t>(i)] == m.node) {
        std::fprintf(stderr, "stewart-drive-sim: --io-module %s: node %d on bus %d is leg %d's drive\n", t.c_str(), m.node, m.bus, i + 1);
        return 2;
      }
    for (const drive_sim::IoModuleSpec& o : io_modules)
      if (o.bus == m.bus && o.node == m.node) {
        std::fprintf(stderr, "stewart-drive-sim: --io-module %s: node %d on bus %d is already a module\n", t.c_str(), m.node, m.bus);
        return 2;
      }
    io_modules.push_back(m);
  }
  // A module's knob names it by node: one module, and the line must exist.
  for (std::size_t k = 0; k < faults.size(); ++k) {
    const drive_sim::FaultSpec& f = faults[k];
    if (f.kind != drive_sim::FaultSpec::Kind::kIoInput && f.kind != drive_sim::FaultSpec::Kind::kIoSilent) continue;
    const drive_sim::IoModuleSpec* found = nullptr;
    int count = 0;
    for (const drive_sim::IoModuleSpec& m : io_modules)
      if (m.node == f.node) {
        found = &m;
        ++count;
      }
    if (count != 1) {
      std::fprintf(stderr, "stewart-drive-sim: --fault %s: %s\n", fault_texts[k].c_str(),
                   count == 0 ? ("no I/O module is node " + std::to_string(f.node) + " (--io-module BUS:NODE)").c_str()
                              : ("node " + std::to_string(f.node) + " is a module on more than one bus: which one is meant").c_str());
      return 2;
    }
    if (f.kind == drive_sim::FaultSpec::Kind::kIoInput && f.group > found->input_groups) {
      std::fprintf(stderr, "stewart-drive-sim: --fault %s: module node %d has %d input group(s) (--io-module BUS:NODE:GROUPS_IN)\n",
                   fault_texts[k].c_str(), f.node, found->input_groups);
      return 2;
    }
  }

  // The buses.
  std::vector<std::unique_ptr<can::Transport>> owned;
  std::vector<can::Transport*> buses;
  for (const std::string& spec : plan.buses) {
    can::OpenResult r = can::open_transport(spec, {}, true);
    if (!r.ok()) {
      std::fprintf(stderr, "stewart-drive-sim: bus %s: %s\n", spec.c_str(), r.error.c_str());
      return 1;
    }
    buses.push_back(r.transport.get());
    owned.push_back(std::move(r.transport));
  }

  sim::Plant plant(cfg.platform, cfg.sim);
  Pose start = start_pose == "neutral" ? cfg.platform.neutral : cfg.platform.park;
  if (start_pose == "end-stops") {
    // Every leg at its lower end stop: the reference --calibrate-zero uses.
    const FkResult fk = forward_kinematics(cfg.platform.geometry, LegVec::Constant(cfg.platform.limits.hard_min), cfg.platform.park);
    if (!fk.ok()) {
      std::fprintf(stderr, "stewart-drive-sim: --start-pose end-stops: no pose has every leg at hard_min = %g m\n",
                   cfg.platform.limits.hard_min);
      return 2;
    }
    start = fk.pose;
  }
  plant.reset_at_rest(start);

  drive_sim::SimulatorSettings s;
  for (int i = 0; i < kLegs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    s.leg_bus[k] = plan.leg_bus[k];
    s.leg_node[k] = static_cast<std::uint8_t>(plan.leg_node[k]);
    s.scaling[k] = plan.drive.for_leg(static_cast<int>(k));
  }
  s.heartbeat_ms = plan.heartbeat_ms;
  s.sync_period = 1.0 / cfg.rate_hz;
  s.real_time = real_time;
  s.idle_wall = sync_idle > 0.0 ? sync_idle : plan.lockstep_timeout + 1.0;
  s.home_switch = home_switch;
  s.incremental_encoder = encoder == "incremental";
  s.io_modules = io_modules;
  drive_sim::DriveSimulator sim(plant, s, buses, faults);

  Observers observers;
  std::unique_ptr<CsvLog> log;
  if (!log_path.empty()) {
    std::FILE* f = std::fopen(log_path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "stewart-drive-sim: --log %s: %s\n", log_path.c_str(), std::strerror(errno));
      return 2;
    }
    log = std::make_unique<CsvLog>(f);
    observers.add(log.get());
  }
  std::unique_ptr<InputRecord> record;
  if (!record_path.empty()) {
    std::FILE* f = std::fopen(record_path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "stewart-drive-sim: --record-inputs %s: %s\n", record_path.c_str(), std::strerror(errno));
      return 2;
    }
    record = std::make_unique<InputRecord>(f, sim);
    observers.add(record.get());
  }
  std::unique_ptr<IoRecord> io_record;
  if (!record_path.empty() && !io_modules.empty()) {
    const std::string path = io_record_path(record_path);
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "stewart-drive-sim: --record-inputs %s: %s\n", path.c_str(), std::strerror(errno));
      return 2;
    }
    io_record = std::make_unique<IoRecord>(f, sim);
    observers.add(io_record.get());
  }
  sim.set_observer(&observers);

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::string line = "stewart-drive-sim: ready:";
  for (std::size_t b = 0; b < buses.size(); ++b) {
    std::vector<int> legs;
    std::string nodes;
    for (int i = 0; i < kLegs; ++i)
      if (plan.leg_bus[static_cast<std::size_t>(i)] == static_cast<int>(b)) {
        legs.push_back(i);
        nodes += (nodes.empty() ? "" : ",") + std::to_string(plan.leg_node[static_cast<std::size_t>(i)]);
      }
    line += " bus " + std::to_string(b) + " " + buses[b]->name() + " (legs " + (legs.empty() ? std::string("none") : leg_list(legs)) +
            " = nodes " + (nodes.empty() ? std::string("-") : nodes) + ");";
  }
  for (const drive_sim::IoModuleSpec& m : io_modules)
    line += " I/O module node " + std::to_string(m.node) + " on bus " + std::to_string(m.bus) + " (" + std::to_string(m.input_groups) +
            " input group(s), " + std::to_string(m.output_groups) + " output group(s));";
  char tail[320];
  std::snprintf(tail, sizeof tail, " SYNC period %.3f ms until 0x1006%s; wall clock after %.2f s without SYNC; plant at %s; %s encoders%s; %zu fault knob(s)",
                s.sync_period * 1e3, s.real_time ? ", skipped SYNC slots moved through (--real-time)" : "", s.idle_wall,
                start_pose.c_str(), encoder.c_str(), home_switch > 0.0 ? ", home switches" : "", faults.size());
  std::fprintf(stderr, "%s%s\n", line.c_str(), tail);

  std::vector<pollfd> fds(buses.size());
  for (std::size_t b = 0; b < buses.size(); ++b) fds[b] = pollfd{buses[b]->fd(), POLLIN, 0};
  sim.start(monotonic_ns());
  const auto idle_ns = static_cast<std::int64_t>(exit_after_idle * 1e9);
  bool idle_exit = false;
  while (!g_stop.load()) {
    bool tx_waiting = false;
    for (std::size_t b = 0; b < buses.size(); ++b) tx_waiting = tx_waiting || sim.tx_pending(static_cast<int>(b)) > 0;
    // Short waits while a transmit queue is backed up; else 1 ms (the timers' resolution).
    const timespec ts{0, tx_waiting ? 100'000L : 1'000'000L};
    // A bus whose SYNC waits for the other buses' is not read until the
    // cycle runs: waking for its next frames would only spin.
    for (std::size_t b = 0; b < buses.size(); ++b) fds[b].events = sim.sync_pending(static_cast<int>(b)) ? 0 : POLLIN;
    ::ppoll(fds.data(), fds.size(), &ts, nullptr);
    const std::int64_t now = monotonic_ns();
    sim.poll(now);
    if (idle_ns > 0 && now - sim.last_activity_wall_ns() > idle_ns) {
      idle_exit = true;
      break;
    }
  }
  // Frames still queued go out before the exit.
  for (int i = 0; i < 20 && !g_stop.load(); ++i) {
    bool waiting = false;
    for (std::size_t b = 0; b < buses.size(); ++b) waiting = waiting || sim.tx_pending(static_cast<int>(b)) > 0;
    if (!waiting) break;
    sim.poll(monotonic_ns());
  }

  const drive_sim::SimulatorCounters& c = sim.counters();
  std::uint64_t emcys = 0, suppressed = 0, sdo = 0, aborts = 0;
  for (int i = 0; i < kLegs; ++i) {
    const drive_sim::DriveCounters& d = sim.drive(i).counters();
    emcys += d.emcys;
    suppressed += d.suppressed;
    sdo += d.sdo_requests;
    aborts += d.sdo_aborts;
  }
  std::fprintf(stderr,
               "stewart-drive-sim: %s: %llu SYNC cycles (%.3f s simulated, %llu SYNC frames), frames received %llu (+%llu error frames), "
               "sent %llu (%llu send retries, %llu failed, %llu lost to a full queue, %llu held back by fault knobs), "
               "%llu SDO requests (%llu aborted), %llu EMCYs, %llu faults raised\n",
               idle_exit ? "idle, exiting" : "exiting", static_cast<unsigned long long>(c.cycles), sim.sim_time(),
               static_cast<unsigned long long>(c.syncs), static_cast<unsigned long long>(c.received),
               static_cast<unsigned long long>(c.error_frames), static_cast<unsigned long long>(c.sent),
               static_cast<unsigned long long>(c.tx_retries), static_cast<unsigned long long>(c.tx_failed),
               static_cast<unsigned long long>(c.tx_overflow), static_cast<unsigned long long>(suppressed),
               static_cast<unsigned long long>(sdo), static_cast<unsigned long long>(aborts), static_cast<unsigned long long>(emcys),
               static_cast<unsigned long long>(c.faults_raised));
  for (int i = 0; i < sim.io_modules(); ++i) {
    const drive_sim::SimulatedIoModule& m = sim.io_module(i);
    std::fprintf(stderr, "stewart-drive-sim: I/O module node %d on bus %d: %s, sent %llu (%llu held back by fault knobs), %llu RPDOs "
                 "(%llu while the master was lost), %llu SDO requests (%llu aborted), outputs 0x%0*llX\n",
                 m.node(), sim.io_module_bus(i), canopen::to_string(m.nmt_state()), static_cast<unsigned long long>(m.counters().sent),
                 static_cast<unsigned long long>(m.counters().suppressed), static_cast<unsigned long long>(m.counters().rpdos),
                 static_cast<unsigned long long>(m.ignored_rpdos()), static_cast<unsigned long long>(m.counters().sdo_requests),
                 static_cast<unsigned long long>(m.counters().sdo_aborts), 2 * m.output_groups(), static_cast<unsigned long long>(m.outputs()));
  }
  return 0;
}
