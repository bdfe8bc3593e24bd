// stewart-drive-sim --record-inputs read into the trace form (see contract.hpp).
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "contract.hpp"
#include "stewart/canopen/cia402.hpp"

namespace stewart::test {

namespace {

Intent intent_of(std::uint16_t cw) noexcept {
  namespace c = canopen::controlword;
  if ((cw & c::kFaultReset) != 0) return Intent::kFaultReset;
  // Shutdown, switch on, enable operation: the steps of an enable (the
  // master sends them only then); quick stop: bit 2 clear with bit 1 set.
  if ((cw & 0x0007) == 0x0006 || (cw & 0x0007) == 0x0007) return Intent::kEnable;
  if ((cw & 0x0006) == 0x0002) return Intent::kQuickStop;
  return Intent::kDisable;
}

}  // namespace

DriveTrace read_drive_record(const std::string& path, double newtons_per_permille) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line) || line != "t,leg,controlword,torque_permille,rpdo,statusword")
    throw std::runtime_error(path + ":1: not a stewart-drive-sim --record-inputs file: " + line);
  DriveTrace tr;
  int n = 1;
  std::array<Received, kLegs> row{};
  int legs_in_row = 0;
  while (std::getline(in, line)) {
    ++n;
    double t = 0.0;
    int leg = 0, torque = 0, rpdo = 0;
    unsigned cw = 0, sw = 0;
    if (std::sscanf(line.c_str(), "%lf,%d,0x%x,%d,%d,0x%x", &t, &leg, &cw, &torque, &rpdo, &sw) != 6 || leg < 1 || leg > kLegs ||
        leg != legs_in_row + 1)
      throw std::runtime_error(path + ":" + std::to_string(n) + ": malformed: " + line);
    Received& x = row[static_cast<std::size_t>(leg - 1)];
    x.intent = intent_of(static_cast<std::uint16_t>(cw));
    x.fresh = rpdo != 0;
    const canopen::PowerState ps = canopen::decode_statusword(static_cast<std::uint16_t>(sw));
    x.enabled = ps == canopen::PowerState::kOperationEnabled;
    x.fault = ps == canopen::PowerState::kFault || ps == canopen::PowerState::kFaultReactionActive;
    x.force = torque * newtons_per_permille;
    if (++legs_in_row == kLegs) {
      tr.t.push_back(t);
      tr.cycle.push_back(row);
      legs_in_row = 0;
    }
  }
  return tr;
}

}  // namespace stewart::test
