// The log writer against real files: header and row layout, everything pushed
// before stop() is in the file, the footer, periodic flushing, open errors,
// and a two-thread stress (a producer at full speed against the writer).
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "stewart/runtime/faults.hpp"
#include "stewart/runtime/log_ring.hpp"
#include "stewart/runtime/log_writer.hpp"
#include "stewart/runtime/commands.hpp"

namespace stewart::runtime {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("stewart_log_" + std::to_string(::getpid()) + "_" + name + ".csv"))
      .string();
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

// A record whose every value is derived from i, so a torn or mixed-up record
// shows in the file.
LogRecord record(std::uint64_t i) {
  LogRecord r;
  r.t = static_cast<double>(i) * 1e-3;
  r.state = State::kEngaged;
  r.overruns = static_cast<std::uint32_t>(i / 7);
  for (int k = 0; k < 6; ++k) {
    r.pose[k] = 0.001 * static_cast<double>(k);
    r.q[k] = 1.5 + 1e-6 * static_cast<double>(i);
    r.bias[k] = -static_cast<double>(k);
  }
  r.cycle_us = static_cast<double>(i);
  return r;
}

struct Footer {
  std::uint64_t records = 0, dropped = 0;
  bool ok = false;
};
Footer parse_footer(const std::string& line) {
  Footer f;
  unsigned long long r = 0, d = 0;
  f.ok = std::sscanf(line.c_str(), "# records=%llu dropped=%llu", &r, &d) == 2;
  f.records = r;
  f.dropped = d;
  return f;
}

TEST(LogWriter, HeaderHasTheDocumentedColumns) {
  const auto cols = split(log_csv_header());
  ASSERT_EQ(cols.size(), 6u + 12u + 9u * 6u + 6u);
  EXPECT_EQ(cols[0], "seq");
  EXPECT_EQ(cols[2], "state");
  EXPECT_EQ(cols[6], "X");
  EXPECT_EQ(cols[11], "gamma");
  EXPECT_EQ(cols[12], "Xd");
  EXPECT_EQ(cols[17], "gammad");
  EXPECT_EQ(cols[18], "q1");
  EXPECT_EQ(cols[24], "qd1");
  EXPECT_EQ(cols[30], "qdot1");
  EXPECT_EQ(cols[36], "dq1");
  EXPECT_EQ(cols[42], "eps1");
  EXPECT_EQ(cols[48], "tau1");
  EXPECT_EQ(cols[54], "Kr1");
  EXPECT_EQ(cols[60], "DG1");
  EXPECT_EQ(cols[66], "KG1");
  EXPECT_EQ(cols[71], "KG6");
  EXPECT_EQ(cols[72], "cycle_us");
  EXPECT_EQ(cols[73], "refusals");
  EXPECT_EQ(cols[74], "refusal");
  EXPECT_EQ(cols[75], "safety_open");
  EXPECT_EQ(cols.back(), "safety_outputs");
}

TEST(LogWriter, RowMatchesHeaderAndRoundTrips) {
  LogRecord r = record(42);
  r.sequence = 17;
  r.state = State::kFaultHold;
  r.fault = static_cast<std::uint8_t>(Fault::kDriveFault);
  r.fault_leg = 3;
  r.dq[5] = 1.0 / 3.0;
  r.tau[0] = -1234.5678e3;
  r.refusals = 2;
  r.refused_command = static_cast<std::uint8_t>(OperatorCommand::kEngage);
  r.refusal = static_cast<std::uint8_t>(CommandRefusal::kFaultLatched);
  char buf[kLogRowMaxChars];
  const std::size_t n = format_log_row(r, buf);
  ASSERT_GT(n, 0u);
  ASSERT_EQ(buf[n - 1], '\n');
  const auto f = split(std::string(buf, n - 1));
  ASSERT_EQ(f.size(), split(log_csv_header()).size());
  EXPECT_EQ(f[0], "17");
  EXPECT_EQ(std::stod(f[1]), r.t);
  EXPECT_EQ(f[2], "FAULT_HOLD");
  EXPECT_EQ(f[3], "drive-fault");
  EXPECT_EQ(f[4], "3");
  EXPECT_EQ(f[5], "6");
  EXPECT_EQ(std::stod(f[41]), 1.0 / 3.0);  // dq6: shortest round-trip, exact
  EXPECT_EQ(std::stod(f[48]), -1234.5678e3);
  EXPECT_EQ(std::stod(f[72]), 42.0);
  EXPECT_EQ(f[73], "2");
  EXPECT_EQ(f[74], "engage:fault-latched");
  r.refusals = 0;
  const std::size_t m = format_log_row(r, buf);
  EXPECT_EQ(split(std::string(buf, m - 1))[74], "none") << "no command refused yet";
}

