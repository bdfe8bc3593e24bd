// stewart-soak: the firmware's long-run test. Runs hours of simulated time at
// the configured loop rate (1 kHz), as fast as the machine allows, on the same
// parts stewartd is built from -- the configuration loader and the shipped
// stewartd.toml, Runtime, Loop, the sim backend (Plant, SimActuators, SimClock),
// LogRing and the LogWriter thread -- and plays a seeded operator that keeps
// the platform moving while random faults are injected: drive faults, drives
// dropping out of "operation enabled", frozen feedback, NaN feedback, position
// glitches, loop stalls and operator stops, plus ordinary parks. After each
// fault the cause is removed, the operator resets and engages again.
//
// Checked: after every cycle the state is a defined State and the latched
// fault a defined Fault; every injected fault is latched within 1 s; no state
// other than ENGAGED lasts longer than 120 s (no dead end); at the end the
// CSV log holds every record (sequence numbers contiguous from 0, the footer
// says dropped=0 and counts the rows), and nothing crashed. Prints one summary
// line; exit 0 when everything held, 1 otherwise, 2 on bad usage.
//
//   stewart-soak --hours 1               the full hour (README, Reliability)
//   stewart-soak --minutes 5 --seed 7    the CI run (ctest label soak)
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <string_view>

#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/config_loader.hpp"
#include "stewart/runtime/log_ring.hpp"
#include "stewart/runtime/log_writer.hpp"
#include "stewart/runtime/loop.hpp"
#include "stewart/runtime/runtime.hpp"
#include "stewart/runtime/stallable_clock.hpp"
#include "stewart/sim/sim_actuators.hpp"
#include "stewart/trajectory/sinusoid.hpp"

using namespace stewart;
using namespace stewart::runtime;

namespace {

struct Options {
  double sim_seconds = 300.0;
  std::uint64_t seed = 1;
  std::string config = STEWART_SOAK_DEFAULT_CONFIG;
  std::string log;        // empty: a temporary file, removed after the check
  bool keep_log = false;
  double fault_interval = 10.0;  // mean time between events while moving [s]
  std::uint32_t log_every = 0;   // 0: the config's [log] every
};

const char* kUsage =
    "usage: stewart-soak [--hours H | --minutes M | --seconds S] [--seed N] [--config FILE]\n"
    "                    [--log FILE] [--keep-log] [--fault-interval S] [--log-every N]\n"
    "Runs S seconds of simulated time (default 300) as fast as possible with seeded random\n"
    "faults and resets; checks defined states, fault detection, no dead ends and a complete\n"
    "log. --log keeps the CSV at FILE (default: a temporary file, removed after the check).\n";

bool parse_args(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&](double& out) {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      out = std::strtod(argv[++i], &end);
      return end != argv[i] && *end == '\0' && std::isfinite(out) && out > 0.0;
    };
    double v = 0.0;
    if (a == "--hours" && value(v)) o.sim_seconds = v * 3600.0;
    else if (a == "--minutes" && value(v)) o.sim_seconds = v * 60.0;
    else if (a == "--seconds" && value(v)) o.sim_seconds = v;
    else if (a == "--seed" && value(v)) o.seed = static_cast<std::uint64_t>(v);
    else if (a == "--fault-interval" && value(v)) o.fault_interval = v;
    else if (a == "--log-every" && value(v)) o.log_every = static_cast<std::uint32_t>(v);
    else if (a == "--config" && i + 1 < argc) o.config = argv[++i];
    else if (a == "--log" && i + 1 < argc) o.log = argv[++i];
    else if (a == "--keep-log") o.keep_log = true;
    else return false;
  }
  return true;
}

using runtime::StallableClock;

enum Kind { kDriveFault, kDisable, kFreeze, kNan, kGlitch, kStall, kStop, kKinds };
constexpr std::array<const char*, kKinds> kKindNames = {"drive-fault", "disable", "freeze", "nan", "glitch", "stall", "stop"};

bool moving(State s) { return s == State::kEngaging || s == State::kEngaged || s == State::kParking; }

// The operator and the fault injector, once per cycle on the loop thread
// (like stewartd's observer); it also pushes the log records.
class Soak final : public CycleObserver {
 public:
  Soak(const Options& opt, LogRing& ring, std::uint32_t every, sim::SimActuators& drives, StallableClock& clock, Runtime& rt)
      : opt_(opt), ring_(ring), every_(every == 0 ? 1 : every), drives_(drives), clock_(clock), rt_(rt), rng_(opt.seed) {}

