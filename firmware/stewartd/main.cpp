// stewartd: the motion-base firmware. Loads and validates one configuration
// file completely, builds the backend (simulated plant by default), sets up
// real time, then runs the fixed-rate loop. Nothing moves unless asked: with
// --trajectory it is a scripted run (park -> engage -> the trajectory ->
// park, then exit); with [host] enabled the host's commands engage and park;
// with neither (a service start without a host) the drives are booted and
// the platform stays parked until SIGTERM. SIGINT/SIGTERM park first and
// exit 0.
//
// Exit codes: 0 clean run; 1 a fault was latched during the run, or the
// real-time setup the config requires could not be had; 2 bad configuration
// or usage (nothing was enabled, nothing moved).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <csignal>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "stewart/common/programs.hpp"

#if STEWART_WITH_CAN
#include "stewart/daemon/can_backend.hpp"
#include "stewart/gpio/gpio_lines.hpp"
#include "stewart/hal/routed_digital_io.hpp"
#include "homing.hpp"
#include "zero_calibration.hpp"
#endif
#include "brake_test_window.hpp"
#include "drive_record.hpp"
#include "host_link.hpp"
#include "injection.hpp"

#include "stewart/model/dynamics.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/runtime/brake_test.hpp"
#include "stewart/runtime/config_loader.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/latency.hpp"
#include "stewart/runtime/log_ring.hpp"
#include "stewart/runtime/log_writer.hpp"
#include "stewart/runtime/loop.hpp"
#include "stewart/runtime/monotonic.hpp"
#include "stewart/runtime/process_watchdog.hpp"
#include "stewart/runtime/realtime.hpp"
#include "stewart/runtime/runtime.hpp"
#include "stewart/runtime/stallable_clock.hpp"
#include "stewart/runtime/status_line.hpp"
#include "stewart/sim/sim_actuators.hpp"
#include "stewart/sim/sim_digital_io.hpp"
#include "stewart/trajectory/csv.hpp"
#include "stewart/trajectory/paper.hpp"
#include "stewart/trajectory/sinusoid.hpp"

using namespace stewart;
using namespace stewart::runtime;

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

// Everything the loop hands to non-real-time threads, once per cycle:
// the log record into the ring, the status snapshot, the watchdog kicks, and
// a latched fault for the reporter thread to print.
using runtime::StallableClock;

class Observer final : public CycleObserver {
 public:
  Observer(LogRing* ring, std::uint32_t every, LoopStatus& status, SystemdNotifier& notifier, WatchdogDevice& wd)
      : ring_(ring), every_(every == 0 ? 1 : every), status_(status), notifier_(notifier), wd_(wd) {}

  double stop_at = 0.0;  // --duration: ask to park and leave at this loop time
  stewartd::Injector* injector = nullptr;  // --inject
  sim::SimActuators* drives = nullptr;  // sim backend only (fault knobs)
  stewartd::HostLink* host = nullptr;
  StallableClock* clock = nullptr;
  Runtime* runtime = nullptr;

  void on_cycle(const Runtime& rt, const LogRecord& rec) noexcept override {
    if (stop_at > 0.0 && rec.t >= stop_at) g_stop.store(true);
    if (injector != nullptr) injector->on_cycle(rec.t, drives, clock, *runtime);
    if (host != nullptr) host->on_cycle(rt, rec);
    if (ring_ != nullptr && (n_++ % every_ == 0 || rt.counters().faults != faults_seen_)) ring_->try_push(rec);
    double m = 0.0;
    for (double d : rec.dq) m = std::max(m, std::abs(d));
    StatusSnapshot s;
    s.state = rec.state;
    s.t = rec.t;
    s.max_abs_dq = (rec.state == State::kEngaged) ? m : 0.0;
    s.overruns = rec.overruns;
    s.cycle_us = rec.cycle_us;
    s.fault = static_cast<Fault>(rec.fault);
    s.refusals = rec.refusals;
    s.refusal = static_cast<CommandRefusal>(rec.refusal);
    s.refused_command = static_cast<OperatorCommand>(rec.refused_command);
    s.safety_open = rec.safety_open;
    status_.publish(s);
    // A fault latched in this cycle, or by the loop watchdog after the last one.
    if (rt.counters().faults != faults_seen_) {
      faults_seen_ = rt.counters().faults;
      const FaultRecord& f = rt.fault();
      fault_kind_.store(static_cast<std::uint8_t>(f.fault), std::memory_order_relaxed);
      fault_leg_.store(f.leg, std::memory_order_relaxed);
      fault_code_.store(f.code, std::memory_order_relaxed);
      fault_stamp_.store(f.stamp_ns, std::memory_order_relaxed);
      fault_seq_.fetch_add(1, std::memory_order_release);
    }
    const std::int64_t now = monotonic_ns();
    notifier_.kick(now);
    if (wd_.is_open()) wd_.kick_if_due(now);
  }
  // Reporter side (non-real-time): the fault latched since `seen`, if any.
  bool take_fault(std::uint64_t& seen, FaultRecord& out) const noexcept {
    const std::uint64_t s = fault_seq_.load(std::memory_order_acquire);
    if (s == seen) return false;
    seen = s;
    out.fault = static_cast<Fault>(fault_kind_.load(std::memory_order_relaxed));
    out.leg = fault_leg_.load(std::memory_order_relaxed);
    out.code = fault_code_.load(std::memory_order_relaxed);
    out.stamp_ns = fault_stamp_.load(std::memory_order_relaxed);
    return true;
  }

 private:
  LogRing* ring_;
  std::uint32_t every_;
  std::uint64_t n_ = 0;
  LoopStatus& status_;
  SystemdNotifier& notifier_;
  WatchdogDevice& wd_;
  // The latched fault, for the reporter thread (atomics: it reads them while
  // the loop may latch the next one).
  std::atomic<std::uint8_t> fault_kind_{0};
  std::atomic<std::int8_t> fault_leg_{-1};
  std::atomic<std::uint32_t> fault_code_{0};
  std::atomic<std::int64_t> fault_stamp_{0};
  std::uint64_t faults_seen_ = 0;
  std::atomic<std::uint64_t> fault_seq_{0};
};

// The [safety] inputs' names, for messages (set once at start).
std::vector<std::string> g_input_names;
const char* input_name(std::uint32_t i) { return i < g_input_names.size() ? g_input_names[i].c_str() : "?"; }

