// The fixed-size record the control loop writes once per cycle into the log
// ring (stewart/runtime/log_ring.hpp); a non-real-time thread turns records
// into CSV lines. Plain data: trivially copyable, no pointers, no strings.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

namespace stewart::runtime {

enum class State : std::uint8_t {
  kBoot,
  kParked,
  kEngaging,
  kEngaged,
  kParking,
  kSafeStop,
  kFaultHold,
  // Parked, the drives handed to the holding-brake test (stewartd,
  // [safety] brake_test_at_park): the loop's maintenance window (loop.hpp).
  kBrakeTest,
};
const char* to_string(State s) noexcept;

struct LogRecord {
  std::uint64_t sequence = 0;   // increments by one per record written; gaps = dropped records
  double t = 0.0;               // loop time [s] since start
  State state = State::kBoot;
  std::uint8_t fault = 0;       // Fault of the latched fault (0 = none)
  std::int8_t fault_leg = -1;
  std::uint32_t overruns = 0;   // cycles that finished after their next deadline, total so far (the loop's count)
  std::array<double, 6> pose{};      // X, Y, Z, alpha, beta, gamma (from FK of the measured legs)
  std::array<double, 6> pose_ref{};  // the (limited) reference pose
  std::array<double, 6> q{};         // measured leg lengths [m]
  std::array<double, 6> q_ref{};     // desired leg lengths of this cycle's instant [m]
  std::array<double, 6> qdot{};      // measured leg velocities [m/s]
  std::array<double, 6> dq{};        // the desired length of the instant q was measured (its time stamp) - q [m]
  std::array<double, 6> eps{};       // synchronisation errors [m]
  std::array<double, 6> tau{};       // force sent to the drives [N]
  std::array<double, 6> kr{};        // adaptive gains (the proposed law; zero otherwise)
  std::array<double, 6> dg{};
  std::array<double, 6> bias{};
  double cycle_us = 0.0;             // the work of this cycle [µs], on CLOCK_MONOTONIC also when loop time is simulated
  // Operator commands refused so far, and the newest refusal (commands.hpp):
  // CommandRefusal, OperatorCommand, the leg (-1: none), a code.
  std::uint32_t refusals = 0;
  std::uint8_t refusal = 0;
  std::uint8_t refused_command = 0;
  std::int8_t refusal_leg = -1;
  std::uint32_t refusal_code = 0;
  // The safety lines ([safety]): bit i set, input i reads open (debounced);
  // not confirmed by its source; output i's role is on.
  std::uint32_t safety_open = 0;
  std::uint32_t safety_unknown = 0;
  std::uint32_t safety_outputs = 0;
};
static_assert(std::is_trivially_copyable_v<LogRecord>);

}  // namespace stewart::runtime