  std::array<std::uint64_t, kKinds> injected{};
  std::uint64_t detected = 0, detected_as_kind = 0, resets = 0, reset_retries = 0, engages = 0, parks = 0;
  std::uint64_t violations = 0;
  std::string first_violation;
  double worst_non_engaged_s = 0.0;
  std::array<std::uint64_t, 7> cycles_in_state{};

  void on_cycle(const Runtime& rt, const LogRecord& rec) noexcept override {
    const double t = rec.t;
    // 1. Defined states, on the record the log gets and on the runtime.
    const auto sv = static_cast<unsigned>(rec.state);
    if (sv > static_cast<unsigned>(State::kFaultHold) || rec.state != rt.state()) violation(t, "undefined state");
    else ++cycles_in_state[sv];
    if (rec.fault >= static_cast<unsigned>(Fault::kCount)) violation(t, "undefined fault");

    // 2. The log: every `every`th cycle and every cycle that latched a fault, as stewartd.
    if (n_++ % every_ == 0 || rt.counters().faults != faults_seen_) ring_.try_push(rec);
    faults_seen_ = rt.counters().faults;

    // 3. No dead ends: only ENGAGED may last.
    if (rec.state != last_state_) {
      last_state_ = rec.state;
      state_since_ = t;
    } else if (rec.state != State::kEngaged) {
      worst_non_engaged_s = std::max(worst_non_engaged_s, t - state_since_);
      if (t - state_since_ > 120.0) violation(t, "stuck in a state for 120 s");
    }

    // 4. The operator.
    const State s = rt.state();
    const Fault f = rt.fault().fault;
    switch (phase_) {
      case Phase::kStart:
        if (s == State::kParked && f == Fault::kNone) engage(t);
        break;
      case Phase::kMoving:
        if (t < next_event_ || !moving(s)) {
          if (f != Fault::kNone) violation(t, "a fault latched that nobody injected");
          if (s == State::kParked && f == Fault::kNone && t > next_event_ + 30.0) engage(t);  // a finished park
          break;
        }
        if (uniform() < 0.12) {
          rt_.post(OperatorCommand::kPark);
          ++parks;
          phase_ = Phase::kParking;
        } else {
          inject(t);
        }
        break;
      case Phase::kParking:
        if (f != Fault::kNone) violation(t, "a fault latched during an ordinary park");
        if (s == State::kParked) engage(t);
        break;
      case Phase::kInjected:
        if (f != Fault::kNone) {
          ++detected;
          if (f == expected_) ++detected_as_kind;
          phase_ = Phase::kFaulted;
        } else if (t > injected_at_ + 1.0) {
          violation(t, "an injected fault was not latched within 1 s");
          phase_ = Phase::kFaulted;
        }
        break;
      case Phase::kFaulted:
        if (t >= cause_clear_at_ && cause_ != kKinds) {  // the cause goes away
          drives_.freeze_feedback(leg_, false);
          drives_.report_nan(leg_, false);
          cause_ = kKinds;
        }
        if (cause_ == kKinds && (s == State::kParked || s == State::kFaultHold) && t >= next_reset_) {
          if (f == Fault::kNone) {
            if (s == State::kParked) engage(t);
          } else {
            rt_.post(OperatorCommand::kReset);
            ++(reset_posted_ ? reset_retries : resets);
            reset_posted_ = true;
            next_reset_ = t + 0.5;  // the reset window is 0.2 s; ask again after this
          }
        }
        break;
    }
  }

