// One simulated CiA 401 generic I/O module (see io_module.hpp).
#include "stewart/drive_sim/io_module.hpp"

#include <algorithm>

#include "stewart/canopen/cia402.hpp"

namespace stewart::drive_sim {

namespace co = canopen;
namespace ab = canopen::abort;

namespace {

constexpr std::uint32_t kInvalid = 0x80000000u;

NodeSettings identity_of(const IoModuleSettings& m) noexcept {
  NodeSettings n;
  n.node = m.node;
  n.heartbeat_ms = m.heartbeat_ms;
  n.device_type = m.device_type;
  n.vendor_id = m.vendor_id;
  n.product_code = m.product_code;
  n.revision = m.revision;
  n.device_name = m.device_name;
  n.hardware_version = m.hardware_version;
  n.software_version = m.software_version;
  n.sends_boot_up = m.sends_boot_up;
  return n;
}

// A mapping entry for one 8-bit group.
constexpr std::uint32_t group_entry(std::uint16_t index, int group) noexcept {
  return (std::uint32_t{index} << 16) | (static_cast<std::uint32_t>(group) << 8) | 8u;
}

}  // namespace

const char* to_string(SimulatedIoModule::OutputCause c) noexcept {
  switch (c) {
    case SimulatedIoModule::OutputCause::kPowerOn: return "power-on";
    case SimulatedIoModule::OutputCause::kRpdo: return "rpdo";
    case SimulatedIoModule::OutputCause::kSdo: return "sdo";
    case SimulatedIoModule::OutputCause::kMasterLost: return "master-lost";
    case SimulatedIoModule::OutputCause::kNmt: return "nmt";
  }
  return "?";
}

SimulatedIoModule::SimulatedIoModule(const IoModuleSettings& settings, FrameSink& sink) noexcept
    : SimulatedNode(identity_of(settings), sink),
      settings_(settings),
      inputs_n_(std::clamp(settings.input_groups, 1, kMaxGroups)),
      outputs_n_(std::clamp(settings.output_groups, 0, kMaxGroups)) {
  inputs_.fill(settings.input_level);
}

void SimulatedIoModule::power_on(double now) noexcept {
  reset_application();
  reset_communication(now);
  changed_ = true;
  cause_ = OutputCause::kPowerOn;
}

void SimulatedIoModule::reset_application() noexcept {
  clear_outputs(OutputCause::kNmt);
  comm_error_ = false;
}

void SimulatedIoModule::communication_defaults() noexcept {
  // CiA 401's pre-defined PDOs: the input groups in TPDO1, the output
  // groups in RPDO1, both event-driven.
  const std::uint8_t node = settings_.node;
  Pdo& t = tpdo_[0];
  t.cob_id = co::tpdo_id(1, node);
  t.type = 255;
  for (int g = 1; g <= inputs_n_; ++g) t.raw[static_cast<std::size_t>(g - 1)] = group_entry(kReadInputs8, g);
  t.map.count = static_cast<std::uint8_t>(inputs_n_);
  Pdo& r = rpdo_[0];
  r.cob_id = co::rpdo_id(1, node) | (outputs_n_ == 0 ? kInvalid : 0u);
  r.type = 255;
  for (int g = 1; g <= outputs_n_; ++g) r.raw[static_cast<std::size_t>(g - 1)] = group_entry(kWriteOutputs8, g);
  r.map.count = static_cast<std::uint8_t>(outputs_n_);
}

// ------------------------------------------------------------------ object dictionary

std::uint32_t SimulatedIoModule::app_info(std::uint16_t index, std::uint8_t sub, ObjInfo& o) const noexcept {
  switch (index) {
    case kReadInputs8:
      if (sub > inputs_n_) return ab::kNoSubindex;
      o = ObjInfo{1, false, static_cast<std::uint8_t>(sub == 0 ? 0 : 2), false};
      return 0;
    case kWriteOutputs8:
      if (outputs_n_ == 0) return ab::kNoObject;
      if (sub > outputs_n_) return ab::kNoSubindex;
      o = sub == 0 ? ObjInfo{1, false, 0, false} : ObjInfo{1, true, 1, false};
      return 0;
    default: return ab::kNoObject;
  }
}

std::uint32_t SimulatedIoModule::app_read(std::uint16_t index, std::uint8_t sub) const noexcept {
  if (index == kReadInputs8) return sub == 0 ? static_cast<std::uint32_t>(inputs_n_) : inputs_[sub - 1u];
  if (index == kWriteOutputs8) return sub == 0 ? static_cast<std::uint32_t>(outputs_n_) : outputs_[sub - 1u];
  return 0;
}

std::uint32_t SimulatedIoModule::app_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, double now) noexcept {
  (void)now;
  if (index != kWriteOutputs8 || sub == 0) return ab::kReadOnly;
  // Lost master: the outputs stay at their error value until it is back.
  if (master_lost()) return ab::kDeviceState;
  set_output(sub, static_cast<std::uint8_t>(value), OutputCause::kSdo);
  return 0;
}

