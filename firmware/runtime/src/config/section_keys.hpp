// The runtime's tables declared as key lists (stewart/config/section.hpp):
// config_loader.cpp reads them, describe.cpp writes them, documented_keys()
// hands them to the documentation check. Each key is spelled here only.
#pragma once

#include "stewart/config/section.hpp"
#include "stewart/runtime/config.hpp"

namespace stewart::runtime::keys {

constexpr std::int64_t kMaxCpu = 1023;
constexpr std::int64_t kMaxPrefaultKib = std::int64_t{1} << 22;  // 4 GiB

using config::Key;
using config::Range;

constexpr double kMinLoopRateHz = 100.0;
constexpr double kMaxLoopRateHz = 10000.0;

inline const Key<LoopConfig> kLoop[] = {
    {"rate_hz", &LoopConfig::rate_hz, Range::closed(kMinLoopRateHz, kMaxLoopRateHz), 0, 0, "[Hz]", "control rate"},
};

inline const Key<RealtimeConfig> kRealtime[] = {
    {"enable", &RealtimeConfig::enable, {}, 0, 0, "", "try mlockall, prefaulting, SCHED_FIFO and pinning"},
    {"required", &RealtimeConfig::required, {}, 0, 0, "", "fail to start when any of them cannot be had"},
    {"priority", &RealtimeConfig::priority, {}, 1, 99, "", "SCHED_FIFO priority of the loop thread"},
    {"cpu", &RealtimeConfig::cpu, {}, -1, kMaxCpu, "", "CPU the loop thread is pinned to; -1 = no pinning"},
    {"prefault_stack_kib", &RealtimeConfig::prefault_stack_kib, {}, 0, kMaxPrefaultKib, "[KiB]", "stack touched at start"},
    {"prefault_heap_kib", &RealtimeConfig::prefault_heap_kib, {}, 0, kMaxPrefaultKib, "[KiB]", "heap touched at start"},
};

// pose_max > pose_min per axis is checked by the reader.
inline const Key<LimitsConfig> kLimits[] = {
    {"force", &LimitsConfig::force, Range::non_negative(), 0, 0, "[N]", "|force| per leg; 0 = the actuator's peak"},
    {"pose_min", &LimitsConfig::pose_min, {}, 0, 0, "[m, rad]", "X, Y, Z [m], alpha, beta, gamma [rad]"},
    {"pose_max", &LimitsConfig::pose_max, {}, 0, 0, "[m, rad]", "each entry > the same entry of pose_min"},
    {.name = "velocity", .member = &LimitsConfig::velocity, .range = Range::positive(), .unit = "[m/s, rad/s]",
     .help = "per axis", .one_for_all = true},
    {.name = "acceleration", .member = &LimitsConfig::acceleration, .range = Range::positive(), .unit = "[m/s^2, rad/s^2]",
     .help = "per axis", .one_for_all = true},
    {.name = "jerk", .member = &LimitsConfig::jerk, .range = Range::positive(), .unit = "[m/s^3, rad/s^3]",
     .help = "per axis", .one_for_all = true},
};

// The derived keys' defaults follow [loop] rate_hz and [controller]
// feedback_delay_cycles (watchdog_defaults(), config.hpp): the reader fills
// them in once both are read. Checks between keys stay in the reader.
inline const Key<WatchdogConfig> kWatchdog[] = {
    {"overrun_consecutive", &WatchdogConfig::overrun_consecutive, {}, 1, 1000000, "", "overrun cycles in a row -> fault"},
    {"overrun_max_periods", &WatchdogConfig::overrun_max_periods, Range::at_least(1.0), 0, 0, "",
     "one cycle later than this many periods -> fault"},
    {.name = "feedback_timeout", .member = &WatchdogConfig::feedback_timeout, .range = Range::positive(), .unit = "[s]",
     .help = "a leg's feedback older -> fault", .derived = true},
    {.name = "feedback_jump", .member = &WatchdogConfig::feedback_jump, .range = Range::positive(), .unit = "[m]",
     .help = "a position step in one cycle -> fault", .derived = true},
    {"enable_timeout", &WatchdogConfig::enable_timeout, Range::left_open(0.0, 60.0), 0, 0, "[s]",
     "every drive in operation enabled this soon after an engage"},
    {"reference_timeout", &WatchdogConfig::reference_timeout, Range::positive(), 0, 0, "[s]", "no setpoint -> hold"},
    {"reference_park_after", &WatchdogConfig::reference_park_after, Range::positive(), 0, 0, "[s]", "still none -> park"},
    {.name = "following_error", .member = &WatchdogConfig::following_error, .range = Range::positive(), .unit = "[m]",
     .help = "a leg's |dq| above it ...", .derived = true},
    {.name = "following_time", .member = &WatchdogConfig::following_time, .range = Range::positive(), .unit = "[s]",
     .help = "... for longer -> fault", .derived = true},
    {.name = "oscillation_force", .member = &WatchdogConfig::oscillation_force, .range = Range::positive(), .unit = "[N]",
     .help = "half the swing counted", .derived = true},
    {.name = "oscillation_min_hz", .member = &WatchdogConfig::oscillation_min_hz, .range = Range::positive(), .unit = "[Hz]",
     .help = "the slowest counted", .derived = true},
    {.name = "oscillation_time", .member = &WatchdogConfig::oscillation_time, .range = Range::positive(), .unit = "[s]",
     .help = "how long the swings go on", .derived = true},
    {"systemd", &WatchdogConfig::systemd, {}, 0, 0, "", "sd_notify READY/WATCHDOG when NOTIFY_SOCKET is set"},
    {"device", &WatchdogConfig::device, {}, 0, 0, "", "Linux watchdog device; \"\" = none"},
    {"device_timeout", &WatchdogConfig::device_timeout, Range::positive(), 0, 0, "[s]", "keep-alive timeout set on the device"},
};

inline const Key<MotionConfig> kMotion[] = {
    {"engage_velocity", &MotionConfig::engage_velocity, Range::positive(), 0, 0, "[m/s]",
     "peak platform speed on the engage/park paths"},
    {"engage_acceleration", &MotionConfig::engage_acceleration, Range::positive(), 0, 0, "[m/s^2]", "on the engage/park paths"},
    {"stop_deceleration", &MotionConfig::stop_deceleration, Range::positive(), 0, 0, "[m/s^2, rad/s^2]",
     "safe stop: all axes brought to rest together"},
    {"settle_time", &MotionConfig::settle_time, Range::non_negative(), 0, 0, "[s]", "time at rest before the slow descent to park"},
};

// [log] ring_capacity is read apart (a power of two).
inline const Key<LogConfig> kLog[] = {
    {"path", &LogConfig::path, {}, 0, 0, "", "CSV log file; \"\" = no log"},
    {"every", &LogConfig::every, {}, 1, 1000000, "", "log every Nth control cycle"},
};

// [controller] but name (a choice of the laws) and the laws' tables.
// feedback_delay_cycles' default is the backend's: the reader sets it before
// read_keys().
inline const Key<ControllerConfig> kController[] = {
    {.name = "feedback_delay_cycles",
     .member = &ControllerConfig::feedback_delay_cycles,
     .min = 0,
     .max = ControllerConfig::kMaxFeedbackDelayCycles,
     .help = "control cycles from a measurement to the cycle that uses it",
     .derived = true},
    {"friction_compensation", &ControllerConfig::friction_compensation, Range::closed(0.0, 1e5), 0, 0, "[N]",
     "per leg: the legs' Coulomb friction fed forward; 0 = none"},
    {"friction_velocity", &ControllerConfig::friction_velocity, Range::left_open(0.0, 1.0), 0, 0, "[m/s]",
     "the velocity over which its sign is smoothed"},
    {"friction_adaptation", &ControllerConfig::friction_adaptation, Range::closed(0.0, 1e9), 0, 0, "[1/s]",
     "bandwidth of its online identification; 0 = off"},
    {"friction_max", &ControllerConfig::friction_max, Range::closed(0.0, 1e5), 0, 0, "[N]", "per leg: the identified friction's bound"},
    {"payload_forgetting_time", &ControllerConfig::payload_forgetting_time, Range::closed(0.0, 3600.0), 0, 0, "[s]",
     "memory of the payload's online identification; 0 = off"},
    {"identification_record", &ControllerConfig::identification_record, {}, 0, 0, "",
     "file the identified payload and friction are kept in across runs; \"\" = not kept"},
    {"identification_change", &ControllerConfig::identification_change, Range::closed(0.0, 10.0), 0, 0, "",
     "a change since the last run beyond this fraction is reported"},
};

using Tuning = ControllerConfig::Tuning;
inline const Key<Tuning> kTuning[] = {
    {"torque_lag", &Tuning::torque_lag, Range::closed(0.0, 0.1), 0, 0, "[s]", "the drives' force rise, first-order time constant"},
    {"payload_min", &Tuning::payload_min, Range::closed(0.1, 10.0), 0, 0, "", "platform mass and inertia factors the gains must hold for"},
    {"payload_max", &Tuning::payload_max, Range::closed(0.1, 10.0), 0, 0, "", "(the light end has the least margin)"},
    {"gain_margin_db", &Tuning::gain_margin_db, Range::closed(0.0, 20.0), 0, 0, "[dB]", "the loop gain may grow or fall this much"},
    {"phase_margin_deg", &Tuning::phase_margin_deg, Range::closed(0.0, 80.0), 0, 0, "[deg]", ""},
    {"velocity_noise", &Tuning::velocity_noise, Range::closed(0.0, 1.0), 0, 0, "[m/s RMS]",
     "of a velocity sample; caps the derivative gain; 0 = the backend's"},
};

}  // namespace stewart::runtime::keys
