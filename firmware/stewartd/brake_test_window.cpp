// The daemon's own brake test (see brake_test_window.hpp).
#include "brake_test_window.hpp"

#include <cstdio>
#include <ctime>
#include <string>

namespace stewartd {

using stewart::runtime::Runtime;
using stewart::runtime::State;

bool BrakeTestWindow::wanted(const Runtime& rt) noexcept {
  // Due because a park could not be counted into the record is a record that
  // cannot be written: a test would not change that (and would run again
  // and again), so none is started for it.
  std::uint32_t code = 0;
  if (!cfg_.safety.brake_test_at_park || rt.brake_test_failed_latched() || !rt.brake_test_due(&code) ||
      code == stewart::runtime::kParkCountLost) {
    ready_since_ns_ = -1;
    return false;
  }
  if (gave_up_ && rt.parks() == gave_up_at_parks_) return false;
  gave_up_ = false;
  if (!rt.ready_for_maintenance()) {
    ready_since_ns_ = -1;
    return false;
  }
  const std::int64_t now = clock_.now_ns();
  if (ready_since_ns_ < 0) ready_since_ns_ = now;
  return static_cast<double>(now - ready_since_ns_) * 1e-9 >= kRestBefore;
}

bool BrakeTestWindow::on_cycle(const stewart::hal::Feedback& fb, const stewart::hal::Command& written, std::uint32_t open,
                               std::uint32_t unknown) noexcept {
  rt_->note_maintenance_cycle(State::kBrakeTest, fb, written, clock_.now_ns(), open, unknown);
  if (observer_ != nullptr) observer_->on_cycle(*rt_, rt_->record());
  return !rt_->stop_pending();
}

void BrakeTestWindow::run(Runtime& rt) {
  rt_ = &rt;
  ready_since_ns_ = -1;
  ++runs_;
  const int since = rt.parks_since_test();
  if (since < 0)
    std::fprintf(stderr, "stewartd: no holding-brake test is recorded: testing the brakes now, parked (state BRAKE_TEST)\n");
  else
    std::fprintf(stderr, "stewartd: a holding-brake test is due (%d parks since the last): testing the brakes now, parked "
                         "(state BRAKE_TEST)\n", since);
  const stewart::runtime::BrakeTestReport r = run_brake_test(drives_, clock_, cfg_, stop_, io_, this);
  const std::string text = r.text();
  std::fputs(text.c_str(), stderr);
  if (r.interrupted) {
    // Stopped by a command or a signal (never after a slip: that ends the
    // test first, as its verdict): the record as it was.
    std::fprintf(stderr, "stewartd: the brake test was stopped before its verdict: it is still due (it runs again once "
                         "the platform has rested, parked); engage is refused until it passes\n");
    return;
  }
  if (!r.started) {
    gave_up_ = true;
    gave_up_at_parks_ = rt.parks();
    rt.brake_test_not_started();
    std::fprintf(stderr, "stewartd: the brake test could not start; engage is refused until a test passes (stewartd "
                         "--brake-test, or at the next park)\n");
    return;
  }
  const std::lock_guard<std::mutex> lock(record_mutex_);
  const std::time_t now = std::time(nullptr);
  char when[40];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  if (const std::string e = stewart::runtime::write_brake_test_file(cfg_.safety.brake_test_record, r.record(when)); !e.empty()) {
    rt.park_count_lost();  // a restart would not know this test: engage refused from now on
    std::fprintf(stderr, "stewartd: ERROR: the brake test's result could not be recorded (%s): engage is refused until "
                         "stewartd --brake-test passes\n", e.c_str());
    return;
  }
  rt.brake_test_done(r.pass);
  std::fprintf(stderr, "stewartd: the brake test %s; the result is in %s%s\n", r.pass ? "passed" : "FAILED",
               cfg_.safety.brake_test_record.c_str(), r.pass ? "" : ": engage is refused until a test passes");
}

}  // namespace stewartd
