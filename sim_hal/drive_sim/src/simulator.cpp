// Six simulated drives and the I/O modules on CAN buses and the plant, in lockstep with SYNC (see simulator.hpp).
#include "stewart/drive_sim/simulator.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>

#include "stewart/canopen/canopen.hpp"
#include "stewart/common/injection.hpp"

namespace stewart::drive_sim {

namespace co = canopen;
using can::Frame;

// ------------------------------------------------------------------ fault knobs

namespace {

using injection::ArgSpec;
using injection::KindSpec;
using K = FaultSpec::Kind;
constexpr ArgSpec kNoArg{};
constexpr int id(K k) { return static_cast<int>(k); }

// The kinds of --fault in the common grammar (stewart/common/injection.hpp).
const KindSpec kKinds[] = {
    {"drop", id(K::kDrop), KindSpec::Legs::kOne,
     {ArgSpec::Type::kNumber, "SECONDS", 0.1, 0.0, 1e300, true, false, "drop duration", "must be seconds > 0"}},
    {"delay", id(K::kDelay), KindSpec::Legs::kOne,
     {ArgSpec::Type::kWhole, "N", 2, 1, 100, false, false, "delay", "must be a whole number of SYNC periods in 1..100"}},
    {"heartbeat-stop", id(K::kHeartbeatStop), KindSpec::Legs::kOne, kNoArg},
    {"drive-fault", id(K::kDriveFault), KindSpec::Legs::kOne,
     {ArgSpec::Type::kWhole, "CODE", 0x2310, 1, 0xFFFF, false, false, "EMCY code", "must be 0x0001..0xFFFF"}, "persistent"},
    {"silent", id(K::kSilent), KindSpec::Legs::kOne, kNoArg},
    {"bus-off", id(K::kBusOff), KindSpec::Legs::kOne, kNoArg},
    {"glitch", id(K::kGlitch), KindSpec::Legs::kOne,
     {ArgSpec::Type::kNumber, "METRES", 0.02, -10.0, 10.0, false, true, "glitch", "must be metres, non-zero, |x| <= 10"}},
    {"seize", id(K::kSeize), KindSpec::Legs::kOne, kNoArg},
    {"gain", id(K::kGain), KindSpec::Legs::kOneOrAll,
     {ArgSpec::Type::kNumber, "FACTOR", FaultSpec::kDefaultGain, 0.0, FaultSpec::kMaxGain, true, false, "gain factor",
      "must be a number in (0, 100] (the motor makes it x the torque commanded; default 8)"}},
    {"no-object", id(K::kNoObject), KindSpec::Legs::kOne,
     {ArgSpec::Type::kWhole, "INDEX", 0x1016, 0x1000, 0xFFFF, false, false, "object index", "must be 0x1000..0xFFFF"}},
    {"no-boot-up", id(K::kNoBootUp), KindSpec::Legs::kOne, kNoArg},
    {"slow-enable", id(K::kSlowEnable), KindSpec::Legs::kOne,
     {ArgSpec::Type::kNumber, "SECONDS", 1.5, 0.0, 60.0, true, false, "enable delay", "must be seconds in (0, 60]"}},
    {"drift", id(K::kDrift), KindSpec::Legs::kOne,
     {ArgSpec::Type::kNumber, "METRES_PER_SECOND", 0.2, -10.0, 10.0, false, true, "drift rate",
      "must be m/s, non-zero, |x| <= 10"}},
    // Fields of their own (parse_line_fault()): listed here for the names.
    {"input", id(K::kInput), KindSpec::Legs::kNone, kNoArg},
    {"io-input", id(K::kIoInput), KindSpec::Legs::kNone, kNoArg},
    {"io-silent", id(K::kIoSilent), KindSpec::Legs::kNone, kNoArg},
    {"undervoltage", id(K::kUndervoltage), KindSpec::Legs::kOneOrAll, kNoArg},
    {"brake-slip", id(K::kBrakeSlip), KindSpec::Legs::kOne,
     {ArgSpec::Type::kNumber, "FACTOR", 0.05, 0.0, 1.0, false, false, "brake factor",
      "must be a number in [0, 1] (of the brake's capacity; default 0.05)"}},
    {"dc-link", id(K::kDcLink), KindSpec::Legs::kOneOrAll,
     {ArgSpec::Type::kNumber, "VOLTS", 300.0, 0.0, 2000.0, false, false, "DC-link voltage",
      "must be volts in [0, 2000] (0x6079 from then on; default 300)"}},
};

const char* line_usage(K k) {
  switch (k) {
    case K::kInput: return "input@SECONDS:LEG|all:BIT[:LEVEL]";
    case K::kIoInput: return "io-input@SECONDS:NODE:GROUP.BIT[:LEVEL]";
    default: return "io-silent@SECONDS:NODE";
  }
}

bool whole(const std::string& s, int lo, int hi, int& out) {
  int v = 0;
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  if (s.empty() || r.ec != std::errc() || r.ptr != end || v < lo || v > hi) return false;
  out = v;
  return true;
}

// The safety lines' knobs: a node instead of a leg, a line GROUP.BIT, a
// level after the bit; not the common grammar's shape, so read here, with
// messages in its style.
bool parse_line_fault(K kind, const std::string& rest, FaultSpec& out, std::string& why) {
  std::vector<std::string> parts;
  for (std::size_t pos = 0;;) {
    const auto colon = rest.find(':', pos);
    parts.push_back(rest.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos));
    if (colon == std::string::npos) break;
    pos = colon + 1;
  }
  const std::size_t need = kind == K::kIoSilent ? 2 : 3;
  const std::size_t most = kind == K::kIoSilent ? 2 : 4;
  const std::string name = to_string(kind);
  if (parts.size() > most) {
    why = "too many fields for " + name + " (" + line_usage(kind) + ")";
    return false;
  }
  FaultSpec f;
  f.kind = kind;
  {
    double at = 0.0;
    const char* end = parts[0].data() + parts[0].size();
    const auto r = std::from_chars(parts[0].data(), end, at);
    if (parts[0].empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(at) || at < 0.0) {
      why = "time '" + parts[0] + "' is not a number of seconds >= 0";
      return false;
    }
    f.at = at;
  }
  if (parts.size() < need) {
    why = name + (kind == K::kInput ? " needs LEG and BIT" : kind == K::kIoInput ? " needs NODE and GROUP.BIT" : " needs NODE") + " (" +
          line_usage(kind) + ")";
    return false;
  }
  if (kind == K::kInput) {
    // "all": an emergency-stop chain takes the torque off every drive at once.
    int leg = 0;
    if (parts[1] == "all") {
      f.leg = -1;
    } else if (!whole(parts[1], 1, 6, leg)) {
      why = "leg '" + parts[1] + "' must be 1..6 or all";
      return false;
    } else {
      f.leg = leg - 1;
    }
    if (!whole(parts[2], 0, 31, f.bit)) {
      why = "bit '" + parts[2] + "' must be 0..31 (of 0x60FD)";
      return false;
    }
    f.level = true;  // the function active: the limit reached, STO active
  } else {
    if (!whole(parts[1], 1, 127, f.node)) {
      why = "node '" + parts[1] + "' must be 1..127";
      return false;
    }
    if (kind == K::kIoInput) {
      const std::string& line = parts[2];
      const auto dot = line.find('.');
      if (dot == std::string::npos || !whole(line.substr(0, dot), 1, 8, f.group) || !whole(line.substr(dot + 1), 0, 7, f.bit)) {
        why = "line '" + line + "' must be GROUP.BIT, GROUP 1..8 (0x6000 sub-index), BIT 0..7";
        return false;
      }
      f.level = false;  // the circuit opened
    }
  }
  if (parts.size() == 4) {
    int level = 0;
    if (!whole(parts[3], 0, 1, level)) {
      why = "level '" + parts[3] + "' must be 0 or 1";
      return false;
    }
    f.level = level == 1;
  }
  out = f;
  return true;
}

}  // namespace

