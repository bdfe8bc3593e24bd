// The safety lines of the CAN backend (docs/can-backend.md, "Safety lines"):
// which lines the master can serve and what they cost on each bus
// (plan_lines, add_line_traffic, receive_filters), and CanActuators as
// hal::DigitalIo: configure() off the cyclic path, read_inputs() and
// write_outputs() on it. The frames themselves are received in
// can_actuators.cpp (process()) and mapped at boot (boot.cpp).
#include <algorithm>

#include "drives_internal.hpp"
#include "stewart/drives/can_actuators.hpp"

namespace stewart::drives {

namespace {
std::size_t u(int i) { return static_cast<std::size_t>(i); }

int find_module(const LinePlan& plan, int bus, std::uint8_t node) {
  for (std::size_t m = 0; m < plan.modules.size(); ++m)
    if (plan.modules[m].bus == bus && plan.modules[m].node == node) return static_cast<int>(m);
  return -1;
}

// "" when the master can serve the line; else why not, and what it would take.
std::string check_line(const hal::DigitalSource& s, bool output, const std::array<DriveSpec, hal::kLegs>& drives,
                       int bus_count, std::uint8_t master_node) {
  using Kind = hal::DigitalSource::Kind;
  switch (s.kind) {
    case Kind::kGpio:
      return "not a line of the CANopen master: GPIO lines are served by the controller's GPIO backend (the CAN backend "
             "serves a drive's 0x60FD bits and CiA 401 module lines)";
    case Kind::kDrive:
      if (output)
        return "a drive's digital inputs 0x60FD are inputs only: an output needs a CiA 401 module (or a GPIO line)";
      if (s.leg < 0 || s.leg >= hal::kLegs) return "no leg " + std::to_string(s.leg + 1) + " (legs 1..6)";
      if (s.bit > 31) return "0x60FD has bits 0..31";
      return {};
    case Kind::kIoModule: {
      if (s.bus < 0 || s.bus >= bus_count)
        return "no bus " + std::to_string(s.bus) + " in [can] buses (" +
               (bus_count == 1 ? std::string("0 only") : "0.." + std::to_string(bus_count - 1)) + ")";
      if (!canopen::valid_node(s.node)) return "node " + std::to_string(s.node) + " is not a CANopen node id (1..127)";
      for (int i = 0; i < hal::kLegs; ++i)
        if (drives[u(i)].bus == s.bus && drives[u(i)].node == s.node)
          return "node " + std::to_string(s.node) + " on bus " + std::to_string(s.bus) + " is leg " + std::to_string(i + 1) +
                 "'s drive ([can] leg_node): a module needs a node of its own";
      if (s.node == master_node)
        return "node " + std::to_string(s.node) + " is the master's own ([can] master_node): a module needs a node of its own";
      if (s.group < 1 || s.group > cia401::kMaxGroups)
        return "group " + std::to_string(s.group) + " is not one of " + (output ? "0x6200" : "0x6000") + "'s (sub 1..8)";
      if (s.bit > 7) return "bit " + std::to_string(s.bit) + " is not in an 8-line group (bits 0..7)";
      return {};
    }
  }
  return "unknown kind of line";
}

std::string line_name(const hal::DigitalSource& s, bool output, std::size_t i) {
  return std::string(output ? "output " : "input ") + std::to_string(i + 1) + " (" + hal::describe(s, output) + ")";
}
}  // namespace

hal::Result plan_lines(std::span<const hal::DigitalSource> inputs, std::span<const hal::DigitalSource> outputs,
                       const std::array<DriveSpec, hal::kLegs>& drives, int bus_count, std::uint8_t master_node,
                       LinePlan& plan) {
  LinePlan p;
  for (int pass = 0; pass < 2; ++pass) {
    const bool output = pass == 1;
    const auto lines = output ? outputs : inputs;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const hal::DigitalSource& s = lines[i];
      if (const std::string why = check_line(s, output, drives, bus_count, master_node); !why.empty())
        return hal::Result::failure(line_name(s, output, i) + ": " + why);
      if (s.kind == hal::DigitalSource::Kind::kDrive) {
        p.drive_inputs = true;
        continue;
      }
      // Two outputs on one line would fight over it: the last one written would win.
      if (output)
        for (std::size_t k = 0; k < i; ++k)
          if (lines[k].bus == s.bus && lines[k].node == s.node && lines[k].group == s.group && lines[k].bit == s.bit)
            return hal::Result::failure(line_name(s, output, i) + ": the same line as output " + std::to_string(k + 1));
      int m = find_module(p, s.bus, s.node);
      if (m < 0) {
        p.modules.push_back(IoModuleSpec{s.bus, s.node, 0, 0});
        m = static_cast<int>(p.modules.size()) - 1;
      }
      int& groups = output ? p.modules[u(m)].groups_out : p.modules[u(m)].groups_in;
      groups = std::max(groups, static_cast<int>(s.group));
    }
  }
  plan = std::move(p);
  return hal::Result::success();
}

