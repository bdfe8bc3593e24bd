// The holding-brake test (docs/safety.md, "Brake test"): parked on its
// brakes, every brake held closed with the drives enabled (hal::Actuators::
// hold_brakes), each leg in turn pushes with +factor x its static load and
// pulls with -factor x it for hold_time each, in cyclic synchronous torque
// against its closed brake, while the others stay at their static load; a
// leg that moves more than max_travel fails. Then the drives are disabled
// and the brakes handed back. As the servo drives' own brake-test blocks do
// (Beckhoff's, Staeubli's safe brake test), but with the load the platform
// itself gives each leg.
//
// Off the runtime's state machine: stewartd --brake-test runs it parked, in
// a loop of its own at the loop rate that keeps the HAL's output contract
// (a command every cycle while the drives are enabled).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "stewart/hal/actuators.hpp"
#include "stewart/hal/digital_io.hpp"
#include "stewart/runtime/config.hpp"

namespace stewart::runtime {

struct LegBrakeResult {
  double load = 0.0;          // [N] the leg's static load at the pose it rests in
  double push_travel = 0.0;   // [m] the most it moved while pushing with +factor x load
  double pull_travel = 0.0;   // [m] ... while pulling with -factor x load
  bool tested = false;        // (a brake that slips ends the test: the legs after it are not pushed)
  bool pass = false;
};

struct BrakeTestReport {
  std::string error;  // why it could not run, or (started) why it ended early
  bool started = false;  // the drives were enabled against the brakes: a test that did not pass is a "fail" record
  bool interrupted = false;  // ended early by a signal or by its watcher (a stop), not by what it found
  std::array<LegBrakeResult, kLegs> legs{};
  bool pass = false;  // every leg passed
  double factor = 0.0, hold_time = 0.0, max_travel = 0.0;
  // One line per leg and a verdict, for stdout and the record.
  std::string text() const;
  // The record stewartd keeps ([safety] brake_test_record): "result = "pass"" ... (TOML).
  std::string record(const std::string& when) const;
};

// Told of each of the test's cycles (stewartd's maintenance window: the
// watchdogs, the log, the telemetry): the legs, the command written (zero
// when none was) and the test's view of the safety lines (bit i: input i
// open / not confirmed). false ends the test early, as a signal does.
class BrakeTestWatcher {
 public:
  virtual ~BrakeTestWatcher() = default;
  virtual bool on_cycle(const hal::Feedback& fb, const hal::Command& written, std::uint32_t open,
                        std::uint32_t unknown) noexcept = 0;
};

// Runs the test at cfg.loop.rate_hz on the booted backend; `stop` (a
// signal) ends it early, disabled. The platform must be parked (at rest on
// its brakes): the caller checks.
// With `io` (the backend's safety lines, configured), every [safety] input
// must be heard and closed before anything is enabled, and the test ends
// (disabled, brakes handed back, recorded "fail") when one opens.
BrakeTestReport run_brake_test(hal::Actuators& act, hal::Clock& clock, const RuntimeConfig& cfg, const std::atomic<bool>& stop,
                               hal::DigitalIo* io = nullptr, BrakeTestWatcher* watcher = nullptr);

// A record written by a test, read back: true when it says "fail", or has
// no result line (empty, cut off, another file). Missing: false, and `why`
// says so ("" when it read a pass).
bool brake_test_failed(const std::string& path, std::string& why);

// The parks since the test a record keeps ("parks_since = N", which the
// test writes 0 and stewartd raises at each park with [safety]
// brake_test_every_parks); -1 when there is no record or the line is not a
// count (due), 0 in a record without the line.
int brake_test_parks_since(const std::string& path);
// Rewrites that line (a new file renamed over the old: a crash leaves one
// or the other). Off the cyclic path. "" or why it could not.
std::string record_brake_test_parks(const std::string& path, int parks_since);
// Writes a record (or any of its rewrites) whole: a new file, fsync, renamed
// over the old, the directory synced. "" or why it could not.
std::string write_brake_test_file(const std::string& path, const std::string& text);

}  // namespace stewart::runtime