const char* to_string(FaultSpec::Kind k) noexcept {
  for (const KindSpec& s : kKinds)
    if (s.id == id(k)) return s.name;
  return "?";
}

bool parse_fault(const std::string& text, FaultSpec& out, std::string& why) {
  const auto at = text.find('@');
  if (at != std::string::npos) {
    const std::string name = text.substr(0, at);
    for (const K k : {K::kInput, K::kIoInput, K::kIoSilent})
      if (name == to_string(k)) return parse_line_fault(k, text.substr(at + 1), out, why);
  }
  injection::Parsed p;
  if (!injection::parse(text, kKinds, p, why)) return false;
  out.kind = static_cast<FaultSpec::Kind>(p.id);
  out.at = p.at;
  out.leg = p.leg;
  out.arg = p.arg;
  out.persistent = p.flag;
  out.done = false;
  return true;
}

// ------------------------------------------------------------------ buses

void DriveSimulator::Bus::send(const Frame& f) noexcept {
  if (count == kTxQueue) {
    // Full (a master that does not read this bus for a while): as in a CAN
    // controller's mailboxes the frame of lowest priority (highest
    // identifier: heartbeats before TPDOs) is the one that does not go out.
    ++counters->tx_overflow;
    int worst = -1;
    for (int i = 0; i < count; ++i) {
      const int k = (head + i) % kTxQueue;
      if (worst < 0 || queue[static_cast<std::size_t>(k)].id > queue[static_cast<std::size_t>(worst)].id) worst = k;
    }
    if (worst >= 0 && queue[static_cast<std::size_t>(worst)].id > f.id) queue[static_cast<std::size_t>(worst)] = f;
    return;
  }
  queue[static_cast<std::size_t>((head + count) % kTxQueue)] = f;
  ++count;
  flush();
}