void print_fault(const FaultRecord& f) {
  std::fprintf(stderr, "\nstewartd: FAULT %s", to_string(f.fault));
  if (f.leg >= 0) std::fprintf(stderr, " on leg %d", f.leg + 1);
  if (f.fault == Fault::kEmergencyStop)
    std::fprintf(stderr, " (input \"%s\" open: the drives are disabled, the brakes hold; close the chain, then reset)", input_name(f.code));
  else if (f.fault == Fault::kLimitSwitch)
    std::fprintf(stderr, " (input \"%s\": the %s end's overtravel switch)", input_name(f.code >> 8), (f.code & 1u) != 0 ? "upper" : "lower");
  else if (f.fault == Fault::kPowerLost && f.code >= 0x100)
    std::fprintf(stderr, " (leg %u's drive reports DC-link undervoltage: parking at once)", f.code - 0x100 + 1);
  else if (f.fault == Fault::kPowerLost)
    std::fprintf(stderr, " (input \"%s\" open: mains lost, parking at once)", input_name(f.code));
  else if (f.fault == Fault::kLoopOverrun || f.fault == Fault::kFeedbackStale)
    std::fprintf(stderr, " (%u us late)", f.code);
  else if (f.fault == Fault::kFeedbackJump)
    std::fprintf(stderr, " (a %u um step)", f.code);
  else if (f.fault == Fault::kFollowingError)
    std::fprintf(stderr, " (|dq| %.3f mm)", f.code * 1e-3);
  else if (f.fault == Fault::kDriveDisabled) {
    const auto state = static_cast<hal::DriveState>(f.code & 0xFFu);
    const unsigned status = (f.code >> 8) & 0xFFFFu;
    std::fprintf(stderr, " (%s: state %s", (f.code & kEnableTimedOut) != 0 ? "not operation enabled within enable_timeout" : "left operation enabled",
                 hal::to_string(state));
    if (status != 0) std::fprintf(stderr, ", statusword 0x%04X", status);
    std::fputc(')', stderr);
  } else if (f.fault == Fault::kOscillation)  // the swings' mean amplitude, their frequency (monitors.hpp)
    std::fprintf(stderr, " (force swinging +-%u N at %u Hz)", f.code & 0xFFFFu, f.code >> 16);
  else if (f.code != 0)
    std::fprintf(stderr, " (code 0x%04x)", f.code);
  std::fprintf(stderr, " at t=%.3f s\n", static_cast<double>(f.stamp_ns) * 1e-9);
}

// stewartd --home (homing.hpp): the drives are booted in homing mode (6),
// enabled (they hold their legs), and homed together; the monitor stops them
// all (quick stop) when one goes wrong, a signal comes or time runs out.
// Homed or not, they are disabled at the end (their brakes hold).
int home_main(const daemon::DaemonConfig& cfg, const std::string& speed) {
#if STEWART_WITH_CAN
  if (cfg.backend != "can") {
    std::fprintf(stderr, "stewartd: --home homes CAN drives (CiA 402 mode 6); %s has [backend] type = \"%s\"\n", cfg.source.c_str(),
                 cfg.backend.c_str());
    return 2;
  }
  const drives::CanDriveConfig& dr = cfg.can.drive;
  if (dr.homing_method == 0) {
    std::fprintf(stderr,
                 "stewartd: --home: [can.drive] homing_method is 0 in %s: these drives need no homing (absolute encoders: "
                 "see --calibrate-zero); set homing_method and home_length to home them; nothing was enabled\n",
                 cfg.source.c_str());
    return 2;
  }
  const canopen::DriveScaling& sc = dr.scaling;
  double force = dr.homing_force;
  if (!(force > 0.0)) {
    const Dynamics model(cfg.platform.geometry, cfg.platform.mass);
    force = 1.5 * model.static_forces(cfg.platform.park).cwiseAbs().maxCoeff();
  }
  drives::HomingOptions h;
  h.run = true;
  h.method = static_cast<std::int8_t>(dr.homing_method);
  h.speed = static_cast<std::uint32_t>(std::max(1, sc.mps_to_count_rate(dr.homing_speed)));
  h.acceleration = static_cast<std::uint32_t>(std::max(1, sc.mps_to_count_rate(dr.homing_acceleration)));
  h.torque_permille = static_cast<std::uint16_t>(std::clamp<int>(sc.force_to_permille(force), 1, sc.max_torque_permille));
  stewartd::HomingInput in;
  for (int i = 0; i < hal::kLegs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    in.home_length[k] = dr.home_length[k];
    h.home_offset[k] = dr.for_leg(i).metres_to_counts(dr.home_length[k]);
  }
  in.spread = dr.homing_spread;
  in.travel = cfg.platform.limits.hard_max - cfg.platform.limits.hard_min;
  in.timeout = dr.homing_timeout > 0.0 ? dr.homing_timeout : in.travel / dr.homing_speed + 5.0;
  in.home_tolerance = std::max(1e-3, 2.0 * dr.homing_speed / cfg.loop.rate_hz);
  std::fprintf(stderr,
               "stewartd: --home: method %d (0x6098), all legs together at %.1f mm/s, at most %.0f N per leg (0x6072 = %u), the legs "
               "still homing at most %.1f mm apart, within %.1f s\n",
               dr.homing_method, dr.homing_speed * 1e3, h.torque_permille * sc.newtons_per_permille(), h.torque_permille,
               in.spread * 1e3, in.timeout);
  stewartd::CanBackendResult made = stewartd::make_can_backend(cfg, speed, &h);
  if (!made.backend) {
    std::fprintf(stderr, "%s\n", made.error.c_str());
    return made.exit_code != 0 ? made.exit_code : 1;
  }
  hal::Actuators& act = made.backend->actuators();
  hal::Clock& clock = made.backend->clock();
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  const auto period = static_cast<std::int64_t>(std::llround(1e9 / cfg.loop.rate_hz));
  hal::Feedback fb;
  auto idle = [&](double seconds) {
    for (int k = 0; k < static_cast<int>(seconds * cfg.loop.rate_hz); ++k) {
      act.read(fb);
      clock.sleep_until(clock.now_ns() + period);
    }
  };
  auto give_up = [&](const std::string& why) {
    act.quick_stop();  // every drive holds its leg where it is
    made.backend->start_homing(false);
    idle(0.2);
    act.disable();
    idle(0.05);
    std::fprintf(stderr, "stewartd: --home: %s; every drive was stopped (quick stop) and disabled; not homed\n", why.c_str());
    return 1;
  };
  // Enable: the drives hold their legs (homing mode holds until bit 4).
  if (const hal::RequestResult r = act.request_enable(); !r.ok()) return give_up("enable refused: " + hal::describe(r));
  const std::int64_t t0 = clock.now_ns();
  for (;;) {
    act.read(fb);
    bool all = true;
    for (const auto& l : fb.leg) all = all && l.state == hal::DriveState::kEnabled;
    if (all) break;
    if (g_stop.load()) return give_up("stopped by a signal while enabling");
    if (static_cast<double>(clock.now_ns() - t0) * 1e-9 > cfg.watchdog.enable_timeout)
      return give_up("not every drive reached operation enabled within enable_timeout");
    clock.sleep_until(clock.now_ns() + period);
  }
  idle(0.1);  // the drives' hold takes the load from the brakes
  stewartd::HomingMonitor monitor(in);
  made.backend->start_homing(true);
  const std::int64_t th = clock.now_ns();
  for (;;) {
    act.read(fb);
    const double t = static_cast<double>(clock.now_ns() - th) * 1e-9;
    const stewartd::HomingVerdict v = monitor.update(fb, t);
    if (v == stewartd::HomingVerdict::kFailed) return give_up(monitor.why());
    if (g_stop.load()) return give_up("stopped by a signal");
    if (v == stewartd::HomingVerdict::kHomed) break;
    clock.sleep_until(clock.now_ns() + period);
  }
  made.backend->start_homing(false);
  for (int i = 0; i < hal::kLegs; ++i)
    std::printf("leg %d: homed at %.4f m after %+.1f mm (%.2f s)\n", i + 1, monitor.position(i), monitor.travel(i) * 1e3,
                monitor.homed_at(i));
  act.disable();
  idle(0.05);
  std::fprintf(stderr,
               "stewartd: --home: homed; the drives keep their position until they lose power or reset their application "
               "(NMT reset node); they were disabled, on their brakes, where homing ended\n");
  return 0;
#else
  (void)cfg, (void)speed;
  std::fprintf(stderr, "stewartd: --home: this build has no CAN backend\n");
  return 2;
#endif
}

