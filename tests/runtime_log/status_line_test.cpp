// The status line: its text, the seqlock's peak window, and the printer on a
// real pseudo-terminal (and its refusal to print to a pipe).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include "stewart/runtime/status_line.hpp"

namespace stewart::runtime {
namespace {

TEST(StatusLine, FormatsStateTimeErrorOverrunsFault) {
  StatusSnapshot s;
  s.state = State::kEngaged;
  s.t = 12.34;
  s.max_abs_dq = 0.00042;
  s.overruns = 3;
  s.cycle_us = 4.66;
  s.fault = Fault::kNone;
  EXPECT_EQ(format_status_line(s), "ENGAGED t=12.3s max|dq|=0.42mm cycle=4.7us overruns=3 fault=none");
  s.state = State::kSafeStop;
  s.fault = Fault::kFeedbackStale;
  s.t = 0.0;
  s.max_abs_dq = 0.0125;
  EXPECT_EQ(format_status_line(s), "SAFE_STOP t=0.0s max|dq|=12.50mm cycle=4.7us overruns=3 fault=feedback-stale");
  s.refusals = 2;
  s.refused_command = OperatorCommand::kEngage;
  s.refusal = CommandRefusal::kFaultLatched;
  EXPECT_EQ(format_status_line(s),
            "SAFE_STOP t=0.0s max|dq|=12.50mm cycle=4.7us overruns=3 fault=feedback-stale refused=engage:fault-latched(x2)");
}

TEST(StatusLine, TheCycleTimeIsThePeakSinceTheLastLine) {
  LoopStatus st;
  StatusSnapshot s;
  for (const double us : {3.0, 41.5, 5.0}) {
    s.cycle_us = us;
    st.publish(s);
  }
  EXPECT_DOUBLE_EQ(st.read().cycle_us, 41.5);
  st.restart_peak();
  s.cycle_us = 4.0;
  st.publish(s);
  EXPECT_DOUBLE_EQ(st.read().cycle_us, 4.0);
}

TEST(StatusLine, FormatTruncatesToTheBuffer) {
  char buf[8];
  StatusSnapshot s;
  EXPECT_EQ(format_status_line(s, buf), 7u);
  EXPECT_EQ(std::string(buf), "BOOT t=");
}

TEST(LoopStatus, PeakHoldsUntilRestarted) {
  LoopStatus st;
  StatusSnapshot s;
  s.state = State::kEngaged;
  s.max_abs_dq = 0.003;
  st.publish(s);
  s.max_abs_dq = 0.001;
  s.t = 1.0;
  st.publish(s);
  StatusSnapshot r = st.read();
  EXPECT_EQ(r.max_abs_dq, 0.003);
  EXPECT_EQ(r.t, 1.0);
  EXPECT_EQ(r.state, State::kEngaged);
  st.restart_peak();
  s.max_abs_dq = 0.002;
  st.publish(s);
  EXPECT_EQ(st.read().max_abs_dq, 0.002);
}

TEST(LoopStatus, ReaderSeesConsistentSnapshots) {
  // The writer keeps t == overruns; a torn read would break it.
  LoopStatus st;
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    StatusSnapshot s;
    for (std::uint32_t i = 0; !stop.load(std::memory_order_relaxed); ++i) {
      s.t = i;
      s.overruns = i;
      s.max_abs_dq = i;
      st.publish(s);
    }
  });
  for (int k = 0; k < 20000; ++k) {
    const StatusSnapshot r = st.read();
    ASSERT_EQ(r.t, static_cast<double>(r.overruns));
  }
  stop.store(true);
  writer.join();
}

TEST(StatusLine, DoesNotStartOnAPipe) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  LoopStatus st;
  StatusLine line(st, fds[1], 0.01);
  EXPECT_FALSE(line.start());
  line.stop();
  ::close(fds[0]);
  ::close(fds[1]);
}

TEST(StatusLine, PrintsOnATerminalWithCarriageReturnAndFinalNewline) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const int slave = ::open(::ptsname(master), O_RDWR | O_NOCTTY);
  ASSERT_GE(slave, 0);
  ASSERT_EQ(::isatty(slave), 1);

  LoopStatus st;
  StatusSnapshot s;
  s.state = State::kParked;
  s.t = 2.5;
  st.publish(s);
  StatusLine line(st, slave, 0.02);
  ASSERT_TRUE(line.start());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  line.stop();

  std::string out;
  ::fcntl(master, F_SETFL, O_NONBLOCK);
  char buf[4096];
  for (ssize_t n; (n = ::read(master, buf, sizeof buf)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  EXPECT_NE(out.find("\rPARKED t=2.5s max|dq|=0.00mm cycle=0.0us overruns=0 fault=none"), std::string::npos) << out;
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.back(), '\n');
  ::close(slave);
  ::close(master);
}

}  // namespace
}  // namespace stewart::runtime
