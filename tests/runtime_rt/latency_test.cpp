// measure_latency: the bare absolute-deadline loop gives ordered, plausible
// figures, really takes cycles/rate seconds, and rejects bad arguments.
#include <gtest/gtest.h>

#include <regex>

#include "stewart/runtime/latency.hpp"
#include "stewart/runtime/monotonic.hpp"

namespace {

using stewart::runtime::format_latency;
using stewart::runtime::measure_latency;

TEST(Latency, PlausibleStatsAt1kHz) {
  const std::int64_t t0 = stewart::monotonic_ns();
  const auto s = measure_latency(1000.0, 200, 0);
  const std::int64_t elapsed = stewart::monotonic_ns() - t0;
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_EQ(s.cycles, 200U);
  EXPECT_GE(s.min_us, 0.0);
  EXPECT_LE(s.min_us, s.avg_us);
  EXPECT_LE(s.avg_us, s.max_us);
  EXPECT_LE(s.min_us, s.p99_us);
  EXPECT_LE(s.p99_us, s.max_us);
  // Absolute deadlines: 200 periods of 1 ms, whatever the latency was.
  EXPECT_GE(elapsed, 200'000'000);
  EXPECT_LT(s.max_us, 1e6) << "a wake-up a second late: the loop is not sleeping on its deadlines";
  EXPECT_EQ(s.priority, 0);
}

TEST(Latency, FormatIsOneParsableLine) {
  const auto s = measure_latency(2000.0, 50, 0);
  ASSERT_TRUE(s.ok) << s.error;
  const std::string line = format_latency(s);
  EXPECT_TRUE(std::regex_match(line, std::regex(R"(latency_us min=\d+\.\d avg=\d+\.\d p99=\d+\.\d max=\d+\.\d)")))
      << line;
}

TEST(Latency, RejectsBadArguments) {
  for (const double rate : {0.0, -1.0, 1e9}) {
    const auto s = measure_latency(rate, 10, 0);
    EXPECT_FALSE(s.ok);
    EXPECT_NE(s.error.find("rate"), std::string::npos) << s.error;
    EXPECT_EQ(format_latency(s).rfind("latency_us error=rate", 0), 0U) << format_latency(s);
  }
  const auto s = measure_latency(1000.0, 0, 0);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.error.find("cycles 0"), std::string::npos) << s.error;
  const auto p = measure_latency(1000.0, 10, 150);
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("SCHED_FIFO priority 150"), std::string::npos) << p.error;
}

}  // namespace
