// apply_realtime: disabled does nothing; each step really happens when it is
// permitted; a refused step is a warning, or with required=true a fatal error
// that names the step.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "stewart/runtime/realtime.hpp"

namespace {

using stewart::runtime::apply_realtime;
using stewart::runtime::RealtimeConfig;
using stewart::runtime::RealtimeReport;

long vm_locked_kib() {
  std::ifstream f("/proc/self/status");
  std::string key;
  while (f >> key) {
    if (key == "VmLck:") {
      long v = 0;
      f >> v;
      return v;
    }
    f.ignore(4096, '\n');
  }
  return -1;
}

int policy_now() {
  int policy = -1;
  sched_param p{};
  pthread_getschedparam(pthread_self(), &policy, &p);
  return policy;
}

bool fifo_permitted(int priority) {
  int old_policy = 0;
  sched_param old{};
  pthread_getschedparam(pthread_self(), &old_policy, &old);
  sched_param p{};
  p.sched_priority = priority;
  const bool ok = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  pthread_setschedparam(pthread_self(), old_policy, &old);
  return ok;
}

// Puts the process back as it was, so one test does not leak real-time
// settings into the next when they share a process.
class Realtime : public ::testing::Test {
 protected:
  void SetUp() override {
    pthread_getschedparam(pthread_self(), &policy_, &param_);
    CPU_ZERO(&cpus_);
    pthread_getaffinity_np(pthread_self(), sizeof cpus_, &cpus_);
  }
  void TearDown() override {
    munlockall();
    pthread_setschedparam(pthread_self(), policy_, &param_);
    pthread_setaffinity_np(pthread_self(), sizeof cpus_, &cpus_);
  }
  static RealtimeConfig small(bool required) {
    RealtimeConfig c;
    c.enable = true;
    c.required = required;
    c.priority = 1;
    c.cpu = -1;
    c.prefault_stack_kib = 64;
    c.prefault_heap_kib = 256;
    return c;
  }
  int policy_ = 0;
  sched_param param_{};
  cpu_set_t cpus_{};
};

TEST_F(Realtime, DisabledChangesNothing) {
  RealtimeConfig c = small(true);
  c.enable = false;
  c.priority = 99;
  c.cpu = 0;
  const long locked_before = vm_locked_kib();
  const int policy_before = policy_now();
  const RealtimeReport r = apply_realtime(c);
  EXPECT_FALSE(r.enabled);
  EXPECT_TRUE(r.steps.empty());
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_FALSE(r.fatal);
  EXPECT_EQ(vm_locked_kib(), locked_before);
  EXPECT_EQ(policy_now(), policy_before);
  cpu_set_t now;
  CPU_ZERO(&now);
  pthread_getaffinity_np(pthread_self(), sizeof now, &now);
  EXPECT_TRUE(CPU_EQUAL(&now, &cpus_));
  EXPECT_FALSE(r.kernel.empty());
}

TEST_F(Realtime, AppliesEveryStepWhenPermitted) {
  if (!fifo_permitted(1)) GTEST_SKIP() << "SCHED_FIFO not permitted for this user";
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer replaces glibc's malloc, so mallopt (heap prefault) is refused; the native build runs this";
#endif
  RealtimeConfig c = small(true);
  c.cpu = 0;
  const RealtimeReport r = apply_realtime(c);
  ASSERT_FALSE(r.fatal) << r.error;
  ASSERT_EQ(r.steps.size(), 5U);
  for (const auto& s : r.steps) EXPECT_TRUE(s.ok) << s.name << ": " << s.detail;
  EXPECT_TRUE(r.all_ok());
  EXPECT_EQ(policy_now(), SCHED_FIFO);
  EXPECT_GT(vm_locked_kib(), 256);  // at least the prefaulted heap is locked
  cpu_set_t now;
  CPU_ZERO(&now);
  pthread_getaffinity_np(pthread_self(), sizeof now, &now);
  EXPECT_EQ(CPU_COUNT(&now), 1);
  EXPECT_TRUE(CPU_ISSET(0, &now));
  EXPECT_EQ(r.summary().size(), r.steps.size() + 1);
}

TEST_F(Realtime, CpuBeyondTheMachineIsFatalWhenRequired) {
  RealtimeConfig c = small(true);
  c.cpu = static_cast<int>(sysconf(_SC_NPROCESSORS_CONF)) + 3;
  const RealtimeReport r = apply_realtime(c);
  EXPECT_TRUE(r.fatal);
  EXPECT_NE(r.error.find("affinity: "), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("CPU " + std::to_string(c.cpu)), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("CPUs online"), std::string::npos) << r.error;
  EXPECT_TRUE(r.warnings.empty());
}

TEST_F(Realtime, RefusedStepIsOnlyAWarningWhenNotRequired) {
  RealtimeConfig c = small(false);
  c.cpu = static_cast<int>(sysconf(_SC_NPROCESSORS_CONF)) + 3;
  const RealtimeReport r = apply_realtime(c);
  EXPECT_FALSE(r.fatal);
  EXPECT_TRUE(r.error.empty());
  bool named = false;
  for (const auto& w : r.warnings) named = named || w.find("realtime affinity not applied") != std::string::npos;
  EXPECT_TRUE(named);
  EXPECT_FALSE(r.all_ok());
}

TEST_F(Realtime, PriorityOutsideTheRangeIsFatalWhenRequired) {
  for (const int prio : {0, 100, -5}) {
    RealtimeConfig c = small(true);
    c.priority = prio;
    const RealtimeReport r = apply_realtime(c);
    EXPECT_TRUE(r.fatal) << prio;
    EXPECT_NE(r.error.find("sched-fifo: priority " + std::to_string(prio) + " is outside"), std::string::npos)
        << r.error;
    munlockall();
  }
}

// Priority 99 without the right to it. As root, the child drops to the
// 'nobody' user (no CAP_SYS_NICE, rtprio limit inherited) to be refused.
TEST_F(Realtime, RefusedPriorityIsFatalWithAHint) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    if (geteuid() == 0 && setuid(65534) != 0) _exit(3);
    if (fifo_permitted(99)) _exit(4);
    RealtimeConfig c = small(true);
    c.priority = 99;
    const RealtimeReport r = apply_realtime(c);
    const std::string out = (r.fatal ? "fatal\n" : "not-fatal\n") + r.error;
    [[maybe_unused]] auto n = write(fds[1], out.data(), out.size());
    _exit(0);
  }
  close(fds[1]);
  std::string got;
  char buf[512];
  ssize_t n = 0;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) got.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 4) GTEST_SKIP() << "this user may use SCHED_FIFO 99 (rtprio limit): nothing to refuse";
  ASSERT_EQ(WEXITSTATUS(status), 0) << "child could not drop privileges";
  EXPECT_EQ(got.rfind("fatal\n", 0), 0U) << got;
  EXPECT_NE(got.find("sched-fifo: SCHED_FIFO priority 99: Operation not permitted"), std::string::npos) << got;
  EXPECT_NE(got.find("CAP_SYS_NICE"), std::string::npos) << got;
  EXPECT_NE(got.find("LimitRTPRIO="), std::string::npos) << got;
}

TEST(RealtimeKernel, PreemptRtDetectionAgreesWithUname) {
  std::string desc;
  const bool rt = stewart::runtime::kernel_is_preempt_rt(&desc);
  std::ifstream sys("/sys/kernel/realtime");
  int flag = 0;
  const bool sys_says = static_cast<bool>(sys >> flag) && flag == 1;
  utsname u{};
  ASSERT_EQ(uname(&u), 0);
  const bool uname_says = std::string(u.version).find("PREEMPT_RT") != std::string::npos;
  EXPECT_EQ(rt, sys_says || uname_says) << desc;
}

}  // namespace
