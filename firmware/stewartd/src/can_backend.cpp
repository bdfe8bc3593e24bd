// The CAN backend of stewartd (see can_backend.hpp): opens the buses with
// receive filters for the configured drives and the safety lines' I/O
// modules, refuses a bus load above the limit, boots every drive and
// module, and picks the loop's clock: CLOCK_MONOTONIC, or
// in lockstep (simulated drives: [can] lockstep, or --speed max on buses
// that are all simulated) a clock whose time is cycles x period and whose
// sleep waits for the drives' answers to the last SYNC.
#include "stewart/daemon/can_backend.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "stewart/can/transport.hpp"
#include "stewart/drives/bus_load.hpp"
#include "stewart/drives/can_actuators.hpp"
#include "stewart/runtime/monotonic.hpp"

namespace stewartd {

namespace {

using stewart::drives::CanActuators;

// The loop's clock with the CAN backend. Before each sleep it lets the
// master close the cycle (end_cycle(): the SYNC goes out also in cycles the
// runtime did not write). Real time: CLOCK_MONOTONIC. Lockstep: time is
// cycles x period, and the sleep waits for the drives' TPDOs answering that
// SYNC (up to a wall-clock timeout; missing ones then show as stale feedback
// through the runtime's watchdog).
class CanClock final : public stewart::hal::Clock {
 public:
  // Real time counts from the backend's start, so times read like the sim backend's.
  CanClock(bool lockstep, std::int64_t timeout_ns) noexcept
      : lockstep_(lockstep), timeout_ns_(timeout_ns), origin_ns_(stewart::monotonic_ns()) {}
  void attach(CanActuators* a) noexcept { act_ = a; }
  std::int64_t now_ns() noexcept override { return lockstep_ ? now_ : stewart::monotonic_ns() - origin_ns_; }
  void sleep_until(std::int64_t deadline_ns) noexcept override {
    if (act_ != nullptr) act_->end_cycle();
    if (!lockstep_) {
      stewart::sleep_until_monotonic_ns(deadline_ns + origin_ns_);
      return;
    }
    if (act_ != nullptr && !act_->wait_for_answers(timeout_ns_)) ++timeouts_;
    if (deadline_ns > now_) now_ = deadline_ns;
  }
  std::uint64_t timeouts() const noexcept { return timeouts_; }

 private:
  bool lockstep_;
  CanActuators* act_ = nullptr;
  std::int64_t timeout_ns_;
  std::int64_t origin_ns_;
  std::int64_t now_ = 0;
  std::uint64_t timeouts_ = 0;
};

class Backend final : public CanBackend {
 public:
  Backend(bool lockstep, std::int64_t lockstep_timeout_ns, double rate_hz)
      : lockstep_(lockstep), clock_(lockstep, lockstep_timeout_ns), period_ns_(static_cast<std::int64_t>(1e9 / rate_hz)) {}
  // Leaving stewartd leaves the drives disabled, and says so on the bus: the
  // loop ends in the cycle it reached PARKED (or FAULT_HOLD), before a
  // disable could go out, so keep cycling (RPDO1 with controlword 0x0000 and
  // no torque, then SYNC) until no drive reports operation enabled or quick
  // stop, for at most kShutdownCycles; and when this disable is what lets
  // the legs go, for their brakes' engage time too ([can.drive]
  // brake_engage_ms: the drives hold the legs until then, and a drive that
  // lost its master would end that early).
  ~Backend() override {
    if (!act_) return;
    act_->disable();
    stewart::hal::Feedback fb;
    const int brake_cycles = static_cast<int>(std::ceil(act_->brake_engage_time() * 1e9 / static_cast<double>(period_ns_)));
    bool let_go = false;
    for (int i = 0; i < kShutdownCycles + brake_cycles; ++i) {
      act_->read(fb);
      bool active = false;
      for (const auto& l : fb.leg)
        active = active || l.state == stewart::hal::DriveState::kEnabled || l.state == stewart::hal::DriveState::kQuickStop;
      if (i == 0) let_go = active;
      clock_.sleep_until(clock_.now_ns() + period_ns_);  // end_cycle(): the disable goes out with a SYNC
      if (!active && i >= 1 && (!let_go || i >= brake_cycles)) break;
    }
  }
  stewart::hal::Actuators& actuators() noexcept override { return *act_; }
  stewart::hal::Clock& clock() noexcept override { return clock_; }
  stewart::hal::DigitalIo& digital_io() noexcept override { return *act_; }
  void start_homing(bool on) noexcept override { act_->start_homing(on); }
  std::string summary() const override {
    std::string s = act_->summary();
    if (lockstep_) s += "; lockstep, " + std::to_string(clock_.timeouts()) + " cycles timed out waiting for TPDOs";
    return s;
  }

