// Real-time set-up of the process, done once at start-up before any drive is
// enabled (after ArduPilot's AP_HAL_Linux/Scheduler.cpp: a fixed sequence that
// fails loudly). Steps, in order:
//   mlockall        lock every present and future page (no page faults later)
//   prefault-stack  touch N KiB of the calling thread's stack
//   prefault-heap   malloc + touch + free N KiB with trimming and mmap
//                   disabled, so the pages stay in the process's heap
//   sched-fifo      SCHED_FIFO at the configured priority (calling thread)
//   affinity        pin the calling thread to one CPU
// Call it from the thread that will run the control loop: the scheduling and
// affinity steps apply to the calling thread only.
#pragma once

#include <string>
#include <vector>

#include "stewart/runtime/config.hpp"

namespace stewart::runtime {

struct RealtimeStep {
  std::string name;    // "mlockall", "prefault-stack", "prefault-heap", "sched-fifo", "affinity"
  bool ok = false;
  std::string detail;  // what was done, or the errno text and a hint what to change
};

struct RealtimeReport {
  bool enabled = false;       // config.enable: false = nothing was attempted
  bool required = false;      // config.required
  bool preempt_rt = false;    // the running kernel is PREEMPT_RT
  std::string kernel;         // e.g. "6.1.0-18-rt-amd64 #1 SMP PREEMPT_RT ..." and how it was told
  std::vector<RealtimeStep> steps;  // every step attempted, in order
  // Lines for the caller to print (stderr or the log): one per failed step when
  // not required, plus a note when the kernel is not PREEMPT_RT.
  std::vector<std::string> warnings;
  // required && a step failed: the process must not start. error names every
  // failed step; warnings stays empty then.
  bool fatal = false;
  std::string error;

  bool all_ok() const noexcept;     // every attempted step succeeded
  // One line per step ("realtime: sched-fifo ok: SCHED_FIFO priority 80") and
  // the kernel line, for a start-up banner.
  std::vector<std::string> summary() const;
};

// Applies config (see the steps above). enable=false returns at once with
// enabled=false and changes nothing. Every step is attempted even after one
// fails, so a single run tells the operator everything that is missing.
RealtimeReport apply_realtime(const RealtimeConfig& config);

// Whether the running kernel is PREEMPT_RT: /sys/kernel/realtime reads 1 on
// such kernels; otherwise uname's version string is checked for PREEMPT_RT.
// description (may be null) gets the release, version and which source said so.
bool kernel_is_preempt_rt(std::string* description);

}  // namespace stewart::runtime
