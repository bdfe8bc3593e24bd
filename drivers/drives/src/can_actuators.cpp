// The cyclic side of the CANopen master (see can_actuators.hpp); the boot
// sequence is in boot.cpp.
#include "stewart/drives/can_actuators.hpp"

#include <poll.h>

#include <cstdio>

#include "drives_internal.hpp"
#include "stewart/drives/sdo_client.hpp"

namespace stewart::drives {

using canopen::PowerState;

hal::DriveState drive_state(PowerState s) noexcept {
  switch (s) {
    case PowerState::kOperationEnabled: return hal::DriveState::kEnabled;
    case PowerState::kQuickStopActive: return hal::DriveState::kQuickStop;
    case PowerState::kFault:
    case PowerState::kFaultReactionActive: return hal::DriveState::kFault;
    case PowerState::kSwitchOnDisabled:
    case PowerState::kReadyToSwitchOn:
    case PowerState::kSwitchedOn:
    case PowerState::kNotReadyToSwitchOn: return hal::DriveState::kDisabled;
    case PowerState::kUnknown: break;
  }
  return hal::DriveState::kOffline;
}

namespace {
constexpr int kMaxFramesPerDrain = 512;  // per bus and read(): a babbling node cannot hold the loop
std::size_t u(int i) { return static_cast<std::size_t>(i); }
// CiA 301 EMCY 0x32xx: DC link voltage (0x3220 undervoltage).
constexpr bool dc_link_emcy(std::uint16_t code) noexcept { return (code & 0xFF00) == 0x3200; }
// A low 0x6079 is shown with the code a drive would send for it.
constexpr std::uint16_t kDcLinkUndervoltage = 0x3220;
// The code a leg reports: its fault's, else its power warning's.
template <class Drive>
std::uint16_t shown_code(const Drive& d) noexcept {
  return d.emcy_code != 0 ? d.emcy_code : d.power_code != 0 ? d.power_code : d.dc_low ? kDcLinkUndervoltage : 0;
}
}  // namespace

CanActuators::CanActuators(std::vector<std::unique_ptr<can::Transport>> buses, std::array<DriveSpec, hal::kLegs> drives,
                           const MasterOptions& options, hal::Clock* clock)
    : spec_(drives), opt_(options), clock_(clock), drive_(std::make_unique<std::array<Drive, hal::kLegs>>()) {
  buses_.resize(buses.size());
  for (std::size_t b = 0; b < buses.size(); ++b) buses_[b].transport = std::move(buses[b]);
  for (int i = 0; i < hal::kLegs; ++i) {
    Drive& d = (*drive_)[u(i)];
    d.bus = spec_[u(i)].bus;
    d.node = spec_[u(i)].node;
    d.observer = estimation::VelocityObserver(1.0 / opt_.rate_hz, opt_.velocity_bandwidth_hz);
    buses_[u(d.bus)].legs.push_back(i);
  }
  rpdo1_ = rpdo1_map();
  tpdo1_ = tpdo1_map();
  tpdo2_ = tpdo2_map();
  tpdo3_ = tpdo3_map();
  tpdo4_ = tpdo4_map();
}

CanActuators::~CanActuators() = default;

int CanActuators::bus_count() const noexcept { return static_cast<int>(buses_.size()); }

const std::string& CanActuators::bus_name(int bus) const noexcept { return buses_[u(bus)].transport->name(); }

std::string CanActuators::who(int leg) const {
  const Drive& d = (*drive_)[u(leg)];
  return "leg " + std::to_string(leg + 1) + " (node " + std::to_string(d.node) + " on bus " + bus_name(d.bus) + ")";
}

BusTraffic CanActuators::traffic(int bus) const {
  BusTraffic t;
  t.drives = static_cast<int>(buses_[u(bus)].legs.size());
  t.rpdo_bytes = rpdo1_.bytes();
  t.tpdo_bytes = {tpdo1_.bytes()};
  if (opt_.velocity_pdo) t.tpdo_bytes.push_back(tpdo2_.bytes());
  t.heartbeat_ms = opt_.heartbeat_ms;
  t.master_heartbeat_ms = opt_.master_heartbeat_ms;
  add_line_traffic(plan_, bus, t);
  if (opt_.dc_link_min > 0.0) t.dc_link_every = dc_link_every(opt_.rate_hz);
  return t;
}

const DriveIdentity& CanActuators::identity(int leg) const noexcept { return (*drive_)[u(leg)].identity; }

const char* to_string(MasterWatch w) noexcept {
  switch (w) {
    case MasterWatch::kHeartbeat: return "heartbeat";
    case MasterWatch::kNodeGuarding: return "node-guarding";
    case MasterWatch::kNone: return "none";
  }
  return "?";
}

std::string describe(const DriveIdentity& id) {
  char buf[160];
  std::string s = id.name.empty() ? std::string("(no device name)") : "\"" + id.name + "\"";
  std::snprintf(buf, sizeof buf, " vendor 0x%08X", id.vendor);
  s += buf;
  if (id.has_product) {
    std::snprintf(buf, sizeof buf, " product 0x%08X", id.product);
    s += buf;
  }
  if (id.has_revision) {
    std::snprintf(buf, sizeof buf, " revision 0x%08X", id.revision);
    s += buf;
  }
  if (id.has_serial) {
    std::snprintf(buf, sizeof buf, " serial 0x%08X", id.serial);
    s += buf;
  }
  return s;
}

BusCounters CanActuators::counters(int bus) const noexcept {
  const Bus& b = buses_[u(bus)];
  BusCounters c = b.counters;
  const can::TransportCounters& t = b.transport->counters();
  c.sent = t.sent;
  c.received = t.received;
  c.busy = t.busy;
  c.send_failed = t.send_failed;
  c.error_frames = t.error_frames;
  return c;
}

std::string CanActuators::summary() const {
  std::string s;
  for (int b = 0; b < bus_count(); ++b) {
    const BusCounters c = counters(b);
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "%s%s: sent %llu, received %llu, busy %llu, send errors %llu, error frames %llu (bus-off %llu, "
                  "error-passive %llu), EMCYs %llu, heartbeats lost %llu, late TPDOs %llu",
                  b ? "; " : "", bus_name(b).c_str(), static_cast<unsigned long long>(c.sent),
                  static_cast<unsigned long long>(c.received), static_cast<unsigned long long>(c.busy),
                  static_cast<unsigned long long>(c.send_failed), static_cast<unsigned long long>(c.error_frames),
                  static_cast<unsigned long long>(c.bus_off), static_cast<unsigned long long>(c.error_passive),
                  static_cast<unsigned long long>(c.emcys), static_cast<unsigned long long>(c.heartbeats_lost),
                  static_cast<unsigned long long>(c.tpdo_missing));
    s += buf;
    if (c.last_emcy_leg >= 0) {
      std::snprintf(buf, sizeof buf, " (last: 0x%04X %s, leg %d)", c.last_emcy, canopen::emcy_text(c.last_emcy), c.last_emcy_leg + 1);
      s += buf;
    }
  }
  return s;
}