 private:
  enum class Phase { kStart, kMoving, kParking, kInjected, kFaulted };

  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }

  void violation(double t, const char* what) {
    if (violations++ == 0) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "t=%.3f s: %s (state %s, fault %s)", t, what, to_string(rt_.state()), to_string(rt_.fault().fault));
      first_violation = buf;
    }
  }

  void engage(double t) {
    rt_.post(OperatorCommand::kEngage);
    ++engages;
    phase_ = Phase::kMoving;
    reset_posted_ = false;
    next_event_ = t + std::exponential_distribution<double>(1.0 / opt_.fault_interval)(rng_);
  }

  void inject(double t) {
    const auto kind = static_cast<Kind>(std::uniform_int_distribution<int>(0, kKinds - 1)(rng_));
    leg_ = std::uniform_int_distribution<int>(0, 5)(rng_);
    ++injected[kind];
    cause_ = kKinds;
    switch (kind) {
      case kDriveFault: drives_.inject_drive_fault(leg_, 0x2310); expected_ = Fault::kDriveFault; break;
      case kDisable: drives_.drop_enable(leg_); expected_ = Fault::kDriveDisabled; break;
      case kFreeze: drives_.freeze_feedback(leg_, true); cause_ = kFreeze; expected_ = Fault::kFeedbackStale; break;
      case kNan: drives_.report_nan(leg_, true); cause_ = kNan; expected_ = Fault::kFeedbackNonFinite; break;
      case kGlitch: drives_.glitch_position(leg_, 0.02); expected_ = Fault::kFeedbackJump; break;
      case kStall: clock_.stall(50'000'000); expected_ = Fault::kLoopOverrun; break;
      case kStop: rt_.post(OperatorCommand::kStop); expected_ = Fault::kOperatorStop; break;
      case kKinds: break;
    }
    injected_at_ = t;
    // Stale or NaN feedback persists for a while before the sensor recovers.
    cause_clear_at_ = t + 0.05 + 2.0 * uniform();
    next_reset_ = 0.0;
    phase_ = Phase::kInjected;
  }

  const Options& opt_;
  LogRing& ring_;
  std::uint32_t every_;
  sim::SimActuators& drives_;
  StallableClock& clock_;
  Runtime& rt_;
  std::mt19937_64 rng_;
  std::uint64_t n_ = 0;
  std::uint64_t faults_seen_ = 0;
  Phase phase_ = Phase::kStart;
  double next_event_ = 0.0;
  double injected_at_ = 0.0;
  double cause_clear_at_ = 0.0;
  double next_reset_ = 0.0;
  bool reset_posted_ = false;
  Kind cause_ = kKinds;
  int leg_ = 0;
  Fault expected_ = Fault::kNone;
  State last_state_ = State::kBoot;
  double state_since_ = 0.0;
};