// stewartd --calibrate-zero (zero_calibration.hpp): the drives are booted,
// never enabled; 0.5 s of idle cycles (RPDO1 disabled, SYNC) give every
// leg's position; the offsets, or why not, are printed.
int calibrate_zero_main(const daemon::DaemonConfig& cfg, const std::string& reference, const std::vector<double>& fixture,
                        double tolerance_mm, const std::string& speed) {
#if STEWART_WITH_CAN
  if (cfg.backend != "can") {
    std::fprintf(stderr, "stewartd: --calibrate-zero calibrates CAN drives' absolute encoders; %s has [backend] type = \"%s\"\n",
                 cfg.source.c_str(), cfg.backend.c_str());
    return 2;
  }
  stewartd::ZeroCalibrationInput in;
  char text[160];
  if (reference == "fixture") {
    if (fixture.size() != 6) {
      std::fprintf(stderr, "stewartd: --zero-reference fixture needs --fixture-pose X,Y,Z,alpha,beta,gamma\n");
      return 2;
    }
    Vec6 pose;
    for (int i = 0; i < 6; ++i) pose(i) = fixture[static_cast<std::size_t>(i)];
    std::string why;
    const auto l = stewartd::fixture_lengths(cfg.platform, pose, why);
    if (!l) {
      std::fprintf(stderr, "stewartd: --fixture-pose: %s; nothing was enabled\n", why.c_str());
      return 2;
    }
    in.reference = *l;
    std::snprintf(text, sizeof text, "the platform on a fixture at [%g, %g, %g, %g, %g, %g]", pose(0), pose(1), pose(2), pose(3), pose(4), pose(5));
  } else {
    // The platform must be able to rest so: some pose has every leg at hard_min.
    const FkResult fk = forward_kinematics(cfg.platform.geometry, LegVec::Constant(cfg.platform.limits.hard_min), cfg.platform.park);
    if (!fk.ok()) {
      std::fprintf(stderr,
                   "stewartd: --zero-reference end-stops: this platform cannot rest with every leg on its lower end stop (no pose "
                   "has every leg at legs.hard_min = %g m); put it on a fixture and give --zero-reference fixture --fixture-pose; "
                   "nothing was enabled\n",
                   cfg.platform.limits.hard_min);
      return 2;
    }
    in.reference.fill(cfg.platform.limits.hard_min);
    std::snprintf(text, sizeof text, "every leg on its lower end stop (legs.hard_min = %g m)", cfg.platform.limits.hard_min);
  }
  in.reference_text = text;
  in.configured = cfg.can.drive.zero_offset;
  in.configured_given = cfg.can.drive.zero_offset_given;
  in.tolerance = tolerance_mm * 1e-3;
  stewartd::CanBackendResult made = stewartd::make_can_backend(cfg, speed);
  if (!made.backend) {
    std::fprintf(stderr, "%s\n", made.error.c_str());
    return made.exit_code != 0 ? made.exit_code : 1;
  }
  hal::Actuators& act = made.backend->actuators();
  hal::Clock& clock = made.backend->clock();
  const auto period = static_cast<std::int64_t>(1e9 / cfg.loop.rate_hz);
  const int n = std::max(10, static_cast<int>(0.5 * cfg.loop.rate_hz));
  std::vector<hal::Feedback> window;
  window.reserve(static_cast<std::size_t>(n));
  hal::Feedback fb;
  for (int k = 0; k < n + 5; ++k) {  // the first few cycles let every drive's first answer arrive
    act.read(fb);
    if (k >= 5) window.push_back(fb);
    clock.sleep_until(clock.now_ns() + period);
  }
  const stewartd::ZeroCalibrationResult r = stewartd::calibrate_zero(window, in);
  std::fputs(r.toml.c_str(), stdout);
  for (const std::string& why : r.refusals) std::fprintf(stderr, "stewartd: --calibrate-zero: %s\n", why.c_str());
  if (!r.ok) {
    std::fprintf(stderr, "stewartd: --calibrate-zero refused (%zu reason%s): do not use these offsets; nothing was enabled\n",
                 r.refusals.size(), r.refusals.size() == 1 ? "" : "s");
    return 1;
  }
  std::fprintf(stderr, "stewartd: --calibrate-zero: paste the lines above into [can.drive] of %s (nothing was enabled)\n",
               cfg.source.c_str());
  return 0;
#else
  (void)cfg, (void)reference, (void)fixture, (void)tolerance_mm, (void)speed;
  std::fprintf(stderr, "stewartd: --calibrate-zero: this build has no CAN backend\n");
  return 2;
#endif
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stewartd: Stewart-platform motion-base firmware (fully adaptive synchronised control, Zhao, Li & Gao 2008).\n"
               "Nothing moves unless asked: --trajectory runs a scripted park -> engage -> trajectory -> park on the configured\n"
               "backend (default: the simulated plant); with [host] enabled the host engages and parks; with neither the\n"
               "platform stays parked until SIGTERM.\n"
               "Exit codes: 0 clean run (also after SIGINT/SIGTERM, which park first), 1 a fault was latched\n"
               "or required real-time setup failed, 2 bad configuration or usage (nothing was enabled)."};
  std::string config_path = stewart::default_config_file();
  std::string check_path;
  std::string trajectory;  // none: no scripted run
  double duration = 0.0;
  std::string speed;  // default: max for a scripted run, 1 otherwise
  std::string log_path;
  std::string drive_record_path;
  std::string controller;
  bool measure = false;
  double rate = 1000.0;
  std::uint64_t cycles = 10000;
  int priority = 0;
  bool no_status = false;
  bool calibrate = false;
  bool home = false;
  bool brake_test = false;
  std::string zero_reference = "end-stops";
  std::vector<double> fixture_pose;
  double zero_tolerance_mm = 5.0;
  std::vector<std::string> inject;
  app.add_option("--config", config_path, std::string("Configuration file (TOML; see firmware/config/stewartd.toml)") + stewart::default_config_help());
  CLI::Option* check_opt =
      app.add_option("--check-config", check_path,
                     "Validate FILE (without FILE: the --config file, or the default), print the resolved configuration (exit 0) or "
                     "every error (exit 2)")
          ->expected(0, 1);
  app.add_option("--trajectory", trajectory,
                 "Run a scripted run on this reference and exit when it has parked: paper (Section 4 of the paper), demo (the "
                 "MATLAB demo's sinusoid, scaled 0.8), or a CSV file t,X,Y,Z,alpha,beta,gamma. Without it nothing engages unless "
                 "a host (enabled [host]) asks. Not with [host] enabled");
  app.add_option("--duration", duration, "Stop (park, exit) after this many seconds of loop time; 0 = when the trajectory is done")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--speed", speed,
                 "Pace: max (lockstep, as fast as possible: the sim backend, or the can backend on udp:/vcan buses) or 1 "
                 "(wall-clock time). Default: max for a scripted run (--trajectory), 1 otherwise")
      ->check(CLI::IsMember({"max", "1"}));
  app.add_option("--log", log_path, "CSV log file (overrides [log] path)");
  app.add_option("--drive-record", drive_record_path,
                 "Sim backend: CSV of what each simulated drive received per cycle (t,leg,request,state,force,written), for "
                 "checking the HAL's output contract (the CAN backend's: stewart-drive-sim --record-inputs)");
  app.add_option("--controller", controller, "Control law (overrides [controller] name): proposed, proposed-paper, sun, pid, as");
  app.add_option("--inject", inject,
                 "Inject a fault at a loop time (tests, the fault matrix); repeatable. Sim backend: KIND@SECONDS[:LEG[:ARG]] with KIND "
                 "drive-fault[:CODE], disable (the drive leaves operation enabled), freeze[:SECONDS] (stale feedback; for good or "
                 "SECONDS), delay[:CYCLES] (late feedback), nan, glitch[:METRES] (one position jump, default 0.02), drift[:M_PER_S] (the position "
                 "runs off, default 0.2 m/s), seize (the leg is held on its brake, its drive still enabled), gain[:FACTOR] (the drive applies FACTOR x the commanded "
                 "force, default 8; LEG 1..6 or all, default all), brake-slip[:FACTOR] (the brake holds FACTOR x its capacity), "
                 "undervoltage (the drive reports its DC link low; LEG 1..6 or all), input-open/input-close/input-silent@SECONDS:INPUT "
                 "(a [safety] input); both backends: "
                 "stall[:SECONDS] (the loop hangs, default 0.05), overruns[:COUNT] (COUNT late cycles in a row, default 5), stop "
                 "(operator stop), sigterm");
  app.add_flag("--no-status", no_status, "No status line on stderr (it is shown only when stderr is a terminal anyway)");
  app.add_flag("--measure-latency", measure, "Run the bare loop and print `latency_us min=... avg=... p99=... max=...` (compare with cyclictest)");
  app.add_option("--rate", rate, "--measure-latency: loop rate [Hz]")->capture_default_str()->check(CLI::Range(1.0, 100000.0));
  app.add_option("--cycles", cycles, "--measure-latency: number of cycles")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--priority", priority, "--measure-latency: SCHED_FIFO priority (0 = leave the scheduler alone)")
      ->capture_default_str()
      ->check(CLI::Range(0, 99));
  app.add_flag("--calibrate-zero", calibrate,
               "CAN backend: boot the drives (never enable them), read every leg's position for 0.5 s with the platform at "
               "rest on its reference, print [can.drive] zero_offset to paste (exit 0), or why not (exit 1)");
  app.add_flag("--brake-test", brake_test,
               "Test the holding brakes, parked: every brake held closed with the drives enabled, each leg in turn pushes and "
               "pulls with [safety] brake_test_factor x its static load against its brake; a leg that moves more than "
               "brake_test_max_travel fails. Prints a line per leg, writes [safety] brake_test_record; exit 0 passed, 1 failed "
               "(docs/safety.md)")
      ->excludes("--calibrate-zero");
  app.add_flag("--home", home,
               "CAN backend: home the drives (CiA 402 mode 6, [can.drive] homing_method and home_length): all legs together at "
               "homing_speed and at most homing_force, stopped all together when one goes wrong; exit 0 homed, 1 not")
      ->excludes("--calibrate-zero");
  app.add_option("--zero-reference", zero_reference,
                 "--calibrate-zero: end-stops (every leg on its lower end stop, legs.hard_min) or fixture (--fixture-pose)")
      ->capture_default_str()
      ->check(CLI::IsMember({"end-stops", "fixture"}));
  app.add_option("--fixture-pose", fixture_pose, "--calibrate-zero --zero-reference fixture: the pose a fixture holds, X,Y,Z [m],alpha,beta,gamma [rad]")
      ->delimiter(',')
      ->expected(6);
  app.add_option("--zero-tolerance", zero_tolerance_mm,
                 "--calibrate-zero: largest change [mm] from a configured zero_offset accepted")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (check_opt->count() > 0) return daemon::check_config_main(check_path.empty() ? config_path : check_path, stdout, stderr);

  if (measure) {
    const LatencyStats st = measure_latency(rate, cycles, priority);
    if (!st.ok) {
      std::fprintf(stderr, "stewartd: --measure-latency: %s\n", st.error.c_str());
      return 1;
    }
    std::printf("%s\n", format_latency(st).c_str());
    return 0;
  }

  // 1. Configuration, completely, before anything else.
  if (!controller.empty()) {
    const auto& names = control::controller_names();
    if (std::find(names.begin(), names.end(), controller) == names.end()) {
      std::string accepted;
      for (const auto& n : names) accepted += (accepted.empty() ? "" : ", ") + n;
      std::fprintf(stderr, "stewartd: --controller %s: accepted: %s; nothing was enabled\n", controller.c_str(), accepted.c_str());
      return 2;
    }
  }
  LoadResult<daemon::DaemonConfig> loaded = daemon::load_daemon_config(config_path, LoadOptions{.controller_name = controller});
  if (!loaded.ok()) {
    for (const std::string& e : loaded.errors) std::fprintf(stderr, "%s\n", e.c_str());
    std::fprintf(stderr, "stewartd: %zu error(s) in %s; nothing was enabled\n", loaded.errors.size(), config_path.c_str());
    return 2;
  }
  daemon::DaemonConfig cfg = *loaded.value;
  if (!log_path.empty()) cfg.log.path = log_path;
  for (const SafetyInput& in : cfg.safety.inputs) g_input_names.push_back(in.name);
  if (calibrate) return calibrate_zero_main(cfg, zero_reference, fixture_pose, zero_tolerance_mm, speed.empty() ? "1" : speed);
  if (home) return home_main(cfg, speed.empty() ? "1" : speed);

  // 2. The reference: a scripted run only when a trajectory is given.
  std::unique_ptr<trajectory::Trajectory> traj;
  if (trajectory == "paper") {
    traj = std::make_unique<trajectory::PaperTrajectory>();
  } else if (trajectory == "demo") {
    trajectory::SinusoidOptions so;
    so.amplitude_scale = 0.8;  // the demo's full amplitude leaves the soft leg limits (4.68 m > 4.60 m)
    traj = std::make_unique<trajectory::DemoSinusoid>(so);
  } else if (!trajectory.empty()) {
    // Refused unless every pose is inside the soft leg limits and the pose box.
    trajectory::CsvLoadOptions opt;
    opt.box = trajectory::PoseBox{cfg.limits.pose_min, cfg.limits.pose_max, "the [limits] pose box"};
    trajectory::CsvLoadResult csv = trajectory::load_csv_trajectory(trajectory, cfg.platform, opt);
    if (!csv.ok()) {
      std::fprintf(stderr, "%sstewartd: trajectory %s refused; nothing was enabled\n", csv.error_text().c_str(), trajectory.c_str());
      return 2;
    }
    traj = std::make_unique<trajectory::SplineTrajectory>(std::move(*csv.trajectory));
  }
  if (traj && cfg.host.enable) {
    std::fprintf(stderr,
                 "stewartd: --trajectory %s: %s enables [host], whose setpoints are the reference; give either a trajectory (a "
                 "scripted run) or a host, not both; nothing was enabled\n",
                 trajectory.c_str(), config_path.c_str());
    return 2;
  }
  std::unique_ptr<TrajectorySource> source;
  if (traj) source = std::make_unique<TrajectorySource>(*traj);
  if (speed.empty()) speed = traj ? "max" : "1";  // a host or a parked service runs on the wall clock

  std::vector<stewartd::Injection> injections;
  for (const std::string& text : inject) {
    stewartd::Injection inj{};
    std::string why;
    if (!stewartd::parse_injection(text, inj, why)) {
      std::fprintf(stderr, "stewartd: --inject %s: %s\n", text.c_str(), why.c_str());
      return 2;
    }
    const bool input_kind = inj.kind == stewartd::Injection::Kind::kInputOpen || inj.kind == stewartd::Injection::Kind::kInputClose ||
                            inj.kind == stewartd::Injection::Kind::kInputSilent;
    if (input_kind && static_cast<std::size_t>(inj.arg) > cfg.safety.inputs.size()) {
      std::fprintf(stderr, "stewartd: --inject %s: %s has %zu [safety] input(s); stewartd --check-config numbers them; nothing was enabled\n",
                   text.c_str(), config_path.c_str(), cfg.safety.inputs.size());
      return 2;
    }
    if (cfg.backend != "sim" && input_kind) {
      std::fprintf(stderr,
                   "stewartd: --inject %s: the safety lines of backend \"can\" are the drives', the I/O modules' and the GPIO lines' own: use "
                   "stewart-drive-sim's input faults\n",
                   text.c_str());
      return 2;
    }
    if (cfg.backend != "sim" && stewartd::is_leg_kind(inj.kind)) {
      std::fprintf(stderr,
                   "stewartd: --inject %s: drive faults are injected in the drives; with backend \"can\" use stewart-drive-sim's fault "
                   "options (accepted here: stall, overruns, stop, sigterm)\n",
                   text.c_str());
      return 2;
    }
    injections.push_back(inj);
  }
  stewartd::Injector injector(std::move(injections), 1.0 / cfg.loop.rate_hz);

  // 3. The host link, when [host] is enabled: then the host's setpoints are
  // the reference and its commands engage and park (no scripted run).
  stewartd::HostLinkResult host = stewartd::make_host_link(cfg);
  if (!host.error.empty()) {
    std::fprintf(stderr, "%s\n", host.error.c_str());
    return host.exit_code != 0 ? host.exit_code : 2;
  }
  ReferenceSource* reference = host.link ? &host.link->source() : static_cast<ReferenceSource*>(source.get());
  if (!host.link && !source && !brake_test)
    std::fprintf(stderr,
                 "stewartd: no --trajectory and [host] is not enabled: the drives are booted and the platform stays parked "
                 "until SIGTERM (nothing can engage it); --trajectory paper|demo|FILE runs a scripted run\n");

  // 4. The backend.
  std::unique_ptr<sim::Plant> plant;
  std::unique_ptr<sim::SimActuators> sim_drives;
  std::unique_ptr<sim::SimClock> sim_clock;