// ------------------------------------------------------------------ requests

hal::RequestResult CanActuators::request_enable() noexcept {
  for (int i = 0; i < hal::kLegs; ++i) {
    const Drive& d = (*drive_)[u(i)];
    const Bus& b = buses_[u(d.bus)];
    if (b.link != hal::LinkFault::kNone)
      return hal::RequestResult::refused(hal::Refusal::kBusDown, i, static_cast<std::uint16_t>(b.link));
    if (d.heartbeat_lost) return hal::RequestResult::refused(hal::Refusal::kHeartbeatLost, i);
    if (!d.have_sample) return hal::RequestResult::refused(hal::Refusal::kNoFeedback, i);
    if (d.power == PowerState::kFault || d.power == PowerState::kFaultReactionActive || d.emcy_error)
      return hal::RequestResult::refused(hal::Refusal::kDriveFault, i, shown_code(d));
  }
  // Bumpless: until the loop's first write() the last command is the force
  // each drive reports (contract 3 in hal/actuators.hpp).
  for (int i = 0; i < hal::kLegs; ++i)
    last_cmd_.force[u(i)] = spec_[u(i)].scaling.permille_to_force((*drive_)[u(i)].torque_permille);
  for (auto& d : *drive_) d.request = canopen::DriveRequest::kEnabled;
  commanded_ = true;
  unwritten_run_ = 0;
  return hal::RequestResult::accepted();
}

void CanActuators::disable() noexcept {
  commanded_ = false;
  for (auto& d : *drive_) d.request = canopen::DriveRequest::kDisabled;
}

void CanActuators::quick_stop() noexcept {
  commanded_ = false;
  for (auto& d : *drive_) d.request = canopen::DriveRequest::kQuickStop;
}

