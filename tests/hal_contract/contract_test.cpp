// The HAL's output contract (hal/actuators.hpp), proven on each backend from
// what the drives received: the same scenarios run on the sim backend (the
// runtime on SimActuators, whose record says what each simulated drive got)
// and on the CAN backend (the runtime on the CANopen master over the
// user-space bus, in lockstep with stewart-drive-sim, whose --record-inputs
// says what each drive applied at each SYNC). For each: no cycle in which an
// enabled drive in torque got no command or zero force, the same sequence
// of enable / disable / quick stop / fault reset on every leg on both
// backends, the engage handing the hold over to the law without a gap, the
// state and fault each scenario must end in, and neither the backend nor the
// runtime counting a cycle the loop did not write.
//
// One binary per backend (STEWART_CONTRACT_BACKEND): the sim's runs in
// every build (asan, aarch64 too); the CAN one runs stewart-drive-sim and is
// labelled integration.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "contract.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/loop.hpp"
#include "stewart/runtime/runtime.hpp"
#include "stewart/sim/sim_actuators.hpp"
#include "stewart/trajectory/csv.hpp"
#if STEWART_CONTRACT_CAN
#include "stewart/daemon/can_backend.hpp"
#endif

extern char** environ;

namespace stewart::test {
namespace {

using runtime::OperatorCommand;
using runtime::Phase;
using runtime::State;
using Fault = runtime::Fault;

const std::string kSource = STEWART_SOURCE_DIR;

// A drive-side fault, the same on both backends: the sim backend's knob, or
// stewart-drive-sim's --fault.
struct DriveFault {
  enum class Kind { kSlowEnable, kDriveFault, kDrift } kind;
  double at;   // [s] loop time
  int leg;     // 0-based
  double arg;  // slow-enable: seconds; drift: m/s
};

// What a scenario sees each cycle and may do: post commands, end the run.
struct Ctx {
  runtime::Runtime& rt;
  double t = 0.0;        // loop time [s]
  double in_state = 0.0; // [s] since the state or phase last changed
  bool done = false;     // end the run (after this cycle)
  int step = 0;          // the scenario's own progress
};

struct Scenario {
  const char* name = "";
  std::vector<DriveFault> faults;
  // Runs the scripted trajectory (engage at start, park at its end) when true.
  bool scripted = true;
  std::function<void(Ctx&)> on_cycle;  // may be empty
  double max_time = 30.0;              // [s] loop time: the run is cut there (a failure)
  State end_state = State::kParked;
  Fault end_fault = Fault::kNone;      // the fault latched at the end (kNone: none)
  Fault raised = Fault::kNone;         // a fault that must have been latched during the run
  // The intents every leg must have received, in order (consecutive repeats
  // collapsed; from the first that is not "disable": the sim backend's
  // record starts with the engage, the drives' on the bus with the cycles
  // before it).
  std::vector<Intent> sequence = {Intent::kEnable, Intent::kDisable};
  std::vector<Intent> faulted_leg_sequence;  // for the leg a drive fault hits (empty: as the others)
  int faulted_leg = -1;
  std::function<void(daemon::DaemonConfig&)> patch;  // configuration for this scenario
};

// The shipped configurations, made quicker to run: faster engage and park
// paths, a short settle (nothing in the contract depends on their speed).
void quicken(daemon::DaemonConfig& cfg) {
  cfg.motion.engage_velocity = 0.25;
  cfg.motion.engage_acceleration = 1.0;
  cfg.motion.settle_time = 0.2;
}

// The outcome of one run on one backend.
struct RunResult {
  DriveTrace trace;
  State state = State::kBoot;
  Fault fault = Fault::kNone;
  std::vector<Fault> faults_seen;
  hal::OutputCounters output;
  runtime::RuntimeCounters counters;
  std::uint64_t cycles = 0;
  double t_end = 0.0;
  std::string error;  // the rig could not run it
  // The cycle the last drive reported "operation enabled" (-1: never) and the
  // state record of each cycle (what the runtime thought it did).
  std::vector<State> states;
  std::vector<Phase> phases;
};

class Observer final : public runtime::CycleObserver {
 public:
  Observer(const Scenario& s, std::function<void(double, runtime::Runtime&)> faults, RunResult& run)
      : s_(s), faults_(std::move(faults)), run_(run) {
    run_.states.reserve(100000);
    run_.phases.reserve(100000);
  }
  void on_cycle(const runtime::Runtime& crt, const runtime::LogRecord& rec) noexcept override {
    auto& rt = const_cast<runtime::Runtime&>(crt);
    if (faults_) faults_(rec.t, rt);
    if (rt.state() != last_state_ || rt.phase() != last_phase_) {
      last_state_ = rt.state();
      last_phase_ = rt.phase();
      since_ = rec.t;
    }
    if (rt.fault().fault != Fault::kNone &&
        (run_.faults_seen.empty() || run_.faults_seen.back() != rt.fault().fault))
      run_.faults_seen.push_back(rt.fault().fault);
    run_.states.push_back(rt.state());
    run_.phases.push_back(rt.phase());
    Ctx c{rt, rec.t, rec.t - since_, false, step_};
    if (s_.on_cycle) s_.on_cycle(c);
    step_ = c.step;
    if (c.done || rec.t > s_.max_time) stop.store(true);
  }
  std::atomic<bool> stop{false};