void DriveSimulator::Bus::flush() noexcept {
  while (count > 0) {
    const can::SendStatus st = transport->send(queue[static_cast<std::size_t>(head)]);
    if (st == can::SendStatus::kBusy) {
      ++counters->tx_retries;
      return;  // not now: the next poll() tries again
    }
    if (st == can::SendStatus::kSent) ++counters->sent;
    else ++counters->tx_failed;
    head = (head + 1) % kTxQueue;
    --count;
  }
}

// ------------------------------------------------------------------ simulator

DriveSimulator::DriveSimulator(sim::Plant& plant, const SimulatorSettings& settings, std::span<can::Transport* const> buses,
                               std::span<const FaultSpec> faults)
    : plant_(plant), settings_(settings), bus_(buses.size()), rng_(plant.config().sensor.seed) {
  for (std::size_t b = 0; b < buses.size(); ++b) {
    bus_[b].transport = buses[b];
    bus_[b].counters = &counters_;
  }
  drives_.reserve(kLegs);
  for (int i = 0; i < kLegs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int b = std::clamp(settings.leg_bus[k], 0, static_cast<int>(bus_.size()) - 1);
    settings_.leg_bus[k] = b;
    ++bus_[static_cast<std::size_t>(b)].drives;
    DriveSettings d;
    d.node = settings.leg_node[k];
    d.scaling = settings.scaling[k];
    d.heartbeat_ms = settings.heartbeat_ms;
    d.sync_period = settings.sync_period;
    d.brake_capacity = 2.0 * plant.force_limit();
    d.brake_engage_delay = std::max(0.0, plant.config().drive.brake_engage_delay);
    d.home_switch = settings.home_switch;
    d.incremental_encoder = settings.incremental_encoder;
    drives_.push_back(std::make_unique<SimulatedDrive>(d, bus_[static_cast<std::size_t>(b)]));
  }
  modules_.reserve(settings.io_modules.size());
  for (const IoModuleSpec& m : settings.io_modules) {
    const int b = std::clamp(m.bus, 0, static_cast<int>(bus_.size()) - 1);
    ++bus_[static_cast<std::size_t>(b)].modules;
    IoModuleSettings io;
    io.node = m.node;
    io.heartbeat_ms = settings.heartbeat_ms;
    io.input_groups = m.input_groups;
    io.output_groups = m.output_groups;
    modules_.push_back(Module{b, std::make_unique<SimulatedIoModule>(io, bus_[static_cast<std::size_t>(b)])});
  }
  faults_.assign(faults.begin(), faults.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(faults.size(), 64)));
}

void DriveSimulator::start(std::int64_t wall_ns) noexcept {
  wall_prev_ns_ = wall_ns;
  last_activity_ns_ = wall_ns;
  plant_target_ = plant_.time();
  for (FaultSpec& f : faults_)
    if (!f.done && f.at <= 0.0) {
      f.done = true;
      apply_fault(f);
    }
  for (auto& d : drives_) d->power_on(clock_);
  for (Module& m : modules_) m.module->power_on(clock_);
  report_io();
}