// ------------------------------------------------------------------ outputs

void SimulatedIoModule::apply_rpdo(const co::PdoMap& map, std::span<const std::int64_t> values) noexcept {
  if (master_lost()) {
    ++ignored_rpdos_;
    return;
  }
  for (int i = 0; i < map.count; ++i) {
    const co::PdoEntry& e = map.entry[static_cast<std::size_t>(i)];
    if (e.index == kWriteOutputs8 && e.sub >= 1 && e.sub <= outputs_n_)
      set_output(e.sub, static_cast<std::uint8_t>(values[static_cast<std::size_t>(i)]), OutputCause::kRpdo);
  }
}

void SimulatedIoModule::set_output(int group, std::uint8_t value, OutputCause cause) noexcept {
  std::uint8_t& o = outputs_[static_cast<std::size_t>(group - 1)];
  if (o == value) return;
  o = value;
  changed_ = true;
  cause_ = cause;
}

void SimulatedIoModule::clear_outputs(OutputCause cause) noexcept {
  for (int g = 1; g <= outputs_n_; ++g) set_output(g, 0, cause);
}

void SimulatedIoModule::on_master_lost(double now) noexcept {
  (void)now;
  comm_error_ = true;
  send_emcy(0x8130);  // heartbeat / life guard error
  clear_outputs(OutputCause::kMasterLost);
}

void SimulatedIoModule::on_master_back() noexcept {
  if (!comm_error_) return;
  comm_error_ = false;
  send_emcy(0x0000);  // error reset: nothing is wrong any more
}

void SimulatedIoModule::on_nmt_change(co::NmtState before) noexcept {
  if (before == co::NmtState::kOperational && nmt_state() != co::NmtState::kOperational) clear_outputs(OutputCause::kNmt);
}

std::uint8_t SimulatedIoModule::error_register() const noexcept { return comm_error_ ? 0x11 : 0x00; }

// ------------------------------------------------------------------ inputs, cyclic

void SimulatedIoModule::set_input(int group, int bit, bool closed) noexcept {
  if (group < 1 || group > inputs_n_ || bit < 0 || bit > 7) return;
  std::uint8_t& g = inputs_[static_cast<std::size_t>(group - 1)];
  const auto m = static_cast<std::uint8_t>(1u << bit);
  g = closed ? static_cast<std::uint8_t>(g | m) : static_cast<std::uint8_t>(g & ~m);
}

std::uint8_t SimulatedIoModule::input(int group) const noexcept {
  return group >= 1 && group <= inputs_n_ ? inputs_[static_cast<std::size_t>(group - 1)] : 0;
}

std::uint8_t SimulatedIoModule::output(int group) const noexcept {
  return group >= 1 && group <= outputs_n_ ? outputs_[static_cast<std::size_t>(group - 1)] : 0;
}

std::uint64_t SimulatedIoModule::outputs() const noexcept {
  std::uint64_t v = 0;
  for (int g = outputs_n_; g >= 1; --g) v = (v << 8) | outputs_[static_cast<std::size_t>(g - 1)];
  return v;
}

bool SimulatedIoModule::take_output_change(OutputCause& cause) noexcept {
  if (!changed_) return false;
  changed_ = false;
  cause = cause_;
  return true;
}

void SimulatedIoModule::on_sync(double now) noexcept {
  sync_received(now);
  transmit_tpdos(now, true);
  tick_communication(now);
}

void SimulatedIoModule::tick(double now) noexcept { tick_communication(now); }

}  // namespace stewart::drive_sim
