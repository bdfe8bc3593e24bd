// The base's safety inputs and outputs as a backend sees them: digital lines
// that come from a drive's digital inputs (CiA 402 0x60FD), from a CiA 401
// generic I/O module on a CAN bus (inputs 0x6000, outputs 0x6200), or from a
// GPIO line of the controller PC. What each line means (an emergency-stop
// chain's feedback, an interlock, a limit switch, the UPS, a key switch, a
// beacon) is the runtime's business ([safety], runtime/safety.hpp); a
// backend only says how each line reads and how fresh that reading is, and
// sets the outputs it is told to.
//
// Lifecycle as hal::Actuators: configure() off the cyclic path (may
// allocate, may fail with a message naming the line and what the backend
// cannot do); read_inputs()/write_outputs() on it (no allocation, no lock,
// no log), once per cycle.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "stewart/hal/actuators.hpp"

namespace stewart::hal {

// Where a line is.
struct DigitalSource {
  enum class Kind : std::uint8_t {
    kDrive,     // a drive's digital inputs 0x60FD (inputs only): `leg` 0..5, `bit` 0..31
    kIoModule,  // a CiA 401 module: `bus`, `node`, `group` (0x6000/0x6200 sub-index, 1..8 groups of 8 lines), `bit` 0..7
    kGpio,      // a GPIO line of the controller: `chip` (e.g. "gpiochip0"), `line`
  };
  Kind kind = Kind::kDrive;
  int leg = 0;
  int bus = 0;
  std::uint8_t node = 0;
  std::uint8_t group = 1;
  std::uint8_t bit = 0;
  std::string chip;
  int line = 0;
};

// One input's reading: its electrical level, and when the backend last had
// it confirmed by its source (a PDO, an event timer's repeat, a GPIO read).
// known = false: the source has said nothing yet, or is gone (a module's
// heartbeat lost, a drive offline); the runtime treats that as open.
struct InputLevel {
  bool known = false;
  bool high = false;
  std::int64_t stamp_ns = 0;  // on the loop's Clock
};

class DigitalIo {
 public:
  virtual ~DigitalIo() = default;
  // The lines, in the runtime's order: read_inputs() and write_outputs() use
  // the same indices. A source this backend cannot serve fails, naming it.
  virtual Result configure(std::span<const DigitalSource> inputs, std::span<const DigitalSource> outputs) = 0;
  // Cyclic: each configured input's level, in configure()'s order.
  virtual void read_inputs(std::span<InputLevel> out) noexcept = 0;
  // Cyclic: each configured output's level (true = high), in configure()'s order.
  virtual void write_outputs(std::span<const bool> levels) noexcept = 0;
};

// "leg 3's digital inputs 0x60FD bit 31", "CiA 401 module node 20 on bus 0, 0x6000 sub 1 bit 2",
// "GPIO gpiochip0 line 5": for messages.
std::string describe(const DigitalSource& s, bool output = false);

}  // namespace stewart::hal