void DriveSimulator::report_io() noexcept {
  for (Module& m : modules_) {
    SimulatedIoModule::OutputCause cause{};
    if (m.module->take_output_change(cause) && observer_ != nullptr) observer_->on_io_outputs(plant_.time(), m.bus, *m.module, cause);
  }
}

void DriveSimulator::advance_clock(std::int64_t wall_ns) noexcept {
  const std::int64_t dt = wall_ns - wall_prev_ns_;
  wall_prev_ns_ = wall_ns;
  if (dt <= 0) return;
  const bool idle = !synced_ || static_cast<double>(wall_ns - last_sync_ns_) * 1e-9 > settings_.idle_wall;
  if (idle) clock_ += static_cast<double>(dt) * 1e-9;
}

int DriveSimulator::poll(std::int64_t wall_ns) noexcept {
  for (Bus& b : bus_) b.flush();
  int taken = 0;
  // Each bus is drained up to its next SYNC; a cycle runs when every bus in
  // use has one (a SYNC waiting too long for the others runs it alone).
  for (bool progress = true; progress;) {
    progress = false;
    for (std::size_t i = 0; i < bus_.size(); ++i) {
      Bus& b = bus_[i];
      Frame f;
      while (!b.sync_pending && b.transport->receive(f)) {
        ++taken;
        progress = true;
        dispatch(static_cast<int>(i), f, wall_ns);
      }
    }
    const std::uint64_t before = counters_.cycles;
    maybe_run_cycle(wall_ns);
    if (counters_.cycles != before) progress = true;
  }
  // After the frames: a SYNC that waited in a queue while this process was
  // not running must not count as a pause of the master.
  advance_clock(wall_ns);
  for (auto& d : drives_) d->tick(clock_);
  for (Module& m : modules_) m.module->tick(clock_);
  report_io();
  for (Bus& b : bus_) b.flush();
  return taken;
}

void DriveSimulator::dispatch(int bus, const Frame& f, std::int64_t wall_ns) noexcept {
  Bus& b = bus_[static_cast<std::size_t>(bus)];
  if (f.is_error()) {
    ++counters_.error_frames;
    return;
  }
  ++counters_.received;
  if (co::is_sync(f)) {
    ++counters_.syncs;
    last_activity_ns_ = wall_ns;
    if (b.drives > 0) {
      b.sync_pending = true;
      b.sync_wall_ns = wall_ns;
    } else {
      // No drive to wait for: its modules take the SYNC now.
      for (Module& m : modules_)
        if (m.bus == bus) m.module->on_sync(clock_);
    }
    return;
  }
  if (f.id == co::kNmtId) {
    ++counters_.nmt;
    last_activity_ns_ = wall_ns;
  }
  for (int i = 0; i < kLegs; ++i)
    if (settings_.leg_bus[static_cast<std::size_t>(i)] == bus) drives_[static_cast<std::size_t>(i)]->on_frame(f, clock_);
  for (Module& m : modules_)
    if (m.bus == bus) m.module->on_frame(f, clock_);
}

void DriveSimulator::maybe_run_cycle(std::int64_t wall_ns) noexcept {
  const double skew = settings_.real_time ? settings_.sync_skew_wall : settings_.idle_wall;
  bool any = false, all = true, stale = false;
  for (const Bus& b : bus_) {
    if (b.drives == 0) continue;
    any = any || b.sync_pending;
    all = all && b.sync_pending;
    stale = stale || (b.sync_pending && static_cast<double>(wall_ns - b.sync_wall_ns) * 1e-9 > skew);
  }
  if (!any || !(all || stale)) return;
  run_cycle(wall_ns);
}

LegSample DriveSimulator::sample(int leg) noexcept {
  const sim::SensorConfig& sc = plant_.config().sensor;
  LegSample s;
  s.position = plant_.leg_length()[leg];
  s.velocity = plant_.leg_velocity()[leg];
  s.force = plant_.actuator_force()[leg];
  if (sc.position_noise > 0.0) s.position += sc.position_noise * normal_(rng_);
  if (sc.velocity_noise > 0.0) s.velocity += sc.velocity_noise * normal_(rng_);
  return s;
}

