// What the runtime is configured with, as plain values: [platform],
// [backend] type, [loop], [realtime], [limits], [watchdog], [motion],
// [controller], [log] and [host] of stewartd's one TOML file.
// stewart/runtime/config_loader.hpp reads and validates them completely
// before any drive is enabled. The backends' own tables ([sim], [can]) are
// read by the backends (stewart/config/backend.hpp); stewartd's
// configuration (stewart/daemon/daemon_config.hpp) holds both.
#pragma once

#include <cstdint>
#include <string>

#include "stewart/config/backend.hpp"
#include "stewart/control/factory.hpp"
#include "stewart/control/tuning.hpp"
#include "stewart/runtime/safety.hpp"
#include "stewart/cueing/washout.hpp"
#include "stewart/model/platform.hpp"
#include "stewart/runtime/host_config.hpp"

namespace stewart::runtime {

struct LoopConfig {
  double rate_hz = 1000.0;         // control rate [Hz]
};

// Real-time setup of the process (see realtime.hpp).
struct RealtimeConfig {
  bool enable = false;             // try mlockall, prefault, SCHED_FIFO, affinity
  bool required = false;           // fail to start when any of them cannot be had
  int priority = 80;               // SCHED_FIFO priority, 1..99
  int cpu = -1;                    // CPU to pin the loop thread to; -1 = no pinning
  std::uint32_t prefault_stack_kib = 512;
  std::uint32_t prefault_heap_kib = 16384;
};

// Saturation limits. Leg-length soft limits come from the platform's
// [platform.legs]; these add what the platform does not say.
struct LimitsConfig {
  double force = 0.0;              // |tau| per leg [N]; 0 = the actuator's peak force
  Vec6 pose_min = (Vec6() << -0.5, -0.5, 1.6, -0.35, -0.35, -0.5).finished();  // X Y Z [m], alpha beta gamma [rad]
  Vec6 pose_max = (Vec6() << 0.5, 0.5, 3.3, 0.35, 0.35, 0.5).finished();
  Vec6 velocity = (Vec6() << 1.0, 1.0, 1.0, 1.0, 1.0, 1.0).finished();      // per axis [m/s, rad/s]
  Vec6 acceleration = (Vec6() << 10, 10, 10, 10, 10, 10).finished();       // [m/s^2, rad/s^2]
  Vec6 jerk = (Vec6() << 500, 500, 500, 500, 500, 500).finished();          // [m/s^3, rad/s^3]
};

// The [watchdog] defaults that follow the loop rate and the feedback delay:
// when the file does not give one of these keys, the loader takes it from
// here with [loop] rate_hz and [controller] feedback_delay_cycles (the one
// place for the formulas; stewartd.toml's [watchdog] comments repeat them).
// With T = 1 / rate_hz and d = feedback_delay_cycles:
//   feedback_timeout      = max(5 ms, (d + 4) T)      a sample may be d cycles old, plus slack
//   feedback_jump         = 5 m/s x T                 5 mm at 1 kHz (no leg moves 5 m/s)
//   following_error       = 10 mm + 5 m/s x (d + 1) T   the tracking error a slower or more delayed loop
//                                                     has with the gains derived for it (the sweep:
//                                                     up to 50 mm at 250 Hz with 3 cycles); a seized
//                                                     leg's error grows past any of them
//   following_time        = max(0.1 s, (50 + d) T)
//   oscillation_force     = min(2 kN, force limit)    a swing's amplitude (half its peak-to-peak);
//                                                     the limit only matters for a [limits] force
//                                                     below 2 kN (which cannot hold the platform)
//   oscillation_min_hz    = min(20 Hz, rate_hz / (10 (d + 1)))
//   oscillation_time      = 0.2 s
// What the monitors measure and why these figures: stewart/runtime/monitors.hpp.
struct WatchdogDefaults {
  double feedback_timeout;
  double feedback_jump;
  double following_error;
  double following_time;
  double oscillation_force;
  double oscillation_min_hz;
  double oscillation_time;
};

// force_limit: [limits] force, or the actuator's peak force when that is 0.
constexpr WatchdogDefaults watchdog_defaults(double rate_hz, int delay_cycles, double force_limit = 1e300) noexcept {
  const double period = 1.0 / rate_hz;
  const double d = static_cast<double>(delay_cycles);
  const auto max = [](double a, double b) { return a > b ? a : b; };
  const auto min = [](double a, double b) { return a < b ? a : b; };
  return WatchdogDefaults{
      .feedback_timeout = max(0.005, (d + 4.0) * period),
      .feedback_jump = 5.0 * period,
      .following_error = 0.010 + 5.0 * (d + 1) * period,
      .following_time = max(0.1, (50.0 + d) * period),
      .oscillation_force = min(2000.0, force_limit),
      .oscillation_min_hz = min(20.0, rate_hz / (10.0 * (d + 1.0))),
      .oscillation_time = 0.2,
  };
}

struct WatchdogConfig {
  // The defaults of a 1 kHz loop with a one-cycle delay (the file's defaults
  // of [loop] and [controller]); the loader derives them for other values.
  static constexpr WatchdogDefaults kDerived = watchdog_defaults(1000.0, 1);
  std::uint32_t overrun_consecutive = 5;  // this many overruns in a row -> fault
  double overrun_max_periods = 5.0;       // one cycle later than this many periods -> fault
  double feedback_timeout = kDerived.feedback_timeout;  // a leg's feedback older than this -> fault [s]
  double feedback_jump = kDerived.feedback_jump;        // position step larger than this in one cycle -> fault [m]
  double enable_timeout = 0.5;            // the drives must report "operation enabled" within this after an engage [s]
  double reference_timeout = 0.1;         // no setpoint for this long -> hold [s]
  double reference_park_after = 2.0;      // still none after this long -> park [s]
  // Following error: a leg's |dq| above following_error for longer than
  // following_time while the runtime drives the legs -> fault (monitors.hpp).
  double following_error = kDerived.following_error;  // [m]
  double following_time = kDerived.following_time;    // [s]
  // Oscillation: a leg's force swinging by >= 2 x oscillation_force, each
  // reversal within 1 / (2 oscillation_min_hz) of the last, for
  // oscillation_time (and at least 8 reversals) -> fault (monitors.hpp).
  double oscillation_force = kDerived.oscillation_force;    // [N]
  double oscillation_min_hz = kDerived.oscillation_min_hz;  // [Hz]
  double oscillation_time = kDerived.oscillation_time;      // [s]
  bool systemd = true;                    // sd_notify READY/WATCHDOG when NOTIFY_SOCKET is set
  std::string device;                     // Linux watchdog device (e.g. /dev/watchdog); empty = none
  double device_timeout = 1.0;            // keep-alive timeout to set on the device [s]
};

// How the platform moves on its own: engage (park -> neutral), park, safe stop.
struct MotionConfig {
  double engage_velocity = 0.1;      // [m/s] peak platform speed on the engage/park paths
  double engage_acceleration = 0.5;  // [m/s^2]
  double stop_deceleration = 5.0;    // [m/s^2 or rad/s^2] safe stop: all axes brought to rest together
  double settle_time = 0.5;          // time at rest before the slow descent to park [s]
};

struct ControllerConfig {
  std::string name = "proposed";
  // What the law feeds forward: "model", the platform's inverse dynamics of
  // the reference (control/step.hpp), or "decentralised", the law's own
  // per-leg feedforward (the paper's KM w + KC v + KG). The A-S law carries
  // its own model and takes "decentralised" only. Default:
  // control::default_feedforward(name), "model" for "proposed".
  std::string feedforward = "model";
  // Control cycles from a measurement to the cycle that uses it; default the
  // backend's (config::FeedbackTraits): 1 over CAN (a drive's answer to the
  // SYNC of the cycle before), [sim.sensor] latency_cycles on the sim backend. The default law's gains are derived
  // for it; the runtime compares each sample with the reference of the
  // sample's own instant whatever it is (from its time stamp).
  int feedback_delay_cycles = 1;
  static constexpr int kMaxFeedbackDelayCycles = 16;
  // Coulomb friction feed-forward, added to every law's force: F tanh(v / v_s)
  // of each leg's reference velocity v. F is the legs' identified Coulomb
  // friction [N] (0 = none, the default); v_s smooths the sign [m/s].
  double friction_compensation = 0.0;
  double friction_velocity = 2e-3;
  // Adaptation of that estimate while tracking, per leg: dF/dt = rate * e *
  // tanh(v / v_s) with e the leg's tracking error [N/(m s)], F kept in
  // [0, friction_max] [N]; rate 0 = F stays friction_compensation.
  double friction_adaptation = 2.0;
  double friction_max = 1000.0;
  // The payload identified on line (control/payload.hpp): the least
  // squares' memory [s]; 0 = the platform mass of [platform], not identified.
  double payload_forgetting_time = 30.0;
  // Where what the identification found is kept across runs
  // (identification_record.hpp; "" = not kept), and the change since the
  // last run that stewartd reports at exit (a fraction).
  std::string identification_record;
  double identification_change = 0.1;
  // [controller.tuning]: what the default law's gains are derived for
  // (stewart/control/tuning.hpp); the gains [controller.proposed] gives
  // override the derived ones key by key.
  struct Tuning {
    double torque_lag = 0.5e-3;      // the drive's force rise, first-order time constant [s]
    double payload_min = 0.8;        // platform mass and inertia factors the gains must hold for
    double payload_max = 1.6;
    double gain_margin_db = 6.0;     // both ways
    double phase_margin_deg = 35.0;
    double velocity_noise = 0.0;     // [m/s RMS] of a velocity sample; 0 = the backend's (the sim sensor's; none on CAN)
  } tuning;
  // How the default law's gains were derived (for --check-config).
  std::string derivation = control::proposed_default_tuning().summary;
  control::ControllerGains gains = control::default_gains("proposed");
};

struct LogConfig {
  std::string path;                  // CSV log; empty = no log
  std::uint32_t ring_capacity = 65536;  // records (power of two)
  std::uint32_t every = 1;           // log every Nth cycle
};

struct RuntimeConfig {
  std::string source;                // the file it came from
  PlatformDescription platform;
  std::string backend = "sim";       // [backend] type: the backend section that runs
  config::FeedbackTraits feedback;   // that backend's (what the default law's gains are derived for)
  LoopConfig loop;
  RealtimeConfig realtime;
  LimitsConfig limits;
  WatchdogConfig watchdog;
  MotionConfig motion;
  ControllerConfig controller;
  LogConfig log;
  HostConfig host;  // [host]
  cueing::WashoutConfig washout;  // [washout]: the on-board washout of a host's MDA frames
  SafetyConfig safety;            // [safety]: the base's safety inputs and outputs (safety.hpp)
};

}  // namespace stewart::runtime
