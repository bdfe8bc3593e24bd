#include "stewart/hal/digital_io.hpp"

namespace stewart::hal {

std::string describe(const DigitalSource& s, bool output) {
  switch (s.kind) {
    case DigitalSource::Kind::kDrive:
      return "leg " + std::to_string(s.leg + 1) + "'s digital inputs 0x60FD bit " + std::to_string(s.bit);
    case DigitalSource::Kind::kIoModule:
      return "CiA 401 module node " + std::to_string(s.node) + " on bus " + std::to_string(s.bus) + ", " +
             (output ? "0x6200" : "0x6000") + " sub " + std::to_string(s.group) + " bit " + std::to_string(s.bit);
    case DigitalSource::Kind::kGpio: return "GPIO " + s.chip + " line " + std::to_string(s.line);
  }
  return "?";
}

}  // namespace stewart::hal