 private:
  const Scenario& s_;
  std::function<void(double, runtime::Runtime&)> faults_;
  RunResult& run_;
  State last_state_ = State::kBoot;
  Phase last_phase_ = Phase::kNone;
  double since_ = 0.0;
  int step_ = 0;
};

// Runs the loop to the end of the scenario: a scripted run ends parked or
// holding; one the scenario ends itself (obs.stop: Loop::run then posts a
// park, a no-op when parked) ends at rest.
void run_loop(runtime::Runtime& rt, hal::Clock& clock, const daemon::DaemonConfig& cfg, Observer& obs, RunResult& run) {
  runtime::Loop loop(rt, clock, cfg, &obs);
  loop.run(obs.stop, static_cast<std::uint64_t>(60.0 * cfg.loop.rate_hz));
  run.state = rt.state();
  run.fault = rt.fault().fault;
  run.counters = rt.counters();
  run.cycles = rt.counters().cycles;
  run.t_end = rt.record().t;
}

std::unique_ptr<trajectory::Trajectory> load_trajectory(const PlatformDescription& p) {
  trajectory::CsvLoadResult csv = trajectory::load_csv_trajectory(kSource + "/tests/hal_contract/short_sine.csv", p);
  if (!csv.ok()) return nullptr;
  return std::make_unique<trajectory::SplineTrajectory>(std::move(*csv.trajectory));
}

// ------------------------------------------------------------------ sim backend

class SimRecord final : public sim::DriveInputObserver {
 public:
  explicit SimRecord(DriveTrace& out) : out_(out) {
    out_.t.reserve(100000);
    out_.cycle.reserve(100000);
  }
  void on_cycle(double plant_time, const std::array<sim::DriveInput, kLegs>& in) noexcept override {
    std::array<Received, kLegs> row{};
    for (int i = 0; i < kLegs; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const sim::DriveInput& d = in[k];
      Received& x = row[k];
      // As the CAN master's controlwords read: a quick stop reaches only a
      // drive that was running (a faulted one gets "disable voltage"), a
      // fault-reset edge only one that was in fault.
      switch (d.request) {
        case sim::DriveRequest::kEnable: x.intent = Intent::kEnable; break;
        case sim::DriveRequest::kDisable: x.intent = Intent::kDisable; break;
        case sim::DriveRequest::kQuickStop:
          x.intent = d.state == hal::DriveState::kQuickStop ? Intent::kQuickStop : Intent::kDisable;
          break;
        case sim::DriveRequest::kFaultReset: x.intent = prev_fault_[k] ? Intent::kFaultReset : Intent::kDisable; break;
      }
      x.fresh = d.written;
      x.enabled = d.state == hal::DriveState::kEnabled;
      x.fault = d.state == hal::DriveState::kFault;
      x.force = d.force;
      prev_fault_[k] = x.fault;
    }
    out_.t.push_back(plant_time);
    out_.cycle.push_back(row);
  }

