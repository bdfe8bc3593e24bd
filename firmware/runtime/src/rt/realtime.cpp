// Process real-time set-up for stewartd (see realtime.hpp for the steps).
// Each failure says what the OS answered and what to change, because the
// operator meets these on a fresh board, not the developer.
#include "stewart/runtime/realtime.hpp"

#include <alloca.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace stewart::runtime {

namespace {

std::string errno_text(int err) { return std::string(std::strerror(err)) + " (errno " + std::to_string(err) + ")"; }

std::size_t page_size() {
  const long p = sysconf(_SC_PAGESIZE);
  return p > 0 ? static_cast<std::size_t>(p) : 4096U;
}

RealtimeStep step_mlockall() {
  RealtimeStep s{"mlockall", false, {}};
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    s.ok = true;
    s.detail = "all current and future pages locked";
    return s;
  }
  const int err = errno;
  s.detail = errno_text(err);
  if (err == EPERM || err == ENOMEM) {
    s.detail += ": needs CAP_IPC_LOCK or a memlock limit larger than the process "
                "(LimitMEMLOCK=infinity in the unit, or 'memlock unlimited' in /etc/security/limits.d)";
  }
  return s;
}

// Kept out of line so the alloca'd block is below the caller's frame and is
// released when it returns; the touched pages stay resident (mlockall).
[[gnu::noinline]] void touch_stack(std::size_t bytes, std::size_t page) {
  auto* p = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += page) p[i] = 0;
}

RealtimeStep step_prefault_stack(std::uint32_t kib) {
  RealtimeStep s{"prefault-stack", false, {}};
  const std::size_t bytes = static_cast<std::size_t>(kib) * 1024U;
  pthread_attr_t attr;
  std::size_t stack_size = 0;
  if (pthread_getattr_np(pthread_self(), &attr) == 0) {
    pthread_attr_getstacksize(&attr, &stack_size);
    pthread_attr_destroy(&attr);
  }
  // Keep a margin for the frames already on the stack and the ones below us.
  constexpr std::size_t kMargin = 64U * 1024U;
  if (stack_size != 0 && bytes + kMargin > stack_size) {
    s.detail = std::to_string(kib) + " KiB does not fit the thread's stack of " + std::to_string(stack_size / 1024U) +
               " KiB with a 64 KiB margin: lower [realtime] prefault_stack_kib, or raise the stack limit "
               "(ulimit -s, LimitSTACK= in the unit)";
    return s;
  }
  touch_stack(bytes, page_size());
  s.ok = true;
  s.detail = std::to_string(kib) + " KiB touched";
  return s;
}

RealtimeStep step_prefault_heap(std::uint32_t kib) {
  RealtimeStep s{"prefault-heap", false, {}};
  // Freed memory must stay in the heap (no trim back to the OS), and large
  // blocks must come from the heap, not from mmap which free() would unmap.
  if (mallopt(M_TRIM_THRESHOLD, -1) != 1 || mallopt(M_MMAP_MAX, 0) != 1) {
    s.detail = "mallopt(M_TRIM_THRESHOLD/M_MMAP_MAX) refused (not glibc malloc?)";
    return s;
  }
  const std::size_t bytes = static_cast<std::size_t>(kib) * 1024U;
  if (bytes == 0) {
    s.ok = true;
    s.detail = "0 KiB: nothing to do (trimming and mmap disabled)";
    return s;
  }
  auto* p = static_cast<volatile unsigned char*>(std::malloc(bytes));
  if (p == nullptr) {
    s.detail = errno_text(ENOMEM) + ": could not allocate " + std::to_string(kib) +
               " KiB: lower [realtime] prefault_heap_kib or raise the memlock limit (LimitMEMLOCK=infinity)";
    return s;
  }
  const std::size_t page = page_size();
  for (std::size_t i = 0; i < bytes; i += page) p[i] = 0;
  std::free(const_cast<unsigned char*>(p));
  s.ok = true;
  s.detail = std::to_string(kib) + " KiB touched and kept in the heap (trimming and mmap disabled)";
  return s;
}