// The master's SYNC slots since the previous SYNC, from the SYNCs' arrival
// times w_k: slot_k = max(slot_(k-1) + 1, floor((w_k - origin) / T + 1/4)),
// origin = min over k of (w_k - slot_k T), the earliest phase seen. A SYNC up
// to 3/4 of a period late in its slot (jitter) is in its own slot; one that
// comes after an empty slot counts two. (A lockstep master's SYNCs come
// faster than T, always one; but one slower than real time would be taken
// for one that skips: hence SimulatorSettings::real_time.) If this process itself was not running, a burst of
// queued SYNCs arrives at once: the first may count several slots (at most
// kMaxSlots), the rest one each, and the origin moves back so the count
// recovers (the plant's time is then a little ahead of the master's, which
// shifts no sample against the next).
std::int64_t DriveSimulator::slots_since_last_sync(std::int64_t wall_ns, double period) noexcept {
  constexpr std::int64_t kMaxSlots = 4;
  const auto period_ns = static_cast<std::int64_t>(std::llround(period * 1e9));
  if (!slot_started_ || period_ns <= 0) {
    slot_started_ = true;
    slot_ = 0;
    slot_origin_ns_ = wall_ns;
    return 1;
  }
  const auto est = static_cast<std::int64_t>(std::floor(static_cast<double>(wall_ns - slot_origin_ns_) / static_cast<double>(period_ns) + 0.25));
  const std::int64_t slot = std::max(slot_ + 1, est);
  if (wall_ns - slot * period_ns < slot_origin_ns_) slot_origin_ns_ = wall_ns - slot * period_ns;
  const std::int64_t n = std::min(slot - slot_, kMaxSlots);
  if (slot - slot_ > kMaxSlots) slot_origin_ns_ = wall_ns - (slot_ + n) * period_ns;  // a pause of the master: start over
  slot_ += n;
  return n;
}

void DriveSimulator::run_cycle(std::int64_t wall_ns) noexcept {
  std::int64_t sync_wall = wall_ns;  // when the SYNC came (the first bus's)
  for (const Bus& b : bus_)
    if (b.sync_pending) sync_wall = std::min(sync_wall, b.sync_wall_ns);
  for (Bus& b : bus_) {
    b.cycle_sync = b.sync_pending;
    b.sync_pending = false;
  }
  if (!synced_) {
    synced_ = true;
    plant_target_ = plant_.time();
  }
  last_sync_ns_ = wall_ns;
  last_activity_ns_ = wall_ns;
  ++counters_.cycles;
  apply_due_faults();
  const double period = drives_[0]->sync_period();
  // SYNC k at t_k: the RPDOs received since SYNC k-1 take effect ...
  for (auto& d : drives_) d->on_sync(clock_);
  for (Module& m : modules_)
    if (bus_[static_cast<std::size_t>(m.bus)].cycle_sync) m.module->on_sync(clock_);
  // ... their forces act from t_k on ...
  std::array<LegSample, kLegs> s;
  LegVec force;
  for (int i = 0; i < kLegs; ++i) {
    s[static_cast<std::size_t>(i)] = sample(i);
    force[i] = drives_[static_cast<std::size_t>(i)]->actuator_force(s[static_cast<std::size_t>(i)], clock_);
  }
  plant_.set_force_command(force);
  // ... the feedback sampled at t_k goes out ...
  for (int i = 0; i < kLegs; ++i) drives_[static_cast<std::size_t>(i)]->transmit(s[static_cast<std::size_t>(i)], clock_);
  for (Bus& b : bus_) b.flush();
  // ... and the plant moves on to t_(k+1): one period, or more when the
  // master left out SYNC slots (a real-time master that woke too late skips
  // its missed cycles: a real drive's axis moves on through them).
  const double advance = settings_.real_time ? period * static_cast<double>(slots_since_last_sync(sync_wall, period)) : period;
  plant_target_ += advance;
  plant_.advance_to_step(static_cast<std::int64_t>(std::llround(plant_target_ / plant_.dt())));
  sim_time_ += advance;
  clock_ += advance;
  if (observer_ != nullptr) observer_->on_cycle(plant_.time(), plant_);
  report_io();
}

void DriveSimulator::apply_due_faults() noexcept {
  for (FaultSpec& f : faults_)
    if (!f.done && sim_time_ >= f.at - 1e-9) {
      f.done = true;
      apply_fault(f);
    }
}

