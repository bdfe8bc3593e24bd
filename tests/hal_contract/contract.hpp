// What the drives received, cycle by cycle, in one form for both backends,
// and the HAL output contract (hal/actuators.hpp) checked on it.
//
// Sources: the sim backend's record (sim::DriveInputObserver: the request in
// force, the force, whether the loop wrote it), and the CAN drives' own
// record (stewart-drive-sim --record-inputs: the controlword and the target
// torque each drive applied at each SYNC, whether an RPDO came for it, its
// statusword after). Both are reduced to the same per-leg Received.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "stewart/common/legs.hpp"

namespace stewart::test {

// What a drive was asked to do in a cycle: the controlword's meaning on CAN,
// the request in force on the sim backend.
enum class Intent : std::uint8_t { kDisable, kEnable, kQuickStop, kFaultReset };
const char* to_string(Intent i) noexcept;

struct Received {
  Intent intent = Intent::kDisable;
  bool fresh = false;    // a command came for this cycle (CAN: an RPDO for this SYNC; sim: the loop wrote)
  bool enabled = false;  // the drive is in "operation enabled" once the cycle's command took effect
  bool fault = false;    // the drive is in fault
  double force = 0.0;    // [N] the force the drive was commanded
};

struct DriveTrace {
  std::vector<double> t;                            // [s] per cycle
  std::vector<std::array<Received, kLegs>> cycle;   // per cycle, per leg
};

// The contract, checked on a trace: no cycle in which an enabled drive that
// is asked to run in torque got no command or a zero force (outside a
// deliberate disable or quick stop, which are other intents; a force
// crossing zero may read 0 for up to two cycles between forces of opposite
// sign); and each leg's sequence of intents (consecutive repeats collapsed).
struct ContractReport {
  std::vector<std::string> violations;  // at most kMaxViolations, then a count
  std::uint64_t violation_count = 0;
  std::uint64_t torque_cycles = 0;       // cycles x legs an enabled drive ran in torque
  double min_abs_force = 0.0;            // over those [N]
  std::array<std::vector<Intent>, kLegs> sequence;
  static constexpr std::size_t kMaxViolations = 10;
};
ContractReport check_contract(const DriveTrace& trace);
std::string describe(const std::vector<Intent>& sequence);  // "disable > enable > disable"

// stewart-drive-sim --record-inputs FILE, with the drives' torque scaling
// (newtons per permille of rated torque). Throws std::runtime_error with the
// file and line on a malformed file.
DriveTrace read_drive_record(const std::string& path, double newtons_per_permille);

}  // namespace stewart::test