hal::RequestResult CanActuators::request_fault_reset() noexcept {
  // Latched link faults are cleared: if the cause is still there, the next
  // error frame or missed heartbeat latches them again.
  for (auto& b : buses_) b.link = hal::LinkFault::kNone;
  commanded_ = false;
  const std::int64_t now = clock_ != nullptr ? clock_->now_ns() : 0;
  for (int i = 0; i < hal::kLegs; ++i) {
    Drive& d = (*drive_)[u(i)];
    if (d.heartbeat_lost) {
      d.heartbeat_lost = false;
      d.last_hb_ns = now;
    }
    if (d.power == PowerState::kFault) d.seq.request_fault_reset();
    d.emcy_error = false;
    d.request = canopen::DriveRequest::kDisabled;
  }
  for (Module& m : modules_)
    if (m.heartbeat_lost) {
      m.heartbeat_lost = false;
      m.last_hb_ns = now;
    }
  for (int i = 0; i < hal::kLegs; ++i)
    if (!(*drive_)[u(i)].have_sample) return hal::RequestResult::refused(hal::Refusal::kNoFeedback, i);
  return hal::RequestResult::accepted();
}

// ------------------------------------------------------------------ receive

void CanActuators::process(int bus, const can::Frame& f, std::int64_t now) noexcept {
  Bus& b = buses_[u(bus)];
  if (f.is_error()) {
    if ((f.id & can::err::kBusOff) != 0) {
      if (b.link != hal::LinkFault::kBusOff) ++b.counters.bus_off;
      b.link = hal::LinkFault::kBusOff;
    } else if ((f.id & can::err::kController) != 0) {
      const std::uint8_t d1 = f.data[1];
      if ((d1 & (can::err::kCtrlRxPassive | can::err::kCtrlTxPassive)) != 0) {
        if (b.link == hal::LinkFault::kNone) {
          b.link = hal::LinkFault::kErrorPassive;
          ++b.counters.error_passive;
        }
      } else if ((d1 & (can::err::kCtrlRxOverflow | can::err::kCtrlTxOverflow)) != 0) {
        if (b.link == hal::LinkFault::kNone) {
          b.link = hal::LinkFault::kController;
          ++b.counters.controller;
        }
      }
    }
    return;
  }
  if (f.is_rtr() || (f.flags & can::Frame::kExtended) != 0) return;
  const canopen::CobInfo ci = canopen::classify(f.id);
  Drive* d = nullptr;
  int leg = -1;
  for (const int l : b.legs) {
    if ((*drive_)[u(l)].node == ci.node) {
      d = &(*drive_)[u(l)];
      leg = l;
      break;
    }
  }
  if (d == nullptr) {
    process_module(b, ci, f, now);
    return;
  }
  const canopen::DriveScaling& sc = spec_[u(leg)].scaling;
  switch (ci.kind) {
    case canopen::CobKind::kTpdo: {
      std::array<std::int64_t, canopen::PdoMap::kMaxEntries> v{};
      if (ci.pdo == 1) {
        if (!canopen::pdo_unpack(tpdo1_, f, v)) return;
        d->statusword = static_cast<std::uint16_t>(v[0]);
        const PowerState before = d->power;
        d->power = canopen::decode_statusword(d->statusword);
        if ((before == PowerState::kFault || before == PowerState::kFaultReactionActive) && d->power != PowerState::kFault &&
            d->power != PowerState::kFaultReactionActive)
          d->emcy_code = 0;  // out of fault: the error is gone
        const auto counts = static_cast<std::int32_t>(v[1]);
        d->torque_permille = static_cast<std::int16_t>(v[2]);
        const std::int64_t stamp = cyclic_started_ ? last_sync_ns_ : now;
        d->position = sc.counts_to_metres(counts);
        if (!opt_.velocity_pdo) {
          // The observer works in counts (exact integers in a double), so
          // the innovation of a slow leg far from count 0 loses nothing. Its
          // h comes from the stamps, the SYNCs the drive sampled at. Two
          // answers drained after one SYNC (a late frame and the current one)
          // carry the same stamp: the second is h = 0 and changes nothing in
          // the estimate, as with the parabola before.
          d->velocity = sc.count_rate_to_mps(d->observer.update(static_cast<double>(counts), stamp));
        }
        d->counts = counts;
        d->stamp_ns = stamp;
        d->have_sample = true;
        ++d->sequence;
        d->answered1 = sync_count_;
      } else if (ci.pdo == 2 && opt_.velocity_pdo) {
        if (!canopen::pdo_unpack(tpdo2_, f, v)) return;
        d->velocity = sc.count_rate_to_mps(static_cast<double>(static_cast<std::int32_t>(v[0])));
        d->answered2 = sync_count_;
      } else if (ci.pdo == 3 && plan_.drive_inputs) {
        if (!canopen::pdo_unpack(tpdo3_, f, v)) return;
        d->inputs = static_cast<std::uint32_t>(v[0]);
        d->have_inputs = true;
        d->inputs_ns = now;
      } else if (ci.pdo == 4 && opt_.dc_link_min > 0.0) {
        if (!canopen::pdo_unpack(tpdo4_, f, v)) return;
        d->dc_link_mv = static_cast<std::uint32_t>(v[0]);
        d->dc_link_known = true;
      }
      return;
    }
    case canopen::CobKind::kEmcy: {
      std::uint8_t node = 0;
      canopen::Emcy e;
      if (!canopen::decode_emcy(f, node, e)) return;
      ++b.counters.emcys;
      b.counters.last_emcy = e.code;
      b.counters.last_emcy_leg = leg;
      if (e.code == 0) {  // error reset: the drive has no error, nor a warning, left
        d->emcy_code = 0;
        d->emcy_error = false;
        d->power_code = 0;
      } else if (dc_link_emcy(e.code)) {
        // The DC link (0x3220 undervoltage: mains lost, a UPS running out)
        // while the drive may still hold its leg: the runtime parks on a
        // power warning while there is energy left. Latching a drive fault
        // here would drop the legs onto their brakes at once. A drive that
        // faults on it says so in its statusword.
        d->power_code = e.code;
      } else {
        d->emcy_code = e.code;
        d->emcy_error = true;
      }
      return;
    }
    case canopen::CobKind::kHeartbeat: {
      std::uint8_t node = 0;
      canopen::NmtState s{};
      if (!canopen::decode_heartbeat(f, node, s)) return;
      d->nmt = s;
      d->last_hb_ns = now;
      return;
    }
    default: return;
  }
}