#if STEWART_WITH_CAN
  std::unique_ptr<stewartd::CanBackend> can;
#endif
  hal::Actuators* drives = nullptr;
  hal::Clock* base_clock = nullptr;
  const std::vector<hal::DigitalSource> safety_in = cfg.safety.input_sources(), safety_out = cfg.safety.output_sources();
#if STEWART_WITH_CAN
  // On CAN the safety lines come from two backends: the GPIO lines from the
  // controller's own (drivers/gpio), every other line from the master (a
  // drive's 0x60FD in TPDO3, CiA 401 modules), each given only its own.
  std::unique_ptr<gpio::GpioLines> gpio_io;
  std::unique_ptr<hal::RoutedDigitalIo> routed_io;
  if (cfg.backend == "can") {
    gpio_io = std::make_unique<gpio::GpioLines>();
    routed_io = std::make_unique<hal::RoutedDigitalIo>(*gpio_io);
    routed_io->plan(safety_in, safety_out);
    // The GPIO lines first: a line that cannot be had stops the start before
    // a drive is booted. An output starts at its role's off level.
    if (!routed_io->gpio_inputs().empty() || !routed_io->gpio_outputs().empty()) {
      std::vector<bool> off;
      for (const std::size_t i : routed_io->gpio_output_indices()) off.push_back(!cfg.safety.outputs[i].on_high);
      gpio_io->set_initial_levels(std::move(off));
      if (hal::Result r = gpio_io->configure(routed_io->gpio_inputs(), routed_io->gpio_outputs()); !r.ok) {
        const gpio::GpioLines::Refusal& f = gpio_io->refusal();
        const auto k = static_cast<std::size_t>(f.index);
        const std::size_t i = f.output ? routed_io->gpio_output_indices()[k] : routed_io->gpio_input_indices()[k];
        const std::string& name = f.output ? cfg.safety.outputs[i].name : cfg.safety.inputs[i].name;
        const hal::DigitalSource& src = f.output ? safety_out[i] : safety_in[i];
        std::fprintf(stderr, "stewartd: [safety] in %s: %s %zu \"%s\" (%s): %s; nothing was enabled\n", config_path.c_str(),
                     f.output ? "output" : "input", i + 1, name.c_str(), hal::describe(src, f.output).c_str(), f.why.c_str());
        return 2;
      }
      std::fprintf(stderr, "stewartd: gpio: %d input%s and %d output%s of [safety] on GPIO lines (consumer \"%s\")\n",
                   gpio_io->inputs(), gpio_io->inputs() == 1 ? "" : "s", gpio_io->outputs(), gpio_io->outputs() == 1 ? "" : "s",
                   gpio::GpioLines::kConsumer);
    }
    stewartd::CanBackendResult made = stewartd::make_can_backend(
        cfg, speed, nullptr, stewartd::CanLines{routed_io->other_inputs(), routed_io->other_outputs()});
    if (!made.backend) {
      // The master numbers its own lines; the operator knows the runtime's numbers.
      std::fprintf(stderr, "%s\n", routed_io->in_runtime_order(false, made.error).c_str());
      return made.exit_code != 0 ? made.exit_code : 1;
    }
    can = std::move(made.backend);
    drives = &can->actuators();
    base_clock = &can->clock();
    gpio_io->set_clock(base_clock);  // GPIO readings stamped on the loop's clock, as the master's
    routed_io->set_other(can->digital_io());
  }
