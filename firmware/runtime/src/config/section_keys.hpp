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

inline const Key<RealtimeConfig> kRealtime[] = {
    {"enable", &RealtimeConfig::enable, {}, 0, 0, "", "try mlockall, prefaulting, SCHED_FIFO and pinning"},
    {"required", &RealtimeConfig::required, {}, 0, 0, "", "fail to start when any of them cannot be had"},
    {"priority", &RealtimeConfig::priority, {}, 1, 99, "", "SCHED_FIFO priority of the loop thread"},
    {"cpu", &RealtimeConfig::cpu, {}, -1, kMaxCpu, "", "CPU the loop thread is pinned to; -1 = no pinning"},
    {"prefault_stack_kib", &RealtimeConfig::prefault_stack_kib, {}, 0, kMaxPrefaultKib, "[KiB]", "stack touched at start"},
    {"prefault_heap_kib", &RealtimeConfig::prefault_heap_kib, {}, 0, kMaxPrefaultKib, "[KiB]", "heap touched at start"},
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
