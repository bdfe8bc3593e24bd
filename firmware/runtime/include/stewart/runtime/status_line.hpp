// The operator's one-line status on a terminal:
//   "ENGAGED t=12.3s max|dq|=0.42mm cycle=4.7us overruns=0 fault=none"
// and, once a command was refused, the newest refusal and the count:
//   "... fault=operator-stop refused=engage:fault-latched(x2)"
// The loop publishes its values into a LoopStatus (a seqlock over atomics:
// never blocks, never allocates); a StatusLine thread, started only when its
// fd is a terminal, reads them once a period and rewrites the line with '\r'.
// max|dq| is the peak over the legs and over the cycles since the previous
// line, so a one-cycle spike is not missed between two prints; cycle= is the
// longest cycle's work over the same span.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "stewart/runtime/commands.hpp"
#include "stewart/runtime/faults.hpp"
#include "stewart/runtime/log_record.hpp"

namespace stewart::runtime {

struct StatusSnapshot {
  State state = State::kBoot;
  double t = 0.0;            // loop time [s]
  double max_abs_dq = 0.0;   // max over legs of |q_ref - q| [m]
  std::uint32_t overruns = 0;
  double cycle_us = 0.0;     // the cycle's work [us] (published: the peak since the last line)
  Fault fault = Fault::kNone;
  std::uint32_t refusals = 0;
  CommandRefusal refusal = CommandRefusal::kNone;
  OperatorCommand refused_command = OperatorCommand::kNone;
  std::uint32_t safety_open = 0;  // [safety] inputs reading open (bit i: input i)
};

// Writes the line (no '\r', no newline) into out, truncated to fit, always
// NUL-terminated when out is not empty; returns its length. Allocation-free.
// `input_names`: the [safety] inputs' names; with an input open the line ends
// "safety=NAME:open" (and "+N" when more are open).
std::size_t format_status_line(const StatusSnapshot& s, std::span<char> out,
                               std::span<const std::string> input_names = {}) noexcept;
std::string format_status_line(const StatusSnapshot& s, std::span<const std::string> input_names = {});

// One writer (the loop), any number of readers.
class LoopStatus {
 public:
  // Loop side: s.max_abs_dq is this cycle's value; the published one is the
  // peak since the last restart_peak().
  void publish(const StatusSnapshot& s) noexcept;
  // Reader side: a consistent snapshot of one publish().
  StatusSnapshot read() const noexcept;
  // Reader side: the next publish() starts a new peak.
  void restart_peak() noexcept { restart_.store(true, std::memory_order_relaxed); }

 private:
  std::atomic<std::uint32_t> seq_{0};  // odd while publish() is writing
  std::atomic<std::uint8_t> state_{0};
  std::atomic<std::uint8_t> fault_{0};
  std::atomic<std::uint32_t> overruns_{0};
  std::atomic<std::uint32_t> refusals_{0};
  std::atomic<std::uint8_t> refusal_{0};
  std::atomic<std::uint8_t> refused_command_{0};
  std::atomic<std::uint32_t> safety_open_{0};
  std::atomic<double> t_{0.0};
  std::atomic<double> peak_{0.0};
  std::atomic<double> cycle_peak_{0.0};
  std::atomic<bool> restart_{false};
  double writer_peak_ = 0.0;  // loop thread only
  double writer_cycle_peak_ = 0.0;
};

class StatusLine {
 public:
  explicit StatusLine(LoopStatus& status, int fd = STDERR_FILENO, double period = 1.0,
                      std::vector<std::string> input_names = {})
      : status_(status), fd_(fd), period_(period), names_(std::move(input_names)) {}
  ~StatusLine() { stop(); }
  StatusLine(const StatusLine&) = delete;
  StatusLine& operator=(const StatusLine&) = delete;

  // Starts the printing thread when isatty(fd); returns whether it runs.
  bool start();
  // Stops the thread; ends the line with a newline if one was printed.
  void stop() noexcept;

 private:
  void run();

  LoopStatus& status_;
  int fd_;
  double period_;  // [s]
  std::vector<std::string> names_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

}  // namespace stewart::runtime