  static constexpr int kShutdownCycles = 200;
  bool lockstep_;
  CanClock clock_;
  std::int64_t period_ns_;
  std::unique_ptr<CanActuators> act_;
};

// A bus whose drives can only be simulated: the user-space bus, or a vcan.
bool simulated_bus(const std::string& spec) {
  if (spec.rfind("udp:", 0) == 0) return true;
  const std::string ifname = spec.rfind("socketcan:", 0) == 0 ? spec.substr(10) : spec;
  return ifname.rfind("vcan", 0) == 0;
}

}  // namespace

bool simulated_buses(const stewart::daemon::DaemonConfig& cfg) {
  return std::all_of(cfg.can.buses.begin(), cfg.can.buses.end(), simulated_bus);
}

CanBackendResult make_can_backend(const stewart::daemon::DaemonConfig& cfg, const std::string& speed,
                                  const stewart::drives::HomingOptions* homing, const CanLines& lines) {
  using namespace stewart;
  const drives::CanConfig& k = cfg.can;
  CanBackendResult r;
  auto refuse = [&](int code, const std::string& why) {
    r.backend.reset();
    r.exit_code = code;
    r.error = "stewartd: can: " + why;
    return std::move(r);
  };

  bool all_simulated = true;
  for (const auto& b : k.buses) all_simulated = all_simulated && simulated_bus(b);
  bool lockstep = k.lockstep;
  if (speed == "max" && !lockstep) {
    if (all_simulated) {
      lockstep = true;
    } else {
      std::fprintf(stderr, "stewartd: can: --speed max applies to simulated drives only (udp: or vcan buses); running on the wall clock\n");
    }
  }

  drives::MasterOptions opt;
  opt.rate_hz = cfg.loop.rate_hz;
  opt.master_node = static_cast<std::uint8_t>(k.master_node);
  opt.heartbeat_ms = k.heartbeat_ms;
  opt.heartbeat_timeout_ms = k.heartbeat_timeout_ms;
  opt.master_heartbeat_ms = k.master_heartbeat_ms;
  opt.sdo_timeout = k.sdo_timeout;
  opt.boot_timeout = k.boot_timeout;
  opt.velocity_pdo = k.velocity_pdo;
  opt.velocity_bandwidth_hz = k.velocity_bandwidth_hz;
  opt.lockstep = lockstep;
  opt.sdo_retries = k.sdo_retries;
  opt.expect_vendor = k.drive.expect_vendor;
  opt.expect_product = k.drive.expect_product;
  opt.boot_writes = k.drive.boot_writes;
  opt.brake_engage_time = 1e-3 * k.drive.brake_engage_ms;
  opt.quick_stop_deceleration = k.drive.quick_stop_deceleration;
  opt.dc_link_min = k.drive.dc_link_min;
  if (homing != nullptr) opt.homing = *homing;

  std::array<drives::DriveSpec, hal::kLegs> spec{};
  for (int i = 0; i < hal::kLegs; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    drives::DriveSpec& d = spec[ui];
    d.bus = k.leg_bus[ui];
    d.node = static_cast<std::uint8_t>(k.leg_node[ui]);
    d.scaling = k.drive.for_leg(i);
    const std::string& w = k.drive.watches_master[ui];
    d.watch = w == "none" ? drives::MasterWatch::kNone
                          : (w == "node-guarding" ? drives::MasterWatch::kNodeGuarding : drives::MasterWatch::kHeartbeat);
  }

  // The safety lines, before anything is opened: what each bus carries for them.
  drives::LinePlan plan;
  if (hal::Result p = drives::plan_lines(lines.inputs, lines.outputs, spec, static_cast<int>(k.buses.size()), opt.master_node, plan);
      !p.ok)
    return refuse(2, p.message + " ([safety] in " + cfg.source + "); nothing was enabled");

  // The bus load, before anything is opened.
  {
    std::vector<std::string> refused;
    for (std::size_t b = 0; b < k.buses.size(); ++b) {
      drives::BusTraffic t;
      t.drives = static_cast<int>(std::count(k.leg_bus.begin(), k.leg_bus.end(), static_cast<int>(b)));
      t.rpdo_bytes = 4;
      t.tpdo_bytes = k.velocity_pdo ? std::vector<int>{8, 4} : std::vector<int>{8};
      t.heartbeat_ms = k.heartbeat_ms;
      t.master_heartbeat_ms = k.master_heartbeat_ms;
      drives::add_line_traffic(plan, static_cast<int>(b), t);
      if (k.drive.dc_link_min > 0.0) t.dc_link_every = drives::dc_link_every(cfg.loop.rate_hz);
      const std::string why = drives::check_bus_load(k.buses[b], t, cfg.loop.rate_hz, k.bitrate, k.load_limit, hal::kLegs);
      if (!why.empty()) {
        refused.push_back(why);
      } else {
        std::fprintf(stderr, "stewartd: can: %s\n", drives::describe_bus_load(k.buses[b], t, cfg.loop.rate_hz, k.bitrate).c_str());
      }
    }
    if (!refused.empty()) {
      std::string all;
      for (const auto& s : refused) all += (all.empty() ? "" : "\nstewartd: can: ") + s;
      return refuse(2, all + " ([can] buses/leg_bus, [loop] rate_hz, [can] load_limit in " + cfg.source +
                           "); nothing was enabled");
    }
  }

  // The buses, each with the receive filters of its drives and modules.
  std::vector<std::unique_ptr<can::Transport>> buses;
  for (std::size_t b = 0; b < k.buses.size(); ++b) {
    const std::vector<can::Filter> filters = drives::receive_filters(spec, plan, static_cast<int>(b), k.drive.dc_link_min > 0.0);
    can::OpenResult o = can::open_transport(k.buses[b], filters, true);
    if (!o.ok()) return refuse(1, "bus " + std::to_string(b) + " (" + k.buses[b] + "): " + o.error + "; nothing was enabled");
    buses.push_back(std::move(o.transport));
  }

  auto backend = std::make_unique<Backend>(lockstep, static_cast<std::int64_t>(k.lockstep_timeout * 1e9), cfg.loop.rate_hz);
  backend->act_ = std::make_unique<CanActuators>(std::move(buses), spec, opt, &backend->clock_);
  backend->clock_.attach(backend->act_.get());
  if (hal::Result c = backend->act_->configure(lines.inputs, lines.outputs); !c.ok)
    return refuse(2, c.message + " ([safety] in " + cfg.source + "); nothing was enabled");
  if (hal::Result b = backend->act_->boot(); !b.ok) return refuse(1, b.message);
  std::fprintf(stderr, "stewartd: can: %d drives booted on %zu bus%s%s\n", hal::kLegs, k.buses.size(),
               k.buses.size() == 1 ? "" : "es", lockstep ? " (lockstep: loop time = SYNC count x period)" : "");
  if (plan.drive_inputs)
    std::fprintf(stderr, "stewartd: can: every drive sends its digital inputs 0x60FD in TPDO3 (0x380 + node, on change and "
                         "every %u ms) for the safety lines\n", static_cast<unsigned>(drives::kInputEventTimerMs));
  if (k.drive.dc_link_min > 0.0)
    std::fprintf(stderr, "stewartd: can: every drive sends its DC-link voltage 0x6079 in TPDO4 (0x480 + node, every %d "
                         "SYNCs): below %.0f V the platform parks ([can.drive] dc_link_min)\n",
                 drives::dc_link_every(cfg.loop.rate_hz), k.drive.dc_link_min);
  for (const drives::IoModuleSpec& m : plan.modules)
    std::fprintf(stderr, "stewartd: can: I/O module node %d on %s booted: %d input group%s in TPDO1, %d output group%s in RPDO1\n",
                 m.node, k.buses[static_cast<std::size_t>(m.bus)].c_str(), m.groups_in, m.groups_in == 1 ? "" : "s",
                 m.groups_out, m.groups_out == 1 ? "" : "s");
  if (k.drive.homing_method != 0 && homing == nullptr)
    std::fprintf(stderr,
                 "stewartd: can: NOTE: [can.drive] homing_method = %d: these drives know where their legs are only once homed "
                 "since they powered on (stewartd --home); unhomed, the lengths they report are wrong (where they make no pose "
                 "the start is refused: FAULT forward-kinematics)\n",
                 k.drive.homing_method);
  if (!k.drive.boot_writes.empty() || !k.drive.dcf.empty())
    std::fprintf(stderr,
                 "stewartd: can: drive profile %s: %zu value(s) written to each drive at boot and read back where readable "
                 "(%zu from [can.drive.sdo]; %d PDO entries of the profile left out: the master maps the PDOs)\n",
                 k.drive.dcf.empty() ? "(none)" : k.drive.dcf.c_str(), k.drive.boot_writes.size(), k.drive.sdo.size(),
                 k.drive.dcf_pdo_skipped);
  for (int i = 0; i < hal::kLegs; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    std::fprintf(stderr, "stewartd: can: leg %d (node %d on %s): %s\n", i + 1, k.leg_node[ui],
                 k.buses[static_cast<std::size_t>(k.leg_bus[ui])].c_str(), drives::describe(backend->act_->identity(i)).c_str());
    if (spec[ui].watch == drives::MasterWatch::kNone)
      std::fprintf(stderr,
                   "stewartd: can: WARNING: leg %d: drive_watches_master = \"none\": the drive does not watch stewartd. If "
                   "stewartd stops (a crash, kill -9, a hung PC, a cut cable) this drive keeps its last torque until its own "
                   "command timeout acts, if it has one: only that timeout and the drive's own limits then protect the "
                   "platform and the people on it. Set the drive's timeout (and its abort connection option 0x6007 to quick "
                   "stop) with its vendor's tool before running it so\n",
                   i + 1);
    if (const drives::DriveIdentity& id = backend->act_->identity(i); id.sdo_retries > 0)
      std::fprintf(stderr,
                   "stewartd: can: NOTE: leg %d: %d SDO transfer%s at boot went wrong and %s tried again ([can] sdo_retries = "
                   "%d), the last after: %s\n",
                   i + 1, id.sdo_retries, id.sdo_retries == 1 ? "" : "s", id.sdo_retries == 1 ? "was" : "were", k.sdo_retries,
                   id.sdo_retry.c_str());
    if (!backend->act_->identity(i).boot_up_seen)
      std::fprintf(stderr,
                   "stewartd: can: NOTE: leg %d's drive sent no boot-up message after NMT reset communication; it answered an "
                   "SDO read of 0x1000 and was booted (a drive that was already up, or a lost frame)\n",
                   i + 1);
    if (backend->act_->identity(i).quick_stop_option && k.drive.quick_stop_deceleration > 0.0 &&
        !backend->act_->identity(i).quick_stop_deceleration)
      std::fprintf(stderr,
                   "stewartd: can: NOTE: leg %d's drive has no quick stop deceleration (0x6085): its quick stop slows the leg "
                   "at its own rate, not [can.drive] quick_stop_deceleration = %g m/s^2\n",
                   i + 1, k.drive.quick_stop_deceleration);
    if (!backend->act_->identity(i).quick_stop_option)
      std::fprintf(stderr,
                   "stewartd: can: WARNING: leg %d's drive has no quick stop option code (0x605A): a quick stop (FAULT_HOLD) does "
                   "what its own default is, which may be to drop to \"switch on disabled\" on its brake rather than hold\n",
                   i + 1);
  }
  r.backend = std::move(backend);
  r.exit_code = 0;
  return r;
}

}  // namespace stewartd