void add_line_traffic(const LinePlan& plan, int bus, BusTraffic& t) {
  t.input_pdo = plan.drive_inputs;
  t.event_timer_ms = kInputEventTimerMs;
  for (const IoModuleSpec& m : plan.modules)
    if (m.bus == bus) t.modules.push_back(ModuleTraffic{m.groups_in, m.groups_out});
}

std::vector<can::Filter> receive_filters(const std::array<DriveSpec, hal::kLegs>& drives, const LinePlan& plan, int bus,
                                         bool dc_link) {
  std::vector<can::Filter> filters;
  for (const DriveSpec& d : drives) {
    if (d.bus != bus) continue;
    for (const std::uint32_t id : {canopen::tpdo_id(1, d.node), canopen::tpdo_id(2, d.node), canopen::emcy_id(d.node),
                                   canopen::sdo_response_id(d.node), canopen::heartbeat_id(d.node)})
      filters.push_back({id, 0x7FF});
    if (plan.drive_inputs) filters.push_back({canopen::tpdo_id(3, d.node), 0x7FF});
    if (dc_link) filters.push_back({canopen::tpdo_id(4, d.node), 0x7FF});
  }
  for (const IoModuleSpec& m : plan.modules) {
    if (m.bus != bus) continue;
    for (const std::uint32_t id : {canopen::tpdo_id(1, m.node), canopen::emcy_id(m.node), canopen::sdo_response_id(m.node),
                                   canopen::heartbeat_id(m.node)})
      filters.push_back({id, 0x7FF});
  }
  return filters;
}

hal::Result CanActuators::configure(std::span<const hal::DigitalSource> inputs, std::span<const hal::DigitalSource> outputs) {
  if (booted_)
    return hal::Result::failure("the safety lines are configured before the boot: the master maps their PDOs and boots "
                                "their modules then");
  LinePlan plan;
  if (hal::Result r = plan_lines(inputs, outputs, spec_, bus_count(), opt_.master_node, plan); !r.ok) return r;
  plan_ = std::move(plan);
  modules_.assign(plan_.modules.size(), Module{});
  for (auto& b : buses_) b.modules.clear();
  for (std::size_t m = 0; m < modules_.size(); ++m) {
    Module& mod = modules_[m];
    mod.spec = plan_.modules[m];
    mod.tpdo = cia401::groups_map(cia401::kInputs8, mod.spec.groups_in);
    mod.rpdo = cia401::groups_map(cia401::kOutputs8, mod.spec.groups_out);
    buses_[u(mod.spec.bus)].modules.push_back(static_cast<int>(m));
  }
  in_.clear();
  out_.clear();
  for (const hal::DigitalSource& s : inputs) {
    if (s.kind == hal::DigitalSource::Kind::kDrive)
      in_.push_back(InLine{true, s.leg, 1, s.bit});
    else
      in_.push_back(InLine{false, find_module(plan_, s.bus, s.node), s.group, s.bit});
  }
  for (const hal::DigitalSource& s : outputs) out_.push_back(OutLine{find_module(plan_, s.bus, s.node), s.group, s.bit});
  return hal::Result::success();
}

void CanActuators::read_inputs(std::span<hal::InputLevel> out) noexcept {
  const std::int64_t now = clock_ != nullptr ? clock_->now_ns() : 0;
  const std::int64_t stale_ns = static_cast<std::int64_t>(kInputStalePeriods) * kInputEventTimerMs * 1'000'000;
  for (std::size_t i = 0; i < out.size(); ++i) {
    hal::InputLevel& o = out[i];
    if (i >= in_.size()) {
      o = hal::InputLevel{};
      continue;
    }
    const InLine& l = in_[i];
    if (l.drive) {
      const Drive& d = (*drive_)[u(l.index)];
      o.known = d.have_inputs && d.have_sample && d.nmt == canopen::NmtState::kOperational && !d.heartbeat_lost &&
                buses_[u(d.bus)].link == hal::LinkFault::kNone && now - d.inputs_ns <= stale_ns;
      o.high = ((d.inputs >> l.bit) & 1u) != 0;
      o.stamp_ns = d.inputs_ns;
    } else {
      const Module& m = modules_[u(l.index)];
      o.known = m.have_inputs && m.nmt == canopen::NmtState::kOperational && !m.heartbeat_lost &&
                buses_[u(m.spec.bus)].link == hal::LinkFault::kNone && now - m.inputs_ns <= stale_ns;
      o.high = ((m.in[u(l.group - 1)] >> l.bit) & 1u) != 0;
      o.stamp_ns = m.inputs_ns;
    }
  }
}

void CanActuators::write_outputs(std::span<const bool> levels) noexcept {
  const std::size_t n = std::min(levels.size(), out_.size());
  for (std::size_t i = 0; i < n; ++i) {
    const OutLine& l = out_[i];
    std::uint8_t& g = modules_[u(l.module)].out[u(l.group - 1)];
    const auto bit = static_cast<std::uint8_t>(1u << l.bit);
    g = levels[i] ? static_cast<std::uint8_t>(g | bit) : static_cast<std::uint8_t>(g & ~bit);
  }
}

}  // namespace stewart::drives
