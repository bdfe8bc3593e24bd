// One simulated CiA 401 generic I/O module (digital inputs and outputs in
// 8-bit groups) as seen from the CAN bus: the I/O module of a base's safety
// chain (an emergency-stop relay's feedback, gate interlocks, a UPS relay,
// a beacon), as docs/can-backend.md ("stewart-drive-sim", "The I/O
// modules") describes it.
//
// It is a CiA 301 node like the drives (SimulatedNode: SDO server, NMT,
// boot-up, heartbeat producer and consumer, PDOs) with device type
// 0x000F0191 (CiA 401, digital inputs and outputs), the identity 0x1018,
// 0x6000 sub 0 = number of input groups (1..8) and sub 1..N = the input
// groups (u8, read-only, TPDO-mappable; a bit is 1 while its circuit is
// closed), 0x6200 sub 0 = number of output groups (0..8; 0: no 0x6200) and
// sub 1..N = the output groups (u8, RPDO-mappable). Power-on PDOs as CiA
// 401 pre-defines them: TPDO1 = the input groups, RPDO1 = the output groups
// (type 255, event-driven; the master re-maps them).
//
// Outputs go to 0 (the CiA 401 error value, 0x6206 "all outputs" as
// shipped) when the master's heartbeat is lost (with EMCY 0x8130; RPDOs
// are not applied until the heartbeat comes back, then EMCY 0x0000), when
// the module leaves NMT operational, and at every reset. Input lines are
// wires: they keep what set_input() gave them through every reset.
//
// Pure protocol: no transport, no clock. Everything after construction is
// allocation-free.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "stewart/drive_sim/node.hpp"

namespace stewart::drive_sim {

// CiA 401's objects for 8-bit digital groups.
inline constexpr std::uint16_t kReadInputs8 = 0x6000;
inline constexpr std::uint16_t kWriteOutputs8 = 0x6200;
inline constexpr std::uint32_t kDeviceTypeCia401 = 0x000F0191;  // digital inputs and outputs, profile 401

struct IoModuleSettings {
  std::uint8_t node = 20;
  std::uint16_t heartbeat_ms = 20;  // 0x1017 at power-on and after a reset
  int input_groups = 1;             // 0x6000 sub 0: 1..8
  int output_groups = 1;            // 0x6200 sub 0: 0..8
  std::uint8_t input_level = 0xFF;  // every input line at power-on (0xFF: all closed, healthy)
  std::uint32_t device_type = kDeviceTypeCia401;
  std::uint32_t vendor_id = 0x00535457;  // "STW"
  std::uint32_t product_code = 0x00000401;
  std::uint32_t revision = 0x00010000;
  const char* device_name = "stewart-io-sim";  // 0x1008
  const char* hardware_version = "simulated";
  const char* software_version = "0.1.0";
  bool sends_boot_up = true;
};

class SimulatedIoModule final : public SimulatedNode {
 public:
  static constexpr int kMaxGroups = 8;
  // Why the outputs last changed (the record of stewart-drive-sim --record-inputs).
  enum class OutputCause : std::uint8_t { kPowerOn, kRpdo, kSdo, kMasterLost, kNmt };

  // Groups out of range are clamped (inputs 1..8, outputs 0..8).
  SimulatedIoModule(const IoModuleSettings& settings, FrameSink& sink) noexcept;

  // Power on: every object to its default, boot-up message, pre-operational.
  void power_on(double now) noexcept;
  // SYNC: applies the synchronous RPDO received since the last one, sends
  // the synchronous TPDOs, runs the timers.
  void on_sync(double now) noexcept;
  // Timers: heartbeat producer, master-heartbeat consumer, the event-driven
  // TPDOs (an input changed, the event timer).
  void tick(double now) noexcept;

  // An input line: `group` 1..input_groups(), `bit` 0..7; true = closed.
  void set_input(int group, int bit, bool closed) noexcept;
  std::uint8_t input(int group) const noexcept;
  std::uint8_t output(int group) const noexcept;
  // Every output group, group 1 in the low byte.
  std::uint64_t outputs() const noexcept;
  int input_groups() const noexcept { return inputs_n_; }
  int output_groups() const noexcept { return outputs_n_; }
  // True once after the outputs changed (what and why: outputs(), `cause`).
  bool take_output_change(OutputCause& cause) noexcept;
  const IoModuleSettings& settings() const noexcept { return settings_; }
  // RPDOs that came while the master was lost (not applied).
  std::uint64_t ignored_rpdos() const noexcept { return ignored_rpdos_; }

 private:
  std::uint32_t app_info(std::uint16_t index, std::uint8_t sub, ObjInfo& out) const noexcept override;
  std::uint32_t app_read(std::uint16_t index, std::uint8_t sub) const noexcept override;
  std::uint32_t app_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, double now) noexcept override;
  void apply_rpdo(const canopen::PdoMap& map, std::span<const std::int64_t> values) noexcept override;
  void communication_defaults() noexcept override;
  void reset_application() noexcept override;
  std::uint8_t error_register() const noexcept override;
  void on_master_lost(double now) noexcept override;
  void on_master_back() noexcept override;
  void on_nmt_change(canopen::NmtState before) noexcept override;

  void set_output(int group, std::uint8_t value, OutputCause cause) noexcept;
  void clear_outputs(OutputCause cause) noexcept;

  IoModuleSettings settings_;
  int inputs_n_ = 1;
  int outputs_n_ = 1;
  std::array<std::uint8_t, kMaxGroups> inputs_{};
  std::array<std::uint8_t, kMaxGroups> outputs_{};
  bool comm_error_ = false;  // error register bit 4: the master's heartbeat was lost
  bool changed_ = false;
  OutputCause cause_ = OutputCause::kPowerOn;
  std::uint64_t ignored_rpdos_ = 0;
};

const char* to_string(SimulatedIoModule::OutputCause c) noexcept;

}  // namespace stewart::drive_sim