void CanActuators::process_module(Bus& b, const canopen::CobInfo& ci, const can::Frame& f, std::int64_t now) noexcept {
  Module* m = nullptr;
  for (const int i : b.modules)
    if (modules_[u(i)].spec.node == ci.node) m = &modules_[u(i)];
  if (m == nullptr) return;
  switch (ci.kind) {
    case canopen::CobKind::kTpdo: {
      if (ci.pdo != 1 || m->spec.groups_in == 0) return;
      std::array<std::int64_t, canopen::PdoMap::kMaxEntries> v{};
      if (!canopen::pdo_unpack(m->tpdo, f, v)) return;
      for (int g = 0; g < m->spec.groups_in; ++g) m->in[u(g)] = static_cast<std::uint8_t>(v[u(g)]);
      m->have_inputs = true;
      m->inputs_ns = now;
      return;
    }
    case canopen::CobKind::kEmcy: {
      std::uint8_t node = 0;
      canopen::Emcy e;
      if (canopen::decode_emcy(f, node, e)) ++b.counters.emcys;
      return;
    }
    case canopen::CobKind::kHeartbeat: {
      std::uint8_t node = 0;
      canopen::NmtState s{};
      if (!canopen::decode_heartbeat(f, node, s)) return;
      m->nmt = s;
      m->last_hb_ns = now;
      return;
    }
    default: return;
  }
}

void CanActuators::drain(std::int64_t now) noexcept {
  can::Frame f;
  for (int b = 0; b < bus_count(); ++b) {
    can::Transport& t = *buses_[u(b)].transport;
    for (int n = 0; n < kMaxFramesPerDrain && t.receive(f); ++n) process(b, f, now);
  }
}

bool CanActuators::all_answered() const noexcept {
  for (const auto& d : *drive_) {
    // A drive that has not answered the last kGiveUpAfter SYNCs is not
    // waited for: a silent drive (or a dead bus) would otherwise cost the
    // lockstep timeout every cycle. Its feedback is stale by then, which is
    // the runtime's watchdog to see; once it answers it is waited for again.
    // (Giving up sooner would not do: in lockstep the loop's time runs far
    // faster than the wall clock, so a drive that was late once and is not
    // waited for falls many cycles behind at once.)
    if (cyclic_started_ && d.answered1 + kGiveUpAfter < sync_count_) continue;
    if (d.answered1 != sync_count_) return false;
    if (opt_.velocity_pdo && d.answered2 != sync_count_) return false;
  }
  return true;
}