RealtimeStep step_sched_fifo(int priority) {
  RealtimeStep s{"sched-fifo", false, {}};
  const int lo = sched_get_priority_min(SCHED_FIFO);
  const int hi = sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi) {
    s.detail = "priority " + std::to_string(priority) + " is outside SCHED_FIFO's " + std::to_string(lo) + ".." +
               std::to_string(hi) + ": set [realtime] priority in that range";
    return s;
  }
  sched_param param{};
  param.sched_priority = priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (err == 0) {
    s.ok = true;
    s.detail = "SCHED_FIFO priority " + std::to_string(priority);
    return s;
  }
  s.detail = "SCHED_FIFO priority " + std::to_string(priority) + ": " + errno_text(err);
  if (err == EPERM) {
    s.detail += ": needs CAP_SYS_NICE or an rtprio limit: see /etc/security/limits.d or LimitRTPRIO= in the unit "
                "(in a container or cgroup without real-time budget, cpu.rt_runtime_us must be > 0)";
  }
  return s;
}

RealtimeStep step_affinity(int cpu) {
  RealtimeStep s{"affinity", false, {}};
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  const std::string machine =
      "this machine has " + std::to_string(online) + " CPUs online (0.." + std::to_string(online - 1) + ")";
  if (cpu < 0 || cpu >= CPU_SETSIZE) {
    s.detail = "cpu " + std::to_string(cpu) + " is not a CPU index: " + machine;
    return s;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cpu), &set);
  const int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  if (err == 0) {
    s.ok = true;
    s.detail = "pinned to CPU " + std::to_string(cpu);
    return s;
  }
  s.detail = "CPU " + std::to_string(cpu) + ": " + errno_text(err);
  if (err == EINVAL) {
    s.detail += ": " + machine + ", and the CPU must be in the process's cpuset (CPUAffinity= in the unit, "
                "taskset, the cgroup's cpuset.cpus)";
  }
  return s;
}

}  // namespace

bool kernel_is_preempt_rt(std::string* description) {
  utsname u{};
  std::string uts = "unknown kernel";
  bool from_uname = false;
  if (uname(&u) == 0) {
    uts = std::string(u.release) + " " + u.version;
    from_uname = std::strstr(u.version, "PREEMPT_RT") != nullptr;
  }
  std::ifstream sys("/sys/kernel/realtime");
  int flag = 0;
  const bool have_sys = static_cast<bool>(sys >> flag);
  const bool rt = (have_sys && flag == 1) || from_uname;
  if (description != nullptr) {
    *description = uts + (have_sys ? " (/sys/kernel/realtime=" + std::to_string(flag) + ")"
                                   : " (no /sys/kernel/realtime; uname version checked)");
  }
  return rt;
}

bool RealtimeReport::all_ok() const noexcept {
  for (const auto& s : steps) {
    if (!s.ok) return false;
  }
  return true;
}

std::vector<std::string> RealtimeReport::summary() const {
  std::vector<std::string> out;
  out.push_back(std::string("realtime: kernel ") + kernel + (preempt_rt ? ": PREEMPT_RT" : ": not PREEMPT_RT"));
  if (!enabled) {
    out.emplace_back("realtime: disabled ([realtime] enable = false): no locking, prefault, SCHED_FIFO or pinning");
    return out;
  }
  for (const auto& s : steps) out.push_back("realtime: " + s.name + (s.ok ? " ok: " : " FAILED: ") + s.detail);
  return out;
}

RealtimeReport apply_realtime(const RealtimeConfig& config) {
  RealtimeReport r;
  r.enabled = config.enable;
  r.required = config.required;
  r.preempt_rt = kernel_is_preempt_rt(&r.kernel);
  if (!config.enable) return r;

  // Lock first so the prefaulted pages are pinned as they are touched.
  r.steps.push_back(step_mlockall());
  r.steps.push_back(step_prefault_stack(config.prefault_stack_kib));
  r.steps.push_back(step_prefault_heap(config.prefault_heap_kib));
  r.steps.push_back(step_sched_fifo(config.priority));
  if (config.cpu >= 0) r.steps.push_back(step_affinity(config.cpu));

  for (const auto& s : r.steps) {
    if (s.ok) continue;
    if (config.required) {
      r.fatal = true;
      r.error += (r.error.empty() ? "real-time set-up required ([realtime] required = true) but failed: " : "; ");
      r.error += s.name + ": " + s.detail;
    } else {
      r.warnings.push_back("realtime " + s.name + " not applied: " + s.detail);
    }
  }
  if (!r.preempt_rt && !r.fatal) {
    r.warnings.push_back("kernel " + r.kernel +
                         " is not PREEMPT_RT: expect wake-up latencies of tens to hundreds of us "
                         "(stewartd --measure-latency tells)");
  }
  return r;
}

}  // namespace stewart::runtime