 private:
  DriveTrace& out_;
  std::array<bool, kLegs> prev_fault_{};
};

RunResult run_on_sim(const Scenario& s) {
  RunResult run;
  config::LoadResult<daemon::DaemonConfig> loaded = daemon::load_daemon_config(kSource + "/firmware/config/stewartd.toml");
  if (!loaded.ok()) {
    run.error = loaded.errors.empty() ? "stewartd.toml" : loaded.errors.front();
    return run;
  }
  daemon::DaemonConfig cfg = *loaded.value;
  quicken(cfg);
  if (s.patch) s.patch(cfg);
  sim::Plant plant(cfg.platform, cfg.sim);
  plant.reset_at_rest(cfg.platform.park);
  sim::SimActuators drives(plant, 1.0 / cfg.loop.rate_hz);
  sim::SimClock clock(plant);
  SimRecord record(run.trace);
  drives.set_observer(&record);
  std::unique_ptr<trajectory::Trajectory> traj = load_trajectory(cfg.platform);
  if (!traj) {
    run.error = "tests/hal_contract/short_sine.csv refused";
    return run;
  }
  runtime::TrajectorySource source(*traj);
  runtime::Runtime rt(cfg, drives, &source);
  if (!rt.error().empty()) {
    run.error = rt.error();
    return run;
  }
  rt.set_scripted(s.scripted);
  std::vector<DriveFault> pending = s.faults;
  for (DriveFault& f : pending)
    if (f.kind == DriveFault::Kind::kSlowEnable) {
      drives.delay_enable(f.leg, f.arg);
      f.at = -1.0;  // done
    }
  Observer obs(
      s,
      [&](double t, runtime::Runtime&) {
        for (DriveFault& f : pending) {
          if (f.at < 0.0 || t < f.at) continue;
          f.at = -1.0;
          if (f.kind == DriveFault::Kind::kDriveFault) drives.inject_drive_fault(f.leg, 0x2310);
          if (f.kind == DriveFault::Kind::kDrift) drives.drift_position(f.leg, f.arg);
        }
      },
      run);
  run_loop(rt, clock, cfg, obs, run);
  run.output = drives.output_counters();
  return run;
}

// ------------------------------------------------------------------ CAN backend

#if STEWART_CONTRACT_CAN

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool replace(std::string& s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  if (at == std::string::npos) return false;
  s.replace(at, from.size(), to);
  return true;
}

// stewart-drive-sim as its own process on two user-space buses in a fresh
// directory; stopped (SIGTERM) and reaped by the destructor.
struct DriveSimProcess {
  std::string dir, config, record, log;
  pid_t pid = -1;
  ~DriveSimProcess() {
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      int status = 0;
      ::waitpid(pid, &status, 0);
    }
  }
};

std::string start_drive_sim(const Scenario& s, DriveSimProcess& p) {
  char tmpl[] = "/tmp/stwc-XXXXXX";  // short: a Unix socket path holds 107 bytes
  if (::mkdtemp(tmpl) == nullptr) return "mkdtemp failed";
  p.dir = tmpl;
  std::string text = read_text(kSource + "/firmware/config/stewartd-can-udp.toml");
  if (!replace(text, "buses = \"udp:/tmp/stewart-can/bus0, udp:/tmp/stewart-can/bus1\"",
               "buses = \"udp:" + p.dir + "/b0, udp:" + p.dir + "/b1\"") ||
      !replace(text, "platform_file = \"platforms/reference.toml\"",
               "platform_file = \"" + kSource + "/firmware/config/platforms/reference.toml\"") ||
      !replace(text, "lockstep = false", "lockstep = true"))
    return "firmware/config/stewartd-can-udp.toml no longer has the lines this test rewrites (buses, platform_file, lockstep)";
  p.config = p.dir + "/stewartd.toml";
  p.record = p.dir + "/inputs.csv";
  p.log = p.dir + "/drive-sim.log";
  std::ofstream(p.config) << text;
  std::vector<std::string> args = {STEWART_DRIVE_SIM_BIN, "--config", p.config, "--record-inputs", p.record};
  for (const DriveFault& f : s.faults) {
    char buf[96];
    switch (f.kind) {
      case DriveFault::Kind::kSlowEnable: std::snprintf(buf, sizeof buf, "slow-enable@0:%d:%g", f.leg + 1, f.arg); break;
      case DriveFault::Kind::kDriveFault: std::snprintf(buf, sizeof buf, "drive-fault@%g:%d", f.at, f.leg + 1); break;
      case DriveFault::Kind::kDrift: std::snprintf(buf, sizeof buf, "drift@%g:%d:%g", f.at, f.leg + 1, f.arg); break;
    }
    args.push_back("--fault");
    args.push_back(buf);
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, p.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int rc = posix_spawn(&p.pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return std::string("cannot start ") + argv[0] + ": " + std::strerror(rc);
  // Ready once it says so (it has opened both buses): at most 10 s of wall
  // time, for a loaded machine; it is usually there within 50 ms.
  for (int i = 0; i < 1000; ++i) {
    if (read_text(p.log).find("stewart-drive-sim: ready:") != std::string::npos) return {};
    int status = 0;
    if (::waitpid(p.pid, &status, WNOHANG) == p.pid) {
      p.pid = -1;
      return "stewart-drive-sim exited: " + read_text(p.log);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return "stewart-drive-sim not ready within 10 s: " + read_text(p.log);
}

RunResult run_on_can(const Scenario& s) {
  RunResult run;
  DriveSimProcess proc;
  if (std::string why = start_drive_sim(s, proc); !why.empty()) {
    run.error = why;
    return run;
  }
  config::LoadResult<daemon::DaemonConfig> loaded = daemon::load_daemon_config(proc.config);
  if (!loaded.ok()) {
    run.error = loaded.errors.empty() ? proc.config : loaded.errors.front();
    return run;
  }
  daemon::DaemonConfig cfg = *loaded.value;
  quicken(cfg);
  if (s.patch) s.patch(cfg);
  std::unique_ptr<trajectory::Trajectory> traj = load_trajectory(cfg.platform);
  if (!traj) {
    run.error = "tests/hal_contract/short_sine.csv refused";
    return run;
  }
  runtime::TrajectorySource source(*traj);
  {
    stewartd::CanBackendResult made = stewartd::make_can_backend(cfg, "max");
    if (!made.backend) {
      run.error = made.error + "\n" + read_text(proc.log);
      return run;
    }
    runtime::Runtime rt(cfg, made.backend->actuators(), &source);
    if (!rt.error().empty()) {
      run.error = rt.error();
      return run;
    }
    rt.set_scripted(s.scripted);
    Observer obs(s, {}, run);
    run_loop(rt, made.backend->clock(), cfg, obs, run);
    run.output = made.backend->actuators().output_counters();
    // The backend's destructor disables the drives on the bus.
  }
  ::kill(proc.pid, SIGTERM);
  int status = 0;
  ::waitpid(proc.pid, &status, 0);
  proc.pid = -1;
  try {
    run.trace = read_drive_record(proc.record, cfg.can.drive.scaling.newtons_per_permille());
  } catch (const std::exception& e) {
    run.error = e.what();
  }
  // One drive cycle per SYNC: the boot's priming SYNC, then one per loop
  // cycle. What follows is stewartd leaving (the backend disables the drives
  // on the bus as the process ends), which the sim backend has no part of.
  const std::size_t keep = static_cast<std::size_t>(run.cycles) + 1;
  if (run.trace.cycle.size() > keep) {
    run.trace.cycle.resize(keep);
    run.trace.t.resize(keep);
  }
  return run;
}

#endif

// ------------------------------------------------------------------ scenarios

// When the platform tracks (ENGAGED, tracking) for this long, do `what` once.
std::function<void(Ctx&)> once_tracking(double after, std::function<void(Ctx&)> what) {
  return [after, what](Ctx& c) {
    if (c.step == 0 && c.rt.state() == State::kEngaged && c.rt.phase() == Phase::kTracking && c.in_state >= after) {
      c.step = 1;
      what(c);
    }
  };
}

std::vector<Scenario> scenarios() {
  std::vector<Scenario> v;
  {
    Scenario s;
    s.name = "engage_track_park";
    v.push_back(s);
  }
  {
    // The slowest drive takes 0.3 s to enable: the others hold their legs
    // meanwhile; the stop comes while waiting for it.
    Scenario s;
    s.name = "stop_waiting_for_drives";
    s.faults = {{DriveFault::Kind::kSlowEnable, 0.0, 1, 0.3}};
    s.on_cycle = [](Ctx& c) {
      if (c.step == 0 && c.rt.phase() == Phase::kWaitingForDrives && c.in_state >= 0.1) {
        c.step = 1;
        c.rt.post(OperatorCommand::kStop);
      }
    };
    s.end_fault = Fault::kOperatorStop;
    v.push_back(s);
  }
  {
    Scenario s;
    s.name = "stop_rising";
    s.on_cycle = [](Ctx& c) {
      if (c.step == 0 && c.rt.phase() == Phase::kRising && c.in_state >= 0.5) {
        c.step = 1;
        c.rt.post(OperatorCommand::kStop);
      }
    };
    s.end_fault = Fault::kOperatorStop;
    v.push_back(s);
  }
  {
    Scenario s;
    s.name = "stop_tracking";
    s.on_cycle = once_tracking(0.5, [](Ctx& c) { c.rt.post(OperatorCommand::kStop); });
    s.end_fault = Fault::kOperatorStop;
    v.push_back(s);
  }
  {
    Scenario s;
    s.name = "stop_parking";
    s.on_cycle = [](Ctx& c) {
      if (c.step == 0 && c.rt.state() == State::kEngaged && c.rt.phase() == Phase::kTracking && c.in_state >= 0.3) {
        c.step = 1;
        c.rt.post(OperatorCommand::kPark);
      } else if (c.step == 1 && c.rt.state() == State::kParking && c.in_state >= 0.3) {
        c.step = 2;
        c.rt.post(OperatorCommand::kStop);
      }
    };
    s.end_fault = Fault::kOperatorStop;
    v.push_back(s);
  }
  {
    // Every leg's encoder drifts at 2 m/s (no jump; the lengths keep making
    // a pose, higher and higher) until the legs read beyond their hard
    // limits; the following-error watchdog is set out of the way so that the
    // range check is what sees it. A controlled stop cannot be driven by
    // those readings: the drives quick-stop (FAULT_HOLD).
    Scenario s;
    s.name = "leg_out_of_range";
    for (int leg = 0; leg < kLegs; ++leg) s.faults.push_back({DriveFault::Kind::kDrift, 2.0, leg, 2.0});
    s.patch = [](daemon::DaemonConfig& cfg) {
      cfg.watchdog.following_error = 5.0;
      cfg.watchdog.feedback_jump = 1.0;
    };
    s.end_state = State::kFaultHold;
    s.end_fault = Fault::kLegOutOfRange;
    s.sequence = {Intent::kEnable, Intent::kQuickStop};
    v.push_back(s);
  }
  {
    // Leg 3's drive faults while tracking: FAULT_HOLD (the others quick-stop),
    // then a reset, then a second engage and park.
    Scenario s;
    s.name = "drive_fault_reset_engage_again";
    s.scripted = false;
    s.faults = {{DriveFault::Kind::kDriveFault, 2.0, 2, 0.0}};
    s.on_cycle = [](Ctx& c) {
      if (c.step == 0) {
        c.step = 1;
        c.rt.post(OperatorCommand::kEngage);
      } else if (c.step == 1 && c.rt.state() == State::kFaultHold && c.rt.at_rest()) {
        c.step = 2;
        c.rt.post(OperatorCommand::kReset);
      } else if (c.step == 2 && c.rt.state() == State::kParked && c.rt.fault().fault == Fault::kNone && c.in_state >= 0.2) {
        c.step = 3;
        c.rt.post(OperatorCommand::kEngage);
      } else if (c.step == 3 && c.rt.state() == State::kEngaged && c.in_state >= 0.3) {
        c.step = 4;
        c.rt.post(OperatorCommand::kPark);
      } else if (c.step == 4 && c.rt.state() == State::kParked) {
        c.done = true;
      }
    };
    s.raised = Fault::kDriveFault;
    s.sequence = {Intent::kEnable, Intent::kQuickStop, Intent::kDisable, Intent::kEnable, Intent::kDisable};
    s.faulted_leg = 2;
    s.faulted_leg_sequence = {Intent::kEnable, Intent::kDisable, Intent::kFaultReset, Intent::kDisable, Intent::kEnable,
                              Intent::kDisable};
    v.push_back(s);
  }
  return v;
}

struct Param {
  std::string backend;
  Scenario scenario;
};

// The name ctest shows (instead of the parameter's bytes).
void PrintTo(const Param& p, std::ostream* os) { *os << p.backend << "/" << p.scenario.name; }

class Contract : public ::testing::TestWithParam<Param> {};

RunResult run_scenario(const Param& p) {
#if STEWART_CONTRACT_CAN
  if (p.backend == "can") return run_on_can(p.scenario);
#endif
  return run_on_sim(p.scenario);
}

TEST_P(Contract, WhatTheDrivesReceive) {
  const Scenario& s = GetParam().scenario;
  const RunResult r = run_scenario(GetParam());
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_FALSE(r.trace.cycle.empty()) << "no drive record";

  // 1. The state and the fault it ends in.
  EXPECT_EQ(r.state, s.end_state) << "ended " << runtime::to_string(r.state) << " after " << r.t_end << " s";
  EXPECT_EQ(r.fault, s.end_fault) << "latched " << runtime::to_string(r.fault);
  if (s.raised != Fault::kNone) {
    EXPECT_NE(std::find(r.faults_seen.begin(), r.faults_seen.end(), s.raised), r.faults_seen.end())
        << runtime::to_string(s.raised) << " was never latched";
  }
  EXPECT_LT(r.t_end, s.max_time) << "the run was cut at max_time";

  // 2. No cycle with a missing or zero force on an enabled drive in torque.
  const ContractReport c = check_contract(r.trace);
  std::string shown;
  for (const std::string& v : c.violations) shown += "\n  " + v;
  EXPECT_EQ(c.violation_count, 0U) << c.violation_count << " cycles broke the contract:" << shown;
  EXPECT_GT(c.torque_cycles, 100U) << "the drives never ran in torque";

  // 3. Every leg received enable, disable, quick stop, fault reset in the
  //    scenario's order (the same list on both backends).
  for (int i = 0; i < kLegs; ++i) {
    const auto& want = (i == s.faulted_leg && !s.faulted_leg_sequence.empty()) ? s.faulted_leg_sequence : s.sequence;
    std::vector<Intent> got = c.sequence[static_cast<std::size_t>(i)];
    if (!got.empty() && got.front() == Intent::kDisable) got.erase(got.begin());
    EXPECT_EQ(describe(got), describe(want)) << "leg " << i + 1;
  }

  // 4. The loop wrote every commanded cycle: neither the backend had to
  //    repeat a command nor the runtime left one out.
  EXPECT_EQ(r.output.repeated, 0U);
  EXPECT_EQ(r.output.stopped, 0U);
  EXPECT_EQ(r.counters.unwritten, 0U);

  // 5. The engage: from the first cycle in which every drive is enabled in
  //    torque, the next cycles carry a force on every leg that bears the
  //    platform (the hold handed over to the law: no gap, no collapse;
  //    within half of the first one either way, while the legs take the
  //    load off the brakes).
  for (std::size_t k = 1; k + 6 < r.trace.cycle.size(); ++k) {
    bool all = true, before = true;
    for (int i = 0; i < kLegs; ++i) {
      all = all && r.trace.cycle[k][static_cast<std::size_t>(i)].enabled;
      before = before && r.trace.cycle[k - 1][static_cast<std::size_t>(i)].enabled;
    }
    if (!all || before) continue;
    std::string around;
    for (std::size_t j = k - 1; j < k + 6; ++j) {
      const Received& x = r.trace.cycle[j][0];
      char buf[120];
      std::snprintf(buf, sizeof buf, "\n  t=%.3f leg 1: %s%s, %s, %.0f N", r.trace.t[j], to_string(x.intent), x.fresh ? "" : " (no command)",
                    x.enabled ? "enabled" : "not enabled", x.force);
      around += buf;
    }
    for (int i = 0; i < kLegs; ++i) {
      const double f0 = r.trace.cycle[k][static_cast<std::size_t>(i)].force;
      EXPECT_GT(std::abs(f0), 1000.0) << "leg " << i + 1 << " at the engage:" << around;
      for (std::size_t j = k + 1; j < k + 6; ++j) {
        const double f = r.trace.cycle[j][static_cast<std::size_t>(i)].force;
        EXPECT_TRUE(f * f0 > 0.0 && std::abs(f - f0) < 0.5 * std::abs(f0))
            << "leg " << i + 1 << " at t=" << r.trace.t[j] << " s: " << f << " N after " << f0 << " N at the engage:" << around;
      }
    }
    break;
  }
  std::printf("[ %s on %s ] %zu cycles, %llu enabled x legs in torque, min |force| %.0f N, %s -> %s; sequence leg 1: %s\n",
              s.name, GetParam().backend.c_str(), r.trace.cycle.size(), static_cast<unsigned long long>(c.torque_cycles),
              c.min_abs_force, runtime::to_string(r.state), runtime::to_string(r.fault), describe(c.sequence[0]).c_str());
}

#if !STEWART_CONTRACT_CAN
// The check itself, on synthetic traces: what it must catch and what it
// must let through (in the sim binary only: it needs no backend).
DriveTrace synthetic(const std::vector<double>& leg1_force, std::size_t no_command_at = SIZE_MAX) {
  DriveTrace tr;
  for (std::size_t k = 0; k < leg1_force.size(); ++k) {
    std::array<Received, kLegs> row{};
    for (int i = 0; i < kLegs; ++i) row[static_cast<std::size_t>(i)] = {Intent::kEnable, true, true, false, 3000.0};
    row[0].force = leg1_force[k];
    row[0].fresh = k != no_command_at;
    tr.t.push_back(1e-3 * static_cast<double>(k));
    tr.cycle.push_back(row);
  }
  return tr;
}

TEST(CheckContract, AForceCrossingZeroPasses) {
  EXPECT_EQ(check_contract(synthetic({300, 120, 0, -110, -250})).violation_count, 0u);
  EXPECT_EQ(check_contract(synthetic({300, 120, 0, 0, -110, -250})).violation_count, 0u);
}

TEST(CheckContract, AZeroBetweenForcesOfOneSignIsAGap) {
  const ContractReport r = check_contract(synthetic({4377, 0, 5089, 5265}));  // the engage of issue 24
  EXPECT_EQ(r.violation_count, 1u);
  ASSERT_FALSE(r.violations.empty());
  EXPECT_NE(r.violations[0].find("leg 1, enabled and in torque, was commanded zero force"), std::string::npos) << r.violations[0];
}

TEST(CheckContract, ZeroFromTheFirstTorqueCycleOrForLongIsAGap) {
  EXPECT_EQ(check_contract(synthetic({0, 4000, 4100})).violation_count, 1u) << "the first enable operation with torque 0";
  EXPECT_EQ(check_contract(synthetic({3000, 0, 0, 0, -3000})).violation_count, 3u) << "three zeros are not a crossing";
  EXPECT_EQ(check_contract(synthetic({3000, 0, 0, 0, 0, 0, 0})).violation_count, 6u) << "the drives left at torque 0";
}

TEST(CheckContract, ACycleWithoutACommandIsAGap) {
  const ContractReport r = check_contract(synthetic({3000, 3010, 3020}, 1));
  EXPECT_EQ(r.violation_count, 1u);
  EXPECT_NE(r.violations.at(0).find("got no command"), std::string::npos) << r.violations.at(0);
}
#endif

std::vector<Param> params() {
  std::vector<Param> out;
  for (const Scenario& s : scenarios()) out.push_back({STEWART_CONTRACT_BACKEND, s});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Backends, Contract, ::testing::ValuesIn(params()),
                         [](const ::testing::TestParamInfo<Param>& i) { return i.param.backend + "_" + i.param.scenario.name; });

}  // namespace
}  // namespace stewart::test
