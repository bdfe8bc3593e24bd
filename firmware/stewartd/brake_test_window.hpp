// The holding-brake test run by the daemon itself ([safety]
// brake_test_at_park): when a test is due (brake_test_every_parks) and the
// platform has rested PARKED for a second, every drive disabled and every
// safety line closed, with no command waiting, the loop hands the drives to
// the test in a maintenance window (runtime/loop.hpp): the test stewartd
// --brake-test runs, with each of its cycles in the log, the status line and
// the telemetry as state BRAKE_TEST and the watchdogs kicked; a stop command
// or a signal ends it early, disabled, its brakes handed back. Its verdict
// goes into the record as --brake-test's does (a pass: the parks count from
// 0; a slip, or an input that opened: fail, engage refused); a test stopped
// early by a command or a signal is no verdict: the record is left as it was
// (still due), and the test runs again once the platform has rested again.
// One that could not start (named in the journal) is tried again at the next
// park only: `stewartd --brake-test` says why by hand. A record that cannot
// be written (a park not counted, or this test's result) starts no test: it
// would not be recorded either.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>

#include "stewart/hal/actuators.hpp"
#include "stewart/hal/digital_io.hpp"
#include "stewart/runtime/brake_test.hpp"
#include "stewart/runtime/config.hpp"
#include "stewart/runtime/loop.hpp"
#include "stewart/runtime/runtime.hpp"

namespace stewartd {

class BrakeTestWindow final : public stewart::runtime::Maintenance, public stewart::runtime::BrakeTestWatcher {
 public:
  // record_mutex: held while the record is written (the reporter thread
  // counts parks into the same file).
  BrakeTestWindow(const stewart::runtime::RuntimeConfig& cfg, stewart::hal::Actuators& drives, stewart::hal::Clock& clock,
                  stewart::hal::DigitalIo* io, stewart::runtime::CycleObserver* observer, const std::atomic<bool>& stop,
                  std::mutex& record_mutex) noexcept
      : cfg_(cfg), drives_(drives), clock_(clock), io_(io), observer_(observer), stop_(stop), record_mutex_(record_mutex) {}

  // How long the platform rests, parked with nothing asked, before the test.
  static constexpr double kRestBefore = 1.0;  // [s]

  bool wanted(const stewart::runtime::Runtime& rt) noexcept override;
  void run(stewart::runtime::Runtime& rt) override;
  bool on_cycle(const stewart::hal::Feedback& fb, const stewart::hal::Command& written, std::uint32_t open,
                std::uint32_t unknown) noexcept override;

  int runs() const noexcept { return runs_; }

 private:
  const stewart::runtime::RuntimeConfig& cfg_;
  stewart::hal::Actuators& drives_;
  stewart::hal::Clock& clock_;
  stewart::hal::DigitalIo* io_;
  stewart::runtime::CycleObserver* observer_;
  const std::atomic<bool>& stop_;
  std::mutex& record_mutex_;
  stewart::runtime::Runtime* rt_ = nullptr;
  std::int64_t ready_since_ns_ = -1;  // -1: not ready for the window
  bool gave_up_ = false;              // a test that could not start: not again before the next park
  std::uint32_t gave_up_at_parks_ = 0;
  int runs_ = 0;
};

}  // namespace stewartd