// Reads the CSV back: header, rows with sequence numbers 0, 1, 2, ... and a
// known state name, then the footer. Returns "" when all of it holds.
std::string check_log(const std::string& path, std::uint64_t& rows, std::uint64_t& footer_records, std::uint64_t& footer_dropped) {
  std::ifstream in(path);
  if (!in) return path + ": cannot read the log back";
  std::string line;
  if (!std::getline(in, line) || line != log_csv_header()) return "the first line is not the log header";
  rows = 0;
  bool footer = false;
  while (std::getline(in, line)) {
    if (footer) return "a line after the footer";
    if (line.rfind("# records=", 0) == 0) {
      unsigned long long r = 0, d = 0;
      if (std::sscanf(line.c_str(), "# records=%llu dropped=%llu", &r, &d) != 2) return "unreadable footer: " + line;
      footer_records = r;
      footer_dropped = d;
      footer = true;
      continue;
    }
    const std::size_t c1 = line.find(',');
    const std::size_t c2 = c1 == std::string::npos ? c1 : line.find(',', c1 + 1);
    const std::size_t c3 = c2 == std::string::npos ? c2 : line.find(',', c2 + 1);
    if (c3 == std::string::npos) return "a short row after seq " + std::to_string(rows);
    char* end = nullptr;
    const unsigned long long seq = std::strtoull(line.c_str(), &end, 10);
    if (end != line.c_str() + c1 || seq != rows)
      return "sequence gap: expected " + std::to_string(rows) + ", found " + line.substr(0, c1);
    const std::string state = line.substr(c2 + 1, c3 - c2 - 1);
    bool known = false;
    for (int s = 0; s <= static_cast<int>(State::kFaultHold); ++s) known = known || state == to_string(static_cast<State>(s));
    if (!known) return "row " + std::to_string(seq) + ": unknown state '" + state + "'";
    ++rows;
  }
  if (!footer) return "no footer";
  if (footer_records != rows) return "the footer counts " + std::to_string(footer_records) + " records, the file has " + std::to_string(rows);
  if (footer_dropped != 0) return "the footer says " + std::to_string(footer_dropped) + " records were dropped";
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (!parse_args(argc, argv, opt)) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  LoadResult<daemon::DaemonConfig> loaded = daemon::load_daemon_config(opt.config);
  if (!loaded.ok()) {
    for (const std::string& e : loaded.errors) std::fprintf(stderr, "%s\n", e.c_str());
    return 2;
  }
  daemon::DaemonConfig cfg = *loaded.value;
  if (cfg.backend != "sim") {
    std::fprintf(stderr, "stewart-soak: %s: the soak runs on the sim backend (backend = \"sim\")\n", opt.config.c_str());
    return 2;
  }
  if (opt.log_every != 0) cfg.log.every = opt.log_every;
  const bool temporary_log = opt.log.empty();
  if (temporary_log) {
    const char* tmp = std::getenv("TMPDIR");
    opt.log = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/stewart-soak-" + std::to_string(getpid()) + ".csv";
  }

  // The reference: the MATLAB demo's sinusoid (scaled as stewartd does), endless.
  trajectory::SinusoidOptions so;
  so.amplitude_scale = 0.8;
  so.duration = 1e12;
  const trajectory::DemoSinusoid traj(so);
  TrajectorySource source(traj);

  sim::Plant plant(cfg.platform, cfg.sim);
  plant.reset_at_rest(cfg.platform.park);
  sim::SimActuators drives(plant, 1.0 / cfg.loop.rate_hz);
  sim::SimClock sim_clock(plant, 0.0);
  StallableClock clock(sim_clock);
  Runtime rt(cfg, drives, &source);
  if (!rt.error().empty()) {
    std::fprintf(stderr, "%s: controller: %s\n", opt.config.c_str(), rt.error().c_str());
    return 2;
  }
  rt.set_scripted(false);  // the soak's operator drives it

  LogRing ring(cfg.log.ring_capacity);
  LogWriter writer(ring);
  if (const std::string err = writer.open(opt.log); !err.empty()) {
    std::fprintf(stderr, "stewart-soak: log: %s\n", err.c_str());
    return 2;
  }

  Soak soak(opt, ring, cfg.log.every, drives, clock, rt);
  Loop loop(rt, clock, cfg, &soak);
  const auto cycles = static_cast<std::uint64_t>(std::llround(opt.sim_seconds * cfg.loop.rate_hz));
  std::atomic<bool> stop{false};
  std::fprintf(stderr, "stewart-soak: %.0f s simulated at %.0f Hz (%llu cycles), seed %llu, config %s, log %s\n", opt.sim_seconds,
               cfg.loop.rate_hz, static_cast<unsigned long long>(cycles), static_cast<unsigned long long>(opt.seed), opt.config.c_str(),
               opt.log.c_str());
  const auto w0 = std::chrono::steady_clock::now();
  const LoopStats& st = loop.run(stop, cycles);
  const LogSummary log = writer.stop();
  const double wall_loop = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();

  std::uint64_t rows = 0, footer_records = 0, footer_dropped = 0;
  std::string log_problem = log.error;
  if (log_problem.empty()) log_problem = check_log(opt.log, rows, footer_records, footer_dropped);
  if (log_problem.empty() && rows != ring.pushed() + ring.dropped()) log_problem = "rows differ from the records pushed";
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  if (temporary_log && !opt.keep_log) std::remove(opt.log.c_str());

  std::uint64_t injected = 0;
  std::string kinds;
  for (int k = 0; k < kKinds; ++k) {
    injected += soak.injected[static_cast<std::size_t>(k)];
    kinds += (k ? " " : "") + std::string(kKindNames[static_cast<std::size_t>(k)]) + "=" +
             std::to_string(soak.injected[static_cast<std::size_t>(k)]);
  }
  const double sim_h = static_cast<double>(st.cycles) / cfg.loop.rate_hz / 3600.0;
  std::printf(
      "soak: %.3f h simulated in %.1f s wall (%.0fx real time; loop %.1f s, log check %.1f s), %llu cycles, seed %llu; "
      "faults injected %llu (%s), latched %llu (%llu as the injected kind), %llu runtime faults; resets %llu (+%llu retries), "
      "engages %llu, parks %llu; longest non-ENGAGED state %.1f s; %llu overruns; "
      "log %llu records, %llu lost (%s); %llu violations%s%s\n",
      sim_h, wall, sim_h * 3600.0 / wall, wall_loop, wall - wall_loop, static_cast<unsigned long long>(st.cycles),
      static_cast<unsigned long long>(opt.seed), static_cast<unsigned long long>(injected), kinds.c_str(),
      static_cast<unsigned long long>(soak.detected), static_cast<unsigned long long>(soak.detected_as_kind),
      static_cast<unsigned long long>(rt.counters().faults), static_cast<unsigned long long>(soak.resets),
      static_cast<unsigned long long>(soak.reset_retries), static_cast<unsigned long long>(soak.engages),
      static_cast<unsigned long long>(soak.parks), soak.worst_non_engaged_s, static_cast<unsigned long long>(st.overruns),
      static_cast<unsigned long long>(rows), static_cast<unsigned long long>(log.dropped),
      log_problem.empty() ? "seq contiguous, footer dropped=0" : log_problem.c_str(),
      static_cast<unsigned long long>(soak.violations), soak.violations ? ": first " : "", soak.first_violation.c_str());
  std::printf("soak: cycles per state:");
  for (int s = 0; s <= static_cast<int>(State::kFaultHold); ++s)
    std::printf(" %s=%llu", to_string(static_cast<State>(s)), static_cast<unsigned long long>(soak.cycles_in_state[static_cast<std::size_t>(s)]));
  std::printf("\n");
  const bool ok = soak.violations == 0 && log_problem.empty() && log.dropped == 0 && st.cycles == cycles && injected > 0;
  std::printf("soak: %s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