bool CanActuators::wait_for_answers(std::int64_t timeout_ns) noexcept {
  const std::int64_t deadline = wall_ns() + timeout_ns;
  std::array<pollfd, kMaxBuses> fds{};
  const int n = bus_count() < kMaxBuses ? bus_count() : kMaxBuses;
  for (;;) {
    drain(clock_ != nullptr ? clock_->now_ns() : 0);
    if (all_answered()) return true;
    const std::int64_t wall = wall_ns();
    const std::int64_t left = deadline - wall;
    if (left <= 0) return false;
    // A long wait (slow drives, a loaded machine): the master's heartbeat
    // still goes out on the wall clock, so the drives do not see it lost.
    const std::int64_t hb_period = static_cast<std::int64_t>(opt_.master_heartbeat_ms) * 1'000'000;
    if (opt_.lockstep && cyclic_started_ && wall - last_master_hb_wall_ >= hb_period) {
      last_master_hb_wall_ = wall;
      send_master_watch();
    }
    for (int b = 0; b < n; ++b) fds[u(b)] = pollfd{buses_[u(b)].transport->fd(), POLLIN, 0};
    const std::int64_t slice = left < hb_period || !opt_.lockstep ? left : hb_period;
    const int ms = static_cast<int>((slice + 999'999) / 1'000'000);
    ::poll(fds.data(), static_cast<nfds_t>(n), ms);
  }
}

void CanActuators::read(hal::Feedback& out) noexcept {
  const std::int64_t now = clock_ != nullptr ? clock_->now_ns() : 0;
  drain(now);
  const std::int64_t hb_timeout = static_cast<std::int64_t>(opt_.heartbeat_timeout_ms) * 1'000'000;
  for (int i = 0; i < hal::kLegs; ++i) {
    Drive& d = (*drive_)[u(i)];
    Bus& b = buses_[u(d.bus)];
    if (cyclic_started_ && d.answered1 != sync_count_) ++b.counters.tpdo_missing;
    // Heartbeats: late on the loop's clock (in lockstep the SYNC count, as
    // the drives count theirs: how loaded the machine is changes nothing).
    if (!d.heartbeat_lost && now - d.last_hb_ns > hb_timeout) {
      d.heartbeat_lost = true;
      ++b.counters.heartbeats_lost;
    }
    if (opt_.dc_link_min > 0.0 && d.dc_link_known) {
      const double volts = 1e-3 * d.dc_link_mv;
      if (volts < opt_.dc_link_min) d.dc_low = true;
      else if (volts >= 1.05 * opt_.dc_link_min) d.dc_low = false;  // hysteresis: a ripple at the minimum does not chatter
    }
    hal::LegFeedback& o = out.leg[u(i)];
    const canopen::DriveScaling& sc = spec_[u(i)].scaling;
    o.position = d.position;
    o.velocity = d.velocity;
    o.force = sc.permille_to_force(d.torque_permille);
    o.state = d.have_sample ? (d.emcy_error ? hal::DriveState::kFault : drive_state(d.power)) : hal::DriveState::kOffline;
    o.fault_code = shown_code(d);
    o.power_warning = d.power_code != 0 || d.dc_low;
    o.drive_status = d.statusword;
    // The boot's priming sample stands for the first cycle (nothing moved: every drive is disabled).
    // (Its age counts from there: the drive's answer to the first SYNC is
    // late only against the loop's start, not against the boot, which may
    // have taken seconds.)
    if (first_read_ && !cyclic_started_) d.stamp_ns = now;
    o.stamp_ns = d.stamp_ns;
    o.sequence = d.sequence;
    o.link = b.link != hal::LinkFault::kNone ? b.link
                                             : (d.heartbeat_lost ? hal::LinkFault::kHeartbeatLost : hal::LinkFault::kNone);
  }
  for (Module& m : modules_) {
    if (!m.heartbeat_lost && now - m.last_hb_ns > hb_timeout) {
      m.heartbeat_lost = true;
      ++buses_[u(m.spec.bus)].counters.heartbeats_lost;
    }
  }
  first_read_ = false;
  cycle_open_ = true;
}

// ------------------------------------------------------------------ send

void CanActuators::write(const hal::Command& cmd) noexcept {
  last_cmd_ = cmd;
  unwritten_run_ = 0;
  send_cycle(&cmd);
}

// The output contract (hal/actuators.hpp): a commanded cycle that ends
// without write() sends the last command again; a second one in a row
// quick-stops every drive (its RPDO1 carries the quick-stop controlword).
// Homing (mode 6) is not commanded in torque: the drives run their own
// homing and the torque field is not theirs to follow.
void CanActuators::end_cycle() noexcept {
  if (!cycle_open_) return;
  if (commanded_ && !opt_.homing.run) {
    ++output_.repeated;
    if (++unwritten_run_ >= 2) {
      quick_stop();
      ++output_.stopped;
      unwritten_run_ = 0;
      send_cycle(nullptr);
      return;
    }
    send_cycle(&last_cmd_);
    return;
  }
  send_cycle(nullptr);
}

void CanActuators::send_cycle(const hal::Command* cmd) noexcept {
  cycle_open_ = false;
  const std::int64_t now = clock_ != nullptr ? clock_->now_ns() : 0;
  const bool first = !cyclic_started_;
  for (int i = 0; i < hal::kLegs; ++i) {
    Drive& d = (*drive_)[u(i)];
    std::uint16_t cw = d.seq.next(d.power, d.request);
    if (homing_start_ && cw == canopen::controlword::kEnableOperation && d.power == PowerState::kOperationEnabled)
      cw = static_cast<std::uint16_t>(cw | canopen::controlword::kHomingStart);
    std::int16_t torque = 0;
    // The target torque goes out with the "enable operation" controlword too,
    // not only once the drive reports operation enabled: it takes effect at
    // the SYNC the drive enables at, so no cycle passes with its leg unheld
    // (the master sees the new state one TPDO later; at 250 Hz two cycles
    // of torque 0 dropped the legs 5 mm while a slow drive came up).
    const bool enabling = d.request == canopen::DriveRequest::kEnabled &&
                          (d.power == PowerState::kOperationEnabled || (cw & 0x008F) == canopen::controlword::kEnableOperation);
    if (cmd != nullptr && enabling) torque = spec_[u(i)].scaling.force_to_permille(cmd->force[u(i)]);
    d.last_controlword = cw;
    d.last_torque = torque;
    const std::array<std::int64_t, 2> v{cw, torque};
    can::Frame f;
    f.id = canopen::rpdo_id(1, d.node);
    canopen::pdo_pack(rpdo1_, v, f);
    buses_[u(d.bus)].transport->send(f);  // kBusy/kFailed are counted by the transport; the drive keeps its last RPDO
  }
  // The modules' outputs, applied at the same SYNC (transmission type 1).
  for (const Module& m : modules_) {
    if (m.spec.groups_out == 0) continue;
    std::array<std::int64_t, canopen::PdoMap::kMaxEntries> v{};
    for (int g = 0; g < m.spec.groups_out; ++g) v[u(g)] = m.out[u(g)];
    can::Frame f;
    f.id = canopen::rpdo_id(1, m.spec.node);
    canopen::pdo_pack(m.rpdo, v, f);
    buses_[u(m.spec.bus)].transport->send(f);
  }
  ++sync_count_;
  last_sync_ns_ = now;
  cyclic_started_ = true;
  const can::Frame sync = canopen::sync_frame();
  for (auto& b : buses_) b.transport->send(sync);

  const std::int64_t period = static_cast<std::int64_t>(opt_.master_heartbeat_ms) * 1'000'000;
  const std::int64_t wall = opt_.lockstep ? wall_ns() : now;
  if (first || now - last_master_hb_ns_ >= period || (opt_.lockstep && wall - last_master_hb_wall_ >= period)) {
    last_master_hb_ns_ = now;
    last_master_hb_wall_ = wall;
    send_master_watch();
  }
}

void CanActuators::send_master_watch() noexcept {
  const can::Frame hb = canopen::heartbeat(opt_.master_node, canopen::NmtState::kOperational);
  for (auto& b : buses_) b.transport->send(hb);
  for (int i = 0; i < hal::kLegs; ++i)
    if (spec_[u(i)].watch == MasterWatch::kNodeGuarding)
      buses_[u((*drive_)[u(i)].bus)].transport->send(canopen::guard_request((*drive_)[u(i)].node));
}

}  // namespace stewart::drives