void DriveSimulator::apply_fault(const FaultSpec& f) noexcept {
  if (f.kind == FaultSpec::Kind::kIoInput || f.kind == FaultSpec::Kind::kIoSilent) {
    for (Module& m : modules_) {
      if (m.module->node() != f.node) continue;
      ++counters_.faults_raised;
      if (f.kind == FaultSpec::Kind::kIoSilent) m.module->go_silent();
      else m.module->set_input(f.group, f.bit, f.level);
    }
    return;
  }
  if (f.kind == FaultSpec::Kind::kGain && f.leg < 0) {  // every drive
    ++counters_.faults_raised;
    for (auto& d : drives_) d->scale_torque(f.arg);
    return;
  }
  if (f.kind == FaultSpec::Kind::kUndervoltage && f.leg < 0) {
    ++counters_.faults_raised;
    for (auto& d : drives_) d->warn_undervoltage();
    return;
  }
  if (f.kind == FaultSpec::Kind::kDcLink && f.leg < 0) {
    ++counters_.faults_raised;
    for (auto& d : drives_) d->set_dc_link(f.arg);
    return;
  }
  if (f.kind == FaultSpec::Kind::kInput && f.leg < 0) {
    ++counters_.faults_raised;
    for (auto& d : drives_) d->set_digital_input(f.bit, f.level);
    return;
  }
  if (f.leg < 0 || f.leg >= kLegs) return;
  ++counters_.faults_raised;
  SimulatedDrive& d = *drives_[static_cast<std::size_t>(f.leg)];
  switch (f.kind) {
    case FaultSpec::Kind::kDrop: d.drop_tpdos_until(clock_ + f.arg); break;
    case FaultSpec::Kind::kDelay: d.delay_tpdos(static_cast<int>(f.arg)); break;
    case FaultSpec::Kind::kHeartbeatStop: d.stop_heartbeat(); break;
    case FaultSpec::Kind::kDriveFault: d.raise_fault(static_cast<std::uint16_t>(f.arg), f.persistent); break;
    case FaultSpec::Kind::kSilent: d.go_silent(); break;
    case FaultSpec::Kind::kGlitch: d.glitch_position(f.arg); break;
    case FaultSpec::Kind::kSeize: d.seize(plant_.leg_length()[f.leg]); break;
    case FaultSpec::Kind::kGain: d.scale_torque(f.arg); break;
    case FaultSpec::Kind::kNoObject:
      d.refuse_object(static_cast<std::uint16_t>(f.arg), SimulatedDrive::kAnySub, canopen::abort::kNoObject);
      break;
    case FaultSpec::Kind::kNoBootUp: d.suppress_boot_up(); break;
    case FaultSpec::Kind::kSlowEnable: d.enable_delay(f.arg); break;
    case FaultSpec::Kind::kDrift: d.drift_position(f.arg); break;
    case FaultSpec::Kind::kInput: d.set_digital_input(f.bit, f.level); break;
    case FaultSpec::Kind::kUndervoltage: d.warn_undervoltage(); break;
    case FaultSpec::Kind::kBrakeSlip: d.weaken_brake(f.arg); break;
    case FaultSpec::Kind::kDcLink: d.set_dc_link(f.arg); break;
    case FaultSpec::Kind::kIoInput:
    case FaultSpec::Kind::kIoSilent: break;  // above
    case FaultSpec::Kind::kBusOff: {
      const int bi = settings_.leg_bus[static_cast<std::size_t>(f.leg)];
      Bus& b = bus_[static_cast<std::size_t>(bi)];
      if (b.off) break;
      b.off = true;
      for (int i = 0; i < kLegs; ++i)
        if (settings_.leg_bus[static_cast<std::size_t>(i)] == bi) drives_[static_cast<std::size_t>(i)]->set_bus_off(true);
      for (Module& m : modules_)
        if (m.bus == bi) m.module->set_bus_off(true);  // the simulator's controller on that bus serves them too
      b.count = 0;  // a controller that went bus-off loses what it was sending
      // A real controller's error frame would tell the master; the user-space
      // bus has none of its own, so say it on the bus. On SocketCAN: silence.
      if (b.transport->name().rfind("udp:", 0) == 0) {
        Frame e;
        e.id = can::err::kBusOff;
        e.flags = Frame::kError;
        e.len = 8;
        if (b.transport->send(e) == can::SendStatus::kSent) ++counters_.sent;
      }
      break;
    }
  }
}

}  // namespace stewart::drive_sim