TEST(LogWriter, RowTooLongForBufferGivesZero) {
  char small[64];
  EXPECT_EQ(format_log_row(record(1), small), 0u);
}

TEST(LogWriter, OpenErrorNamesThePathAndTheReason) {
  LogRing ring(8);
  LogWriter w(ring);
  const std::string path = "/nonexistent-stewart-dir/sub/log.csv";
  const std::string err = w.open(path);
  EXPECT_NE(err.find(path), std::string::npos) << err;
  EXPECT_NE(err.find(std::strerror(ENOENT)), std::string::npos) << err;
  EXPECT_FALSE(w.is_open());
  const LogSummary s = w.stop();
  EXPECT_EQ(s.records, 0u);
}

TEST(LogWriter, FullDiskAtOpenIsReported) {
  LogRing ring(8);
  LogWriter w(ring);
  const std::string err = w.open("/dev/full");
  EXPECT_NE(err.find("/dev/full"), std::string::npos) << err;
  EXPECT_NE(err.find(std::strerror(ENOSPC)), std::string::npos) << err;
  EXPECT_FALSE(w.is_open());
}

TEST(LogWriter, OpenCanBeRetriedAfterAnError) {
  LogRing ring(8);
  LogWriter w(ring);
  EXPECT_NE(w.open("/nonexistent-stewart-dir/log.csv"), "");
  w.stop();
  const std::string path = temp_path("retry");
  EXPECT_EQ(w.open(path), "");
  ring.try_push(record(0));
  EXPECT_EQ(w.stop().records, 1u);
  std::filesystem::remove(path);
}

TEST(LogWriter, SecondOpenIsRefused) {
  LogRing ring(8);
  LogWriter w(ring);
  const std::string path = temp_path("second");
  ASSERT_EQ(w.open(path), "");
  EXPECT_NE(w.open(path), "");
  w.stop();
  std::filesystem::remove(path);
}

TEST(LogWriter, StopWritesEverythingPushedAndTheFooter) {
  const std::string path = temp_path("stop");
  LogRing ring(4096);
  // A long idle sleep: stop() must not depend on the writer having woken up.
  LogWriterOptions opt;
  opt.idle_sleep = 0.5;
  LogWriter w(ring, opt);
  ASSERT_EQ(w.open(path), "");
  for (std::uint64_t i = 0; i < 3000; ++i) ASSERT_TRUE(ring.try_push(record(i)));
  const LogSummary s = w.stop();
  EXPECT_EQ(s.records, 3000u);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.error, "");
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 3000u + 2u);
  EXPECT_EQ(lines.front(), log_csv_header());
  for (std::uint64_t i = 0; i < 3000; ++i) {
    const auto f = split(lines[i + 1]);
    ASSERT_EQ(f[0], std::to_string(i));
    ASSERT_EQ(std::stod(f[72]), static_cast<double>(i));
  }
  const Footer foot = parse_footer(lines.back());
  ASSERT_TRUE(foot.ok) << lines.back();
  EXPECT_EQ(foot.records, 3000u);
  EXPECT_EQ(foot.dropped, 0u);
  EXPECT_EQ(w.stop().records, 3000u);  // idempotent
  std::filesystem::remove(path);
}

TEST(LogWriter, DropsAreInTheFooterAndShowAsGaps) {
  const std::string path = temp_path("drops");
  LogRing ring(16);
  LogWriter w(ring);
  // Fill before the writer runs, so drops are certain.
  for (std::uint64_t i = 0; i < 40; ++i) ring.try_push(record(i));
  ASSERT_EQ(w.open(path), "");
  const LogSummary s = w.stop();
  EXPECT_EQ(s.records, 16u);
  EXPECT_EQ(s.dropped, 24u);
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 18u);
  EXPECT_EQ(split(lines[16])[0], "15");
  const Footer foot = parse_footer(lines.back());
  EXPECT_TRUE(foot.ok);
  EXPECT_EQ(foot.dropped, 24u);
}

