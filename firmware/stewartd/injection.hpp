// stewartd --inject: faults injected at a loop time, for the integration
// tests and the fault matrix (tests/reliability/fault_matrix.py). The
// firmware sees them exactly as it would see them from hardware: through the
// sim backend's drives (SimActuators' fault knobs), the clock (a stalled
// machine) or a real signal. With the CAN backend only the machine-side kinds
// apply; the drives' faults are stewart-drive-sim's --fault knobs. Both read
// the one grammar of stewart/common/injection.hpp.
//
//   KIND@SECONDS[:LEG][:ARG]   leg kinds (LEG 1..6, default 1), sim backend only:
//     drive-fault[:CODE]       the drive latches a fault with error code CODE (default 0x2310)
//     disable                  the drive leaves "operation enabled" on its own
//     freeze[:SECONDS]         the leg's feedback stops updating (stale), for good or for SECONDS
//     delay[:CYCLES]           the leg's feedback arrives CYCLES control cycles late from then on (1..16, default 2)
//     nan                      the leg's position reads NaN from then on
//     glitch[:METRES]          one sample of the leg's position reads METRES off (default 0.02)
//     drift[:M_PER_S]          the leg's position runs off at M_PER_S from then on (default 0.2), no jump
//     brake-slip[:FACTOR]      the leg's holding brake holds only FACTOR x its capacity (default 0.05: it slips
//                              under the brake test; at 0 s it is worn from the start)
//     seize                    the leg seizes (or its brake did not release): held where it is,
//                              while its drive goes on reporting "operation enabled"
//   gain@SECONDS[:LEG[:FACTOR]]  the drive applies FACTOR x the commanded force (a wrong torque
//                              scaling), LEG 1..6 or all (default all), FACTOR in (0, 100] (default 8)
//   undervoltage@SECONDS[:LEG] the drive reports its DC link low (a CAN drive's EMCY 0x3220
//                              warning) and goes on holding its leg; LEG 1..6 or all (default all)
//   input-open@SECONDS:INPUT   sim backend: [safety] input INPUT (1.., as --check-config numbers
//   input-close@SECONDS:INPUT  them) reads open (its unhealthy level) / closed again /
//   input-silent@SECONDS:INPUT its source stops answering (stale: reads open after input_timeout)
//   KIND@SECONDS[:ARG]         machine kinds, both backends:
//     stall[:SECONDS]          the loop hangs once for SECONDS (default 0.05)
//     overruns[:COUNT]         COUNT cycles in a row each finish 1.5 periods late (default 5)
//     stop                     an operator stop
//     sigterm                  SIGTERM to this process (as from systemd or kill)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "stewart/runtime/runtime.hpp"
#include "stewart/runtime/stallable_clock.hpp"
#include "stewart/sim/sim_actuators.hpp"
#include "stewart/sim/sim_digital_io.hpp"

namespace stewartd {

struct Injection {
  enum class Kind : std::uint8_t {
    kDriveFault, kDisable, kFreeze, kDelay, kNan, kGlitch, kSeize, kGain, kStall, kOverruns, kStop, kSigterm, kDrift,
    kInputOpen, kInputClose, kInputSilent, kBrakeSlip, kUndervoltage
  };
  // gain's FACTOR when none is given: the smallest round factor that makes
  // today's default law at 1 kHz oscillate within ~20 ms on both backends
  // (sim without feedback delay: 5 grows slowly, 6 and 8 oscillate at ~250 Hz;
  // one cycle of delay, as over CAN: 2 already oscillates at ~111 Hz).
  static constexpr double kDefaultGain = 8.0;
  static constexpr double kMaxGain = 100.0;
  Kind kind = Kind::kStop;
  double at = 0.0;   // loop time [s]
  int leg = 0;       // 0-based (leg kinds); -1 = every leg (gain, undervoltage)
  double arg = 0.0;  // the kind's argument, its default filled in
  // Run state (the loop's): 0 pending, 1 active (freeze for a time, overruns), 2 done.
  int phase = 0;
  int remaining = 0;
};

// True for the kinds that act on a simulated drive (sim backend only).
bool is_leg_kind(Injection::Kind k) noexcept;
const char* to_string(Injection::Kind k) noexcept;

// Parses one --inject text; false with `why` naming the field and what is accepted.
bool parse_injection(const std::string& text, Injection& out, std::string& why);

// Applies the injections whose time has come; called once per cycle by the
// loop's observer (no allocation: the vector is filled before the loop runs).
class Injector {
 public:
  Injector(std::vector<Injection> injections, double period) : injections_(std::move(injections)), period_(period) {}
  // clock: the loop's StallableClock, present when needs_clock().
  void on_cycle(double t, stewart::sim::SimActuators* drives, stewart::runtime::StallableClock* clock, stewart::runtime::Runtime& rt) noexcept;
  bool empty() const noexcept { return injections_.empty(); }
  // A stall or overruns is injected: the loop runs on a StallableClock
  // around the backend's (only then: the production loop waits on the
  // backend's clock itself).
  bool needs_clock() const noexcept;
  // The sim backend's safety lines and each input's healthy level (the
  // input kinds; without them those kinds do nothing).
  void set_io(stewart::sim::SimDigitalIo* io, std::vector<bool> healthy_high) {
    io_ = io;
    healthy_ = std::move(healthy_high);
  }
  // The largest INPUT an injection names (0: none), for the check at start.
  int max_input() const noexcept;
  // Before the first cycle: the input kinds at 0 s (a line open from the
  // start, as at power-on), so that the first cycle already sees them.
  void apply_initial() noexcept;
  // The leg kinds at 0 s on the sim backend's drives before anything runs
  // (stewartd --brake-test runs no loop of the runtime's).
  void apply_initial(stewart::sim::SimActuators& drives) noexcept;

 private:
  std::vector<Injection> injections_;
  double period_;
  stewart::sim::SimDigitalIo* io_ = nullptr;
  std::vector<bool> healthy_;
};

}  // namespace stewartd
