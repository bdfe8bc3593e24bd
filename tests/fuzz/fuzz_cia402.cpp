// libFuzzer target: the CiA 402 power state machine from both ends
// (drivers/canopen/cia402.hpp): decode_statusword on arbitrary statuswords,
// the drive-side DrivePowerMachine fed arbitrary controlwords, updates and
// internal faults, and the master's PowerSequencer closing the loop with it.
//
// Checked after every step: the drive is in a defined state, its statusword
// decodes back to that state, torque follows only in "operation enabled".
// At the end of every input the master asks for "enabled" (resetting a fault
// when there is one): whatever state the input left the drive in, it must
// reach "operation enabled" within 12 cycles.
//
// Input format: steps of 3 bytes, an op byte then a little-endian 16-bit word:
//   op & 3 == 0   the word is a controlword from the bus: drive.controlword(word)
//   op & 3 == 1   drive.update() (one drive cycle)
//   op & 3 == 2   drive.fault() (an internal drive fault)
//   op & 3 == 3   one master cycle: request (op >> 2) % 3 (disabled, enabled,
//                 quick stop), bit 4 asks for a fault reset; the sequencer's
//                 controlword goes to the drive, then drive.update()
// and every word also goes through decode_statusword. A short tail is ignored.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "stewart/canopen/cia402.hpp"

using namespace stewart::canopen;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

void check(const DrivePowerMachine& drive) {
  const PowerState s = drive.state();
  require(s != PowerState::kUnknown && to_string(s) != nullptr);
  require(decode_statusword(drive.statusword()) == s);
  require(drive.torque_enabled() == (s == PowerState::kOperationEnabled));
}

void master_cycle(PowerSequencer& master, DrivePowerMachine& drive, DriveRequest request) {
  const std::uint16_t cw = master.next(decode_statusword(drive.statusword()), request);
  drive.controlword(cw);
  require(drive.last_controlword() == cw);
  drive.update();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  DrivePowerMachine drive;
  PowerSequencer master;
  check(drive);
  for (std::size_t at = 0; at + 3 <= size; at += 3) {
    const std::uint8_t op = data[at];
    const auto word = static_cast<std::uint16_t>(data[at + 1] | (data[at + 2] << 8));
    require(to_string(decode_statusword(word)) != nullptr);
    switch (op & 3) {
      case 0:
        drive.controlword(word);
        require(drive.last_controlword() == word);
        break;
      case 1: drive.update(); break;
      case 2: drive.fault(); break;
      default: {
        if ((op & 0x10) != 0) master.request_fault_reset();
        const auto request = static_cast<DriveRequest>((op >> 2) % 3);
        master_cycle(master, drive, request);
        break;
      }
    }
    check(drive);
  }
  // Liveness: from wherever the input left it, the master enables the drive.
  for (int cycle = 0; cycle < 12 && drive.state() != PowerState::kOperationEnabled; ++cycle) {
    if (drive.state() == PowerState::kFault && !master.fault_reset_pending()) master.request_fault_reset();
    master_cycle(master, drive, DriveRequest::kEnabled);
    check(drive);
  }
  require(drive.state() == PowerState::kOperationEnabled);
  return 0;
}