#endif
  if (cfg.backend == "sim") {
    plant = std::make_unique<sim::Plant>(cfg.platform, cfg.sim);
    plant->reset_at_rest(cfg.platform.park);
    sim_drives = std::make_unique<sim::SimActuators>(*plant, 1.0 / cfg.loop.rate_hz);
    sim_clock = std::make_unique<sim::SimClock>(*plant, speed == "1" ? 1.0 : 0.0);
    drives = sim_drives.get();
    base_clock = sim_clock.get();
  }
  // The safety lines ([safety]): the backend's (the sim backend simulates
  // every line, healthy at start; on CAN the drives' 0x60FD and the I/O
  // modules, and the GPIO lines), configured before anything runs.
  std::unique_ptr<sim::SimDigitalIo> sim_io;
  hal::DigitalIo* io = nullptr;
  if (cfg.safety.any()) {
    if (cfg.backend == "sim") {
      sim_io = std::make_unique<sim::SimDigitalIo>(*plant);
      io = sim_io.get();
    }
#if STEWART_WITH_CAN
    if (can) io = routed_io.get();  // the master's lines configured and booted by make_can_backend(), the GPIO ones above
#endif
    if (io == nullptr) {
      std::fprintf(stderr, "stewartd: [safety] in %s: backend \"%s\" serves no safety lines in this build; nothing was enabled\n",
                   config_path.c_str(), cfg.backend.c_str());
      return 2;
    }
    if (sim_io) {
      if (hal::Result r = sim_io->configure(safety_in, safety_out); !r.ok) {
        std::fprintf(stderr, "stewartd: [safety] in %s: %s; nothing was enabled\n", config_path.c_str(), r.message.c_str());
        return 2;
      }
    }
    if (sim_io) {
      std::vector<bool> healthy;
      for (std::size_t i = 0; i < cfg.safety.inputs.size(); ++i) {
        healthy.push_back(cfg.safety.inputs[i].healthy_high);
        sim_io->set_input(static_cast<int>(i), cfg.safety.inputs[i].healthy_high);
      }
      injector.set_io(sim_io.get(), std::move(healthy));
      injector.apply_initial();
    }
  }
  if (brake_test) {
    // Parked on the brakes: the test's own loop at the loop rate (no runtime).
    if (sim_drives) injector.apply_initial(*sim_drives);
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    std::fprintf(stderr, "stewartd: --brake-test: %.2f x each leg's static load, pushed and pulled for %.1f s each; at most %.1f mm\n",
                 cfg.safety.brake_test_factor, cfg.safety.brake_test_time, cfg.safety.brake_test_max_travel * 1e3);
    const BrakeTestReport r = run_brake_test(*drives, *base_clock, cfg, g_stop, io);  // io: the safety lines (or none)
    std::fputs(r.text().c_str(), stdout);
    // A test that could not start leaves the record as it was; one that
    // started and did not pass (a slip, or ended early) is recorded failed.
    if (!r.error.empty() && !r.started) return 1;
    if (!cfg.safety.brake_test_record.empty()) {
      const std::time_t now = std::time(nullptr);
      char when[40];
      std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
      if (const std::string e = write_brake_test_file(cfg.safety.brake_test_record, r.record(when)); !e.empty()) {
        std::fprintf(stderr, "stewartd: --brake-test: cannot write [safety] brake_test_record: %s\n", e.c_str());
        return 1;
      }
      std::fprintf(stderr, "stewartd: --brake-test: the result is in %s%s\n", cfg.safety.brake_test_record.c_str(),
                   r.pass ? "" : "; engage is refused until a test passes");
    }
    return r.pass ? 0 : 1;
  }
  stewartd::DriveRecord drive_record;
  if (!drive_record_path.empty()) {
    if (cfg.backend != "sim") {
      std::fprintf(stderr,
                   "stewartd: --drive-record records the sim backend's drives; with backend \"%s\" use stewart-drive-sim "
                   "--record-inputs (what the drives on the bus received); nothing was enabled\n",
                   cfg.backend.c_str());
      return 2;
    }
    if (const std::string err = drive_record.open(drive_record_path); !err.empty()) {
      std::fprintf(stderr, "stewartd: --drive-record %s; nothing was enabled\n", err.c_str());
      return 2;
    }
    sim_drives->set_observer(&drive_record);
  }
  // Only a test's --inject stall or overruns wraps the backend's clock.
  std::unique_ptr<StallableClock> stallable;
  if (injector.needs_clock()) stallable = std::make_unique<StallableClock>(*base_clock);
  hal::Clock& clock = stallable ? static_cast<hal::Clock&>(*stallable) : *base_clock;

  Runtime rt(cfg, *drives, reference, io);
  if (!rt.error().empty()) {
    std::fprintf(stderr, "%s: controller: %s\n", config_path.c_str(), rt.error().c_str());
    return 2;
  }
  rt.set_scripted(source != nullptr);
  // The identification's record of the last run: this run starts from it.
  std::optional<IdentificationRecord> last_identified;
  if (!cfg.controller.identification_record.empty()) {
    std::string why;
    last_identified = read_identification_record(cfg.controller.identification_record, why);
    if (last_identified) {
      rt.seed_identification(*last_identified);
      std::fprintf(stderr, "stewartd: identification: starting from %s (platform mass %.1f kg)\n",
                   cfg.controller.identification_record.c_str(), last_identified->platform_mass);
    } else {
      std::fprintf(stderr, "stewartd: identification: %s\n", why.c_str());
    }
  }
  if (rt.brake_test_failed_latched())
    std::fprintf(stderr, cfg.safety.brake_test_fail_refuses
                             ? "stewartd: the last holding-brake test failed (%s): engage is refused until stewartd --brake-test "
                               "passes\n"
                             : "stewartd: WARNING: the last holding-brake test failed (%s); [safety] brake_test_fail_refuses = "
                               "false: engage is taken all the same\n",
                 cfg.safety.brake_test_record.c_str());

  // 5. Non-real-time threads first (they must not inherit SCHED_FIFO).
  std::unique_ptr<LogRing> ring;
  std::unique_ptr<LogWriter> writer;
  if (!cfg.log.path.empty()) {
    ring = std::make_unique<LogRing>(cfg.log.ring_capacity);
    writer = std::make_unique<LogWriter>(*ring);
    if (const std::string err = writer->open(cfg.log.path); !err.empty()) {
      std::fprintf(stderr, "stewartd: log: %s; nothing was enabled\n", err.c_str());
      return 2;
    }
  }
  LoopStatus status;
  StatusLine status_line(status, STDERR_FILENO, 1.0, g_input_names);
  if (!no_status) status_line.start();

  WatchdogDevice wd;
  if (!cfg.watchdog.device.empty()) {
    if (hal::Result r = wd.open(cfg.watchdog.device, cfg.watchdog.device_timeout); !r.ok) {
      std::fprintf(stderr, "stewartd: watchdog.device: %s; nothing was enabled\n", r.message.c_str());
      return 2;
    }
  }
  SystemdNotifier notifier(cfg.watchdog.systemd);
  Observer observer(ring.get(), cfg.log.every, status, notifier, wd);
  observer.stop_at = duration;
  observer.injector = injector.empty() ? nullptr : &injector;
  observer.drives = sim_drives.get();
  observer.host = host.link.get();
  observer.clock = stallable.get();
  observer.runtime = &rt;

  if (host.link) host.link->start(rt);
  std::mutex record_mutex;  // [safety] brake_test_record: the parks counted (reporter), a test's result (the loop's window)
  stewartd::BrakeTestWindow brake_window(cfg, *drives, clock, io, &observer, g_stop, record_mutex);
  std::atomic<bool> reporter_stop{false};
  std::thread reporter([&] {
    std::uint64_t seen = 0;
    FaultRecord f;
    // [safety] brake_test_every_parks: each park counted into the record
    // (off the loop's thread), and said when that makes a test due.
    std::uint32_t parks_seen = 0;
    auto count_parks = [&] {
      const std::lock_guard<std::mutex> lock(record_mutex);  // the brake test at a park writes the record too
      const int every = cfg.safety.brake_test_every_parks, now = rt.parks_since_test();
      const std::uint32_t parks = rt.parks();
      if (every <= 0 || now < 0 || parks == parks_seen) return;
      parks_seen = parks;
      if (const std::string e = record_brake_test_parks(cfg.safety.brake_test_record, now); !e.empty()) {
        rt.park_count_lost();  // a restart would forget this park: engage refused from now on
        std::fprintf(stderr,
                     "stewartd: ERROR: [safety] brake_test_every_parks: the park is not counted in the record (%s); engage is "
                     "refused until stewartd --brake-test passes\n",
                     e.c_str());
      } else if (now == every) {
        std::fprintf(stderr, cfg.safety.brake_test_at_park
                                 ? "stewartd: a holding-brake test is due (%d parks since the last): it runs once the platform "
                                   "has rested, parked (brake_test_at_park); engage is refused until it passes\n"
                                 : "stewartd: a holding-brake test is due (%d parks since the last): engage is refused until "
                                   "stewartd --brake-test passes\n",
                     now);
      }
    };
    while (!reporter_stop.load()) {
      if (observer.take_fault(seen, f)) print_fault(f);
      count_parks();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (observer.take_fault(seen, f)) print_fault(f);
    count_parks();
  });

  // 6. Real time, then signals, then run.
  const RealtimeReport rep = apply_realtime(cfg.realtime);
  for (const std::string& w : rep.warnings) std::fprintf(stderr, "stewartd: warning: %s\n", w.c_str());
  if (rep.fatal) {
    std::fprintf(stderr, "stewartd: real-time setup failed and [realtime] required = true: %s\n", rep.error.c_str());
    reporter_stop = true;
    reporter.join();
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  Loop loop(rt, clock, cfg, &observer, cfg.safety.brake_test_at_park ? &brake_window : nullptr);
  notifier.status("running");
  notifier.ready();
  // Runs until the scripted run has parked, or a signal / --duration asked
  // to park and the platform is at rest.
  const LoopStats& st = loop.run(g_stop);

  notifier.stopping();
  status_line.stop();
  if (host.link) host.link->stop();
  reporter_stop = true;
  reporter.join();
  LogSummary log{};
  if (writer) log = writer->stop();
  drive_record.stop();
  if (drive_record.dropped() > 0)
    std::fprintf(stderr, "stewartd: --drive-record %s: %llu cycles dropped (the writer fell behind); the record is incomplete\n",
                 drive_record_path.c_str(), static_cast<unsigned long long>(drive_record.dropped()));
  const bool faulted = rt.fault().fault != Fault::kNone || rt.counters().faults > 0;
  if (wd.is_open()) faulted ? wd.close_fault() : wd.close_clean();

  std::fprintf(stderr,
               "stewartd: %s after %.3f s (%llu cycles), %llu overruns (worst %.1f us), max|dq| while tracking %.3f mm%s, %llu "
               "faults, cycle work worst %.1f us",
               to_string(rt.state()), static_cast<double>(st.cycles) / cfg.loop.rate_hz,
               static_cast<unsigned long long>(st.cycles), static_cast<unsigned long long>(st.overruns),
               static_cast<double>(st.worst_overrun_ns) * 1e-3, rt.max_abs_dq_engaged() * 1e3,
               rt.tracking_cycles() == 0 ? " (it never tracked)" : "", static_cast<unsigned long long>(rt.counters().faults),
               st.worst_cycle_us);
  if (rt.counters().refusals > 0)
    std::fprintf(stderr, ", %llu commands refused (newest: %s)", static_cast<unsigned long long>(rt.counters().refusals),
                 describe_refusal(rt.last_refusal().command, rt.last_refusal().reason, rt.last_refusal().leg,
                                  rt.last_refusal().code)
                     .c_str());
  if (writer)
    std::fprintf(stderr, "; log %s: %llu records, %llu dropped%s%s", cfg.log.path.c_str(), static_cast<unsigned long long>(log.records),
                 static_cast<unsigned long long>(log.dropped), log.error.empty() ? "" : ", ERROR ", log.error.c_str());
  std::fprintf(stderr, "\n");
  // The payload identified on line ([controller] payload_forgetting_time).
  if (const control::PayloadEstimator& pl = rt.payload(); pl.adapts() && (pl.information() > 0.0 || rt.tracking_cycles() > 0)) {
    const double nominal = cfg.platform.mass.platform.mass;
    const Vec3 c = pl.com();
    if (pl.excited())
      std::fprintf(stderr,
                   "stewartd: payload: platform mass %.1f kg identified ([platform] mass %.1f kg: %+.1f %%), centre of mass [%.3f, %.3f, "
                   "%.3f] m; %.1f kg fed forward\n",
                   pl.estimate(), nominal, std::round(1000.0 * (pl.estimate() / nominal - 1.0)) / 10.0 + 0.0, c.x() + 0.0, c.y() + 0.0,
                   c.z() + 0.0, pl.fed_forward());
    else
      std::fprintf(stderr,
                   "stewartd: payload: not identified (too little quasi-static motion since the last engage); %.1f kg fed forward "
                   "([platform] mass %.1f kg)\n",
                   pl.fed_forward(), nominal);
  }
  // The identification's record for the next run, and what changed since the last.
  if (const control::PayloadEstimator& pl = rt.payload();
      !cfg.controller.identification_record.empty() && (pl.excited() || (cfg.controller.friction_adaptation > 0.0 && rt.tracking_cycles() > 0))) {
    // What this run identified; what it did not, as the record it read (or
    // the configuration) had it.
    IdentificationRecord now;
    now.platform_mass = pl.excited() ? pl.estimate() : last_identified ? last_identified->platform_mass : pl.estimate();
    now.platform_com = pl.excited() ? pl.com() : last_identified ? last_identified->platform_com : pl.com();
    now.friction = rt.friction_estimate();
    if (last_identified) {
      if (const std::string change = describe_identification_change(*last_identified, now, cfg.controller.identification_change);
          !change.empty())
        std::fprintf(stderr, "stewartd: identification: changed since the last run beyond %.0f %%: %s\n",
                     100.0 * cfg.controller.identification_change, change.c_str());
    }
    if (const std::string err = write_identification_record(cfg.controller.identification_record, now); !err.empty())
      std::fprintf(stderr, "stewartd: identification: not kept: %s\n", err.c_str());
  }
  // The output contract (hal/actuators.hpp): what the drives were sent that the loop did not write.
  const hal::OutputCounters oc = drives->output_counters();
  if (oc.repeated + oc.stopped + rt.counters().unwritten > 0)
    std::fprintf(stderr,
                 "stewartd: drives: %llu commanded cycles without a command from the loop (the last command repeated), %llu "
                 "quick stops for two in a row\n",
                 static_cast<unsigned long long>(oc.repeated), static_cast<unsigned long long>(oc.stopped));
#if STEWART_WITH_CAN
  if (can)
    if (const std::string line = can->summary(); !line.empty()) std::fprintf(stderr, "stewartd: can: %s\n", line.c_str());
#endif
  if (host.link)
    if (const std::string line = host.link->summary(); !line.empty()) std::fprintf(stderr, "stewartd: host: %s\n", line.c_str());
  const LimiterEvents& ev = rt.counters().limiter;
  if (ev.pose_clamped + ev.legs_projected + ev.rate_limited + rt.counters().output_clamped > 0)
    std::fprintf(stderr,
                 "stewartd: limits: reference outside the pose box %llu cycles, projected into the leg limits %llu cycles, "
                 "rate-limited %llu cycles; force clamped %llu cycles\n",
                 static_cast<unsigned long long>(ev.pose_clamped), static_cast<unsigned long long>(ev.legs_projected),
                 static_cast<unsigned long long>(ev.rate_limited), static_cast<unsigned long long>(rt.counters().output_clamped));
  if (writer && !log.error.empty()) return 1;
  if (rt.script_refused()) {
    std::fprintf(stderr, "stewartd: the scripted run did not engage: %s; nothing moved\n",
                 describe_refusal(rt.last_refusal().command, rt.last_refusal().reason, rt.last_refusal().leg, rt.last_refusal().code)
                     .c_str());
    return 1;
  }
  return faulted ? 1 : 0;
}