TEST(LogWriter, RowsReachTheFileWithinTheFlushPeriod) {
  const std::string path = temp_path("flush");
  LogRing ring(256);
  LogWriterOptions opt;
  opt.flush_period = 0.05;
  LogWriter w(ring, opt);
  ASSERT_EQ(w.open(path), "");
  for (std::uint64_t i = 0; i < 100; ++i) ring.try_push(record(i));
  // Without stop(): what a crash now would leave behind.
  std::size_t lines = 0;
  for (int k = 0; k < 100 && lines < 101; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    lines = read_lines(path).size();
  }
  EXPECT_EQ(lines, 101u);
  w.stop();
  std::filesystem::remove(path);
}

TEST(LogWriter, DestructorCompletesTheFile) {
  const std::string path = temp_path("dtor");
  {
    LogRing ring(64);
    LogWriter w(ring);
    ASSERT_EQ(w.open(path), "");
    for (std::uint64_t i = 0; i < 10; ++i) ring.try_push(record(i));
  }
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 12u);
  EXPECT_TRUE(parse_footer(lines.back()).ok);
  std::filesystem::remove(path);
}

// Checks a finished stress file: header, strictly increasing sequence numbers
// (so each at most once), each row's payload matches its sequence, and the
// footer equals the rows and the ring's counts.
void check_stress_file(const std::string& path, std::uint64_t total, const LogSummary& s, const LogRing& ring) {
  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  ASSERT_EQ(line, log_csv_header());
  std::uint64_t rows = 0;
  std::int64_t last = -1;
  std::string footer;
  while (std::getline(in, line)) {
    if (line.rfind('#', 0) == 0) {
      footer = line;
      ASSERT_FALSE(std::getline(in, line)) << "text after the footer";
      break;
    }
    const auto f = split(line);
    ASSERT_EQ(f.size(), 78u) << line;
    const std::uint64_t seq = std::stoull(f[0]);
    ASSERT_GT(static_cast<std::int64_t>(seq), last) << "order or duplicate at row " << rows;
    ASSERT_LT(seq, total);
    ASSERT_EQ(std::stod(f[72]), static_cast<double>(seq)) << "torn record at seq " << seq;
    last = static_cast<std::int64_t>(seq);
    ++rows;
  }
  const Footer foot = parse_footer(footer);
  ASSERT_TRUE(foot.ok) << "missing footer: '" << footer << "'";
  EXPECT_EQ(foot.records, rows);
  EXPECT_EQ(foot.records + foot.dropped, total);
  EXPECT_EQ(foot.records, s.records);
  EXPECT_EQ(foot.dropped, s.dropped);
  EXPECT_EQ(foot.records, ring.pushed());
  EXPECT_EQ(foot.dropped, ring.dropped());
}

TEST(LogWriterStress, MillionRecordsAtFullSpeed) {
  const std::string path = temp_path("stress");
  constexpr std::uint64_t kTotal = 1'000'000;
  LogRing ring(4096);
  LogWriter w(ring);
  ASSERT_EQ(w.open(path), "");
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kTotal; ++i) ring.try_push(record(i));
    done.store(true, std::memory_order_release);
  });
  producer.join();
  ASSERT_TRUE(done.load(std::memory_order_acquire));
  const LogSummary s = w.stop();
  EXPECT_EQ(s.error, "");
  EXPECT_GT(s.records, 0u);
  check_stress_file(path, kTotal, s, ring);
  std::filesystem::remove(path);
}

TEST(LogWriterStress, PacedProducerLosesNothing) {
  // A burst smaller than the ring while the writer drains: no drops allowed,
  // every sequence number present.
  const std::string path = temp_path("paced");
  constexpr std::uint64_t kTotal = 200'000;
  LogRing ring(8192);
  LogWriter w(ring);
  ASSERT_EQ(w.open(path), "");
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kTotal; ++i) {
      // Wait for room instead of dropping, as a slower loop would never fill it.
      while (ring.size() + 16 > ring.capacity()) std::this_thread::yield();
      ring.try_push(record(i));
    }
  });
  producer.join();
  const LogSummary s = w.stop();
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.records, kTotal);
  check_stress_file(path, kTotal, s, ring);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace stewart::runtime
