// The base's safety chain as the firmware sees it ([safety], docs/safety.md):
// named digital inputs, each with a role and a source line, and outputs
// (beacons, a fault lamp, a ready lamp). The chain itself is hardware — the
// emergency-stop buttons in series, the safety relay, the drives' Safe
// Torque Off, the brakes, the end stops; the firmware watches it, refuses to
// engage while a permissive is open, stops the platform in the way each
// role asks for, and says why. None of it is a certified safety function.
//
// Each input reads "closed" (healthy: the chain closed, the gate shut, no
// limit reached, mains present, the key on) or "open". A line reads closed
// when its level is its configured healthy level and its source confirmed it
// within input_timeout; a line whose source is silent, gone or never heard
// reads open (a broken wire on a normally closed circuit does the same).
// Every change is debounced: the new state must hold for the input's
// debounce time before it counts.
//
//   role          open means                 the runtime's reaction (IEC 60204-1 stop category)
//   estop_chain   the safety relay opened     latch emergency-stop, disable the drives (their STO
//                 (torque is off by hardware) removed torque: category 0); engage and reset refused
//                                             until the chain is closed
//   interlock     a gate, ramp or belt open   engage refused; while engaging or engaged: a park
//                                             (category 2)
//   enable_key    the operator's key off      as interlock
//   limit         a leg at its overtravel     latch limit-switch (leg, side): FAULT_HOLD by the
//                 switch                      drives' quick stop (category 2 in the drives)
//   power         mains lost (UPS on battery) latch power-lost: a park at once (category 2) at
//                                             the [motion] engage speed, which must fit
//                                             power_hold_time (checked at load); engage refused
//
// SafetyMonitor is the cyclic part: allocation-free, noexcept.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "stewart/hal/digital_io.hpp"

namespace stewart::runtime {

enum class SafetyRole : std::uint8_t { kEstopChain, kInterlock, kEnableKey, kLimit, kPower };
const char* to_string(SafetyRole r) noexcept;
enum class OutputRole : std::uint8_t { kMotionActive, kFault, kReady };
const char* to_string(OutputRole r) noexcept;

struct SafetyInput {
  std::string name;
  SafetyRole role = SafetyRole::kInterlock;
  hal::DigitalSource source;
  bool healthy_high = true;  // the level the line reads while closed (healthy)
  double debounce = 0.005;   // [s]
  int leg = -1;              // limit: the leg (0..5)
  int side = 0;              // limit: -1 the lower end, +1 the upper end
};

struct SafetyOutput {
  std::string name;
  OutputRole role = OutputRole::kMotionActive;
  hal::DigitalSource source;
  bool on_high = true;  // the level the line is driven to while its role is on
};

inline constexpr int kMaxSafetyInputs = 32;
inline constexpr int kMaxSafetyOutputs = 16;

struct SafetyConfig {
  std::vector<SafetyInput> inputs;    // at most kMaxSafetyInputs
  std::vector<SafetyOutput> outputs;  // at most kMaxSafetyOutputs
  double input_timeout = 0.3;         // [s] a line its source has not confirmed for this long reads open
  double power_hold_time = 0.0;       // [s] the UPS holds the base this long after mains fail (with a power input)
  double rescue_velocity = 0.02;      // [m/s] the rescue lowering's peak speed (pose space, so each leg's too)
  double rescue_acceleration = 0.1;   // [m/s^2]
  // The holding-brake test (brake_test.hpp).
  double brake_test_factor = 1.3;       // x each leg's static load, both ways
  double brake_test_time = 1.0;         // [s] each way
  double brake_test_ramp = 0.2;         // [s] to the test torque and back
  double brake_test_max_travel = 0.005; // [m] more than this is a brake that slips (the brake's and the drive train's give is less)
  std::string brake_test_record;        // the last test's result ("" none); engage refused while it says "fail"
  bool brake_test_fail_refuses = true;  // false: a failed record is said (start, each refused-not engage) but refuses nothing
  int brake_test_every_parks = 0;       // > 0: a test is due after this many parks since the last (engage refused)
  bool brake_test_at_park = false;      // true: stewartd runs a due test itself, parked, once every line is closed
  bool any() const noexcept { return !inputs.empty() || !outputs.empty(); }
  // The lines in the order the backend's hal::DigitalIo takes them.
  std::vector<hal::DigitalSource> input_sources() const;
  std::vector<hal::DigitalSource> output_sources() const;
};

// The inputs' debounced states, cycle by cycle.
class SafetyMonitor {
 public:
  SafetyMonitor() = default;
  explicit SafetyMonitor(const SafetyConfig& cfg);

  int inputs() const noexcept { return n_; }
  // One cycle: the lines' levels (configure()'s order) at loop time now_ns.
  void update(std::span<const hal::InputLevel> levels, std::int64_t now_ns) noexcept;
  bool closed(int i) const noexcept { return (closed_ & (1u << i)) != 0; }
  // Bit i set: input i reads open (debounced).
  std::uint32_t open_mask() const noexcept { return ~closed_ & all_; }
  // Bit i set: input i's line is not confirmed by its source (stale, silent, never heard).
  std::uint32_t unknown_mask() const noexcept { return unknown_; }
  // The first open input with this role, or -1.
  int first_open(SafetyRole r) const noexcept;
  // The same among the inputs whose source has been heard at least once: a
  // line not heard yet since start (a drive or a module still booting) keeps
  // an engage refused but latches nothing; once heard, open or silent is open.
  int first_open_heard(SafetyRole r) const noexcept;
  // Every input's source has been heard at least once.
  bool all_heard() const noexcept { return heard_ == all_; }
  // Inputs that opened in this cycle (debounced), for edge reactions.
  std::uint32_t opened_now() const noexcept { return opened_; }
  SafetyRole role(int i) const noexcept { return role_[static_cast<std::size_t>(i)]; }
  int leg(int i) const noexcept { return leg_[static_cast<std::size_t>(i)]; }
  int side(int i) const noexcept { return side_[static_cast<std::size_t>(i)]; }

 private:
  int n_ = 0;
  std::uint32_t all_ = 0;
  std::uint32_t closed_ = 0, unknown_ = 0, opened_ = 0, heard_ = 0;
  std::int64_t timeout_ns_ = 0;
  std::array<SafetyRole, kMaxSafetyInputs> role_{};
  std::array<bool, kMaxSafetyInputs> healthy_high_{};
  std::array<std::int64_t, kMaxSafetyInputs> debounce_ns_{};
  std::array<int, kMaxSafetyInputs> leg_{}, side_{};
  // A raw state different from the debounced one, and since when.
  std::array<bool, kMaxSafetyInputs> pending_{};
  std::array<std::int64_t, kMaxSafetyInputs> pending_since_{};
};

}  // namespace stewart::runtime
