// stewartd through the real binary: the scripted run engages, tracks the
// paper trajectory and parks; each watchdog trips on its own fault and ends
// where it should; SIGTERM parks first and exits 0; bad configuration never
// enables a drive. Every run's log is checked for completeness.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "stewart/model/platform.hpp"
#include "stewart/runtime/identification_record.hpp"

namespace {

namespace fs = std::filesystem;

struct RunResult {
  int rc = -1;
  std::string out, err;
};

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("stewartd-test-" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

RunResult run(const std::string& args) {
  static int n = 0;
  const fs::path o = temp_dir() / ("out" + std::to_string(n) + ".txt"), e = temp_dir() / ("err" + std::to_string(n) + ".txt");
  ++n;
  const std::string cmd = std::string(STEWARTD) + " " + args + " >" + o.string() + " 2>" + e.string();
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

struct Log {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string footer;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> v;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) v.push_back(cell);
  return v;
}

Log read_log(const fs::path& p) {
  Log log;
  std::ifstream f(p);
  std::string line;
  bool first = true;
  while (std::getline(f, line)) {
    if (line.rfind("#", 0) == 0) {
      log.footer = line;
      continue;
    }
    if (first) {
      log.header = split(line);
      first = false;
    } else {
      log.rows.push_back(split(line));
    }
  }
  return log;
}

// Complete: a header, contiguous sequence numbers from 0, and a footer that
// counts them with nothing dropped.
void expect_complete(const Log& log) {
  ASSERT_FALSE(log.header.empty());
  ASSERT_FALSE(log.rows.empty());
  const int seq = log.col("seq");
  ASSERT_GE(seq, 0);
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    ASSERT_EQ(std::stoull(log.rows[i][static_cast<std::size_t>(seq)]), i) << "row " << i;
  }
  EXPECT_EQ(log.footer, "# records=" + std::to_string(log.rows.size()) + " dropped=0");
}

std::vector<std::string> states(const Log& log) {
  std::vector<std::string> s;
  const auto c = static_cast<std::size_t>(log.col("state"));
  for (const auto& r : log.rows)
    if (s.empty() || s.back() != r[c]) s.push_back(r[c]);
  return s;
}

std::string last(const Log& log, const std::string& column) {
  return log.rows.back()[static_cast<std::size_t>(log.col(column))];
}

// A config with a quicker engage, for the tests that run in wall-clock time.
fs::path quick_config() {
  const fs::path p = temp_dir() / "quick.toml";
  std::ofstream f(p);
  f << "platform_file = \"" << STEWART_CONFIG_DIR << "/platforms/reference.toml\"\n"
    << "[motion]\nengage_velocity = 0.4\nengage_acceleration = 2.0\n";
  return p;
}

TEST(Stewartd, ScriptedRunEngagesTracksThePaperTrajectoryAndParks) {
  const fs::path logp = temp_dir() / "run.csv";
  const RunResult r = run("--no-status --trajectory paper --log " + logp.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("PARKED after"), std::string::npos) << r.err;
  const Log log = read_log(logp);
  expect_complete(log);
  const std::vector<std::string> want{"ENGAGING", "ENGAGED", "PARKING", "PARKED"};
  EXPECT_EQ(states(log), want);
  EXPECT_EQ(last(log, "fault"), "none");
  // Tracking while ENGAGED stays within a few millimetres on every leg.
  double worst = 0.0;
  const auto sc = static_cast<std::size_t>(log.col("state"));
  for (const auto& row : log.rows)
    if (row[sc] == "ENGAGED")
      for (int i = 1; i <= 6; ++i) worst = std::max(worst, std::abs(std::stod(row[static_cast<std::size_t>(log.col("dq" + std::to_string(i)))])));
  EXPECT_LT(worst, 2e-3);
  std::printf("max |dq| while ENGAGED: %.3f mm over %zu records\n", worst * 1e3, log.rows.size());
}

// The service's command line (no trajectory, no host): the drives are booted
// and nothing moves. --duration ends the run (1.5 s on the wall clock, the
// default pace without a scripted run).
TEST(Stewartd, WithoutATrajectoryOrAHostThePlatformStaysParked) {
  const fs::path logp = temp_dir() / "service.csv";
  const RunResult r = run("--no-status --duration 1.5 --log " + logp.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("stays parked"), std::string::npos) << r.err;
  const Log log = read_log(logp);
  expect_complete(log);
  EXPECT_GT(log.rows.size(), 1000u);  // 1.5 s at 1 kHz, paced
  const std::vector<std::string> want{"PARKED"};
  EXPECT_EQ(states(log), want);
  // Nothing is commanded, and the legs stay on their brakes: the simulated
  // spring-applied brake gives under the platform's weight (about 4 kN on
  // 5e6 N/m: 0.8 mm) in the first tenth of a second, then nothing moves.
  const std::size_t settled = log.rows.size() / 2;
  for (int i = 1; i <= 6; ++i) {
    const auto c = static_cast<std::size_t>(log.col("q" + std::to_string(i)));
    const auto t = static_cast<std::size_t>(log.col("tau" + std::to_string(i)));
    for (std::size_t k = 0; k < log.rows.size(); ++k) {
      const auto& row = log.rows[k];
      EXPECT_EQ(std::stod(row[t]), 0.0) << "leg " << i << " was driven";
      EXPECT_NEAR(std::stod(row[c]), std::stod(log.rows.front()[c]), 1.5e-3) << "leg " << i << " moved";
      if (k >= settled) {
        EXPECT_NEAR(std::stod(row[c]), std::stod(log.rows[settled][c]), 1e-6) << "leg " << i << " moved after settling";
      }
    }
  }
}

TEST(Stewartd, ATrajectoryAndAnEnabledHostAreRefused) {
  const fs::path cfg = temp_dir() / "host-and-trajectory.toml";
  {
    std::ofstream f(cfg);
    f << "platform_file = \"" << STEWART_CONFIG_DIR << "/platforms/reference.toml\"\n"
      << "[host]\nenable = true\nport = 0\n";
  }
  const fs::path logp = temp_dir() / "host-and-trajectory.csv";
  const RunResult r = run("--no-status --trajectory paper --config " + cfg.string() + " --log " + logp.string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("not both"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(logp));
}

struct WatchdogCase {
  const char* inject;
  const char* fault;
  const char* final_state;
};

class Watchdog : public ::testing::TestWithParam<WatchdogCase> {};

TEST_P(Watchdog, TripsOnItsOwnFaultAndEndsWhereItShould) {
  const WatchdogCase c = GetParam();
  const fs::path logp = temp_dir() / (std::string("wd-") + c.fault + ".csv");
  const RunResult r = run(std::string("--no-status --trajectory paper --inject ") + c.inject + " --log " + logp.string());
  EXPECT_EQ(r.rc, 1) << r.err;  // a fault was latched
  EXPECT_NE(r.err.find(std::string("FAULT ") + c.fault), std::string::npos) << r.err;
  const Log log = read_log(logp);
  expect_complete(log);
  EXPECT_EQ(last(log, "state"), c.final_state);
  EXPECT_EQ(last(log, "fault"), c.fault);
}

INSTANTIATE_TEST_SUITE_P(Faults, Watchdog,
                         ::testing::Values(WatchdogCase{"drive-fault@15:3", "drive-fault", "FAULT_HOLD"},
                                           WatchdogCase{"disable@15:4", "drive-disabled", "FAULT_HOLD"},
                                           WatchdogCase{"freeze@15:2", "feedback-stale", "FAULT_HOLD"},
                                           WatchdogCase{"nan@15:1", "feedback-non-finite", "FAULT_HOLD"},
                                           WatchdogCase{"glitch@15:6", "feedback-jump", "FAULT_HOLD"},
                                           WatchdogCase{"seize@15:3", "following-error", "FAULT_HOLD"},
                                           WatchdogCase{"gain@15", "oscillation", "FAULT_HOLD"},
                                           WatchdogCase{"stall@15", "loop-overrun", "PARKED"},
                                           WatchdogCase{"stop@15", "operator-stop", "PARKED"}),
                         [](const auto& p) {
                           std::string n = p.param.fault;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(Stewartd, SigtermWhileEngagedParksFirstThenExitsZero) {
  const fs::path logp = temp_dir() / "sigterm.csv";
  const std::string cmd = std::string(STEWARTD) + " --no-status --trajectory paper --speed 1 --config " + quick_config().string() + " --log " +
                          logp.string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd + " 2>" + (temp_dir() / "sigterm.err").string()).c_str(), nullptr);
    _exit(127);
  }
  // Engaging takes about 2 s of wall-clock time with this config: wait until
  // the log (flushed every 0.1 s) shows ENGAGED, then a little more.
  bool engaged = false;
  for (int k = 0; k < 600 && !engaged; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    engaged = slurp(logp).find(",ENGAGED,") != std::string::npos;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(pid, SIGTERM);
  EXPECT_TRUE(engaged) << "stewartd never reached ENGAGED within 60 s";
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << slurp(temp_dir() / "sigterm.err");
  const Log log = read_log(logp);
  expect_complete(log);
  const auto s = states(log);
  EXPECT_NE(std::find(s.begin(), s.end(), "ENGAGED"), s.end());
  EXPECT_EQ(s.back(), "PARKED");
  EXPECT_EQ(last(log, "fault"), "none");
}

TEST(Stewartd, BadConfigIsRefusedPreciselyAndNothingIsEnabled) {
  const fs::path cfg = temp_dir() / "bad.toml";
  {
    std::ofstream f(cfg);
    f << "platform_file = \"" << STEWART_CONFIG_DIR << "/platforms/reference.toml\"\n"
      << "[loop]\nrate_hz = nan\n";
  }
  const fs::path logp = temp_dir() / "bad.csv";
  const RunResult r = run("--no-status --config " + cfg.string() + " --log " + logp.string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("bad.toml:3: loop.rate_hz:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was enabled"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(logp));
  const RunResult c = run("--check-config " + cfg.string());
  EXPECT_EQ(c.rc, 2);
  EXPECT_NE(c.err.find("bad.toml:3: loop.rate_hz:"), std::string::npos) << c.err;
}

// [safety] brake_test_every_parks = 1, as the installed service would run
// it: without a record the scripted run is refused (nothing moves); a
// passed --brake-test writes parks_since = 0; one run that parks counts
// its park into the record and says the test is due; the next run is
// refused naming it. All at --speed max (a few seconds of loop time each).
TEST(Stewartd, ABrakeTestIsDueAfterEveryNthParkAndEngageIsRefusedUntilThen) {
  const fs::path record = temp_dir() / "brake-record.toml", cfg = temp_dir() / "brake-due.toml";
  fs::remove(record);
  {
    std::ofstream f(cfg);
    f << "platform_file = \"" << STEWART_CONFIG_DIR << "/platforms/reference.toml\"\n"
      << "[safety]\nbrake_test_record = \"" << record.string() << "\"\nbrake_test_every_parks = 1\n";
  }
  const std::string common = "--no-status --speed max --config " + cfg.string();
  const RunResult none = run(common + " --trajectory paper --duration 2");
  EXPECT_NE(none.rc, 0);
  EXPECT_NE(none.err.find("a holding-brake test is due (none recorded"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("nothing moved"), std::string::npos) << none.err;
  const RunResult test = run(common + " --brake-test");
  ASSERT_EQ(test.rc, 0) << test.out << test.err;
  EXPECT_NE(slurp(record).find("parks_since = 0"), std::string::npos) << slurp(record);
  const RunResult first = run(common + " --trajectory paper --duration 2");
  ASSERT_EQ(first.rc, 0) << first.err;
  EXPECT_NE(first.err.find("a holding-brake test is due (1 parks since the last)"), std::string::npos) << first.err;
  EXPECT_NE(slurp(record).find("parks_since = 1"), std::string::npos) << slurp(record);
  const RunResult refused = run(common + " --trajectory paper --duration 2");
  EXPECT_NE(refused.rc, 0);
  EXPECT_NE(refused.err.find("1 parks since the last; [safety] brake_test_every_parks): run stewartd --brake-test"), std::string::npos)
      << refused.err;
  EXPECT_NE(slurp(record).find("parks_since = 1"), std::string::npos) << "nothing parked, nothing counted: " << slurp(record);
}

// [safety] brake_test_at_park: stewartd runs the due test itself, parked,
// before the scripted run engages (state BRAKE_TEST in the log), records
// it, and counts the run's park after it; with the test passed and one park
// counted, the next run tests again first. A stop during the test ends it
// with no verdict: the record is left as it was (here: none), still due.
TEST(Stewartd, BrakeTestAtParkRunsTheDueTestItselfAndRecordsIt) {
  const fs::path record = temp_dir() / "brake-at-park.toml", cfg = temp_dir() / "brake-at-park-cfg.toml";
  fs::remove(record);
  {
    std::ofstream f(cfg);
    f << "platform_file = \"" << STEWART_CONFIG_DIR << "/platforms/reference.toml\"\n"
      << "[safety]\nbrake_test_record = \"" << record.string() << "\"\nbrake_test_every_parks = 1\nbrake_test_at_park = true\n";
  }
  const std::string common = "--no-status --speed max --config " + cfg.string() + " --trajectory paper";
  const fs::path logp = temp_dir() / "brake-at-park.csv";
  const RunResult first = run(common + " --log " + logp.string());
  ASSERT_EQ(first.rc, 0) << first.err;
  EXPECT_NE(first.err.find("no holding-brake test is recorded: testing the brakes now"), std::string::npos) << first.err;
  EXPECT_NE(first.err.find("brake test: passed"), std::string::npos) << first.err;
  const std::string rec = slurp(record);
  EXPECT_NE(rec.find("result = \"pass\""), std::string::npos) << rec;
  EXPECT_NE(rec.find("parks_since = 1"), std::string::npos) << "the run's own park, counted after the test: " << rec;
  const Log log = read_log(logp);
  expect_complete(log);
  std::vector<std::string> seq;
  for (const std::string& st : states(log))
    if (seq.empty() || seq.back() != st) seq.push_back(st);
  EXPECT_EQ(seq, (std::vector<std::string>{"PARKED", "BRAKE_TEST", "ENGAGING", "ENGAGED", "PARKING", "PARKED"}));

  const RunResult second = run(common + " --duration 30");
  EXPECT_NE(second.err.find("a holding-brake test is due (1 parks since the last): testing the brakes now"), std::string::npos)
      << second.err;

  fs::remove(record);
  const RunResult stopped = run(common + " --inject stop@4");
  EXPECT_EQ(stopped.rc, 1) << stopped.err;
  EXPECT_NE(stopped.err.find("brake test: STOPPED before its verdict"), std::string::npos) << stopped.err;
  EXPECT_NE(stopped.err.find("it is still due"), std::string::npos) << stopped.err;
  EXPECT_FALSE(fs::exists(record)) << "no verdict, nothing recorded: " << slurp(record);
}

// [safety] brake_test_fail_refuses = false (commissioning): a record that
// says "fail" is said at the start and refuses nothing; true (the default)
// refuses the engage.
TEST(Stewartd, AFailedBrakeTestRefusesEngageUnlessConfiguredNotTo) {
  const fs::path record = temp_dir() / "brake-failed.toml";
  {
    std::ofstream f(record);
    f << "# stewartd --brake-test\nresult = \"fail\"\nwhen = \"2026-12-25T00:00:00Z\"\nparks_since = 0\n";
  }
  auto config = [&](const char* name, bool refuses) {
    const fs::path cfg = temp_dir() / name;
    std::ofstream f(cfg);
    f << "platform_file = \"" << STEWART_CONFIG_DIR << "/platforms/reference.toml\"\n"
      << "[safety]\nbrake_test_record = \"" << record.string() << "\"\nbrake_test_fail_refuses = " << (refuses ? "true" : "false")
      << "\n";
    return cfg;
  };
  const RunResult refused = run("--no-status --speed max --trajectory paper --duration 2 --config " +
                                config("brake-failed-refuses.toml", true).string());
  EXPECT_NE(refused.rc, 0);
  EXPECT_NE(refused.err.find("the last holding-brake test failed"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("nothing moved"), std::string::npos) << refused.err;
  const RunResult taken = run("--no-status --speed max --trajectory paper --config " +
                              config("brake-failed-taken.toml", false).string());
  EXPECT_EQ(taken.rc, 0) << taken.err;
  EXPECT_NE(taken.err.find("brake_test_fail_refuses = false: engage is taken all the same"), std::string::npos) << taken.err;
  EXPECT_NE(taken.err.find("PARKED after"), std::string::npos) << taken.err;
}

// A record that cannot be written (its folder is not there): the test runs
// once, passes, cannot be recorded, and engage stays refused; it is not run
// again and again (each time the drives energised against the brakes).
TEST(Stewartd, BrakeTestAtParkRunsOnceWhenItsRecordCannotBeWritten) {
  const fs::path cfg = temp_dir() / "brake-at-park-nodir.toml";
  {
    std::ofstream f(cfg);
    f << "platform_file = \"" << STEWART_CONFIG_DIR << "/platforms/reference.toml\"\n"
      << "[safety]\nbrake_test_record = \"" << (temp_dir() / "no-such-folder" / "rec.toml").string()
      << "\"\nbrake_test_every_parks = 1\nbrake_test_at_park = true\n";
  }
  const RunResult r = run("--no-status --speed max --trajectory paper --duration 60 --config " + cfg.string());
  std::size_t runs = 0;
  for (std::size_t at = r.err.find("testing the brakes now"); at != std::string::npos;
       at = r.err.find("testing the brakes now", at + 1))
    ++runs;
  EXPECT_EQ(runs, 1u) << r.err;
  EXPECT_NE(r.err.find("the brake test's result could not be recorded"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("ENGAGED"), std::string::npos) << "nothing engaged: " << r.err;
}

TEST(Stewartd, BrakeTestAtParkNeedsTheParksToCount) {
  const fs::path cfg = temp_dir() / "brake-at-park-bad.toml";
  {
    std::ofstream f(cfg);
    f << "platform_file = \"" << STEWART_CONFIG_DIR << "/platforms/reference.toml\"\n"
      << "[safety]\nbrake_test_at_park = true\n";
  }
  const RunResult c = run("--check-config " + cfg.string());
  EXPECT_EQ(c.rc, 2);
  EXPECT_NE(c.err.find("brake-at-park-bad.toml:3: safety.brake_test_at_park: runs the test brake_test_every_parks asks for"),
            std::string::npos)
      << c.err;
}

// What rides on the simulated platform and [platform] does not say ([sim.payload]):
// the run identifies it, keeps it in [controller] identification_record, and
// the next run starts from it and reports the change when the payload is
// taken off again. Real processes and a real file; each run is 8 s of loop
// time at --speed max (engage, rise, hold, park: a few seconds of CPU).
TEST(Stewartd, TheIdentifiedPayloadIsKeptAcrossRunsAndAChangeIsReported) {
  const fs::path record = temp_dir() / "identification.toml";
  fs::remove(record);
  const auto config = [&](double scale) {
    const fs::path cfg = temp_dir() / "identification-run.toml";
    std::ofstream f(cfg);
    f << "platform_file = \"" << STEWART_CONFIG_DIR << "/platforms/reference.toml\"\n"
      << "[controller]\nidentification_record = \"" << record.string() << "\"\n"
      << "[sim.sensor]\nlatency_cycles = 1\n[sim.payload]\nmass_scale = " << scale << "\ncom = [0.2, -0.1, 0.0]\n";
    return cfg.string();
  };
  const RunResult first = run("--no-status --speed max --trajectory paper --duration 8 --config " + config(1.3));
  ASSERT_EQ(first.rc, 0) << first.err;
  EXPECT_NE(first.err.find("no identification record yet"), std::string::npos) << first.err;
  EXPECT_NE(first.err.find("+30.0 %"), std::string::npos) << first.err;
  std::string why;
  const auto kept = stewart::runtime::read_identification_record(record.string(), why);
  ASSERT_TRUE(kept) << why;
  const double mass = 1.3 * stewart::reference_platform().mass.platform.mass;
  EXPECT_NEAR(kept->platform_mass, mass, 0.01 * mass);
  EXPECT_NEAR(kept->platform_com.x(), 0.2, 0.005);
  EXPECT_NEAR(kept->platform_com.y(), -0.1, 0.005);

  const RunResult second = run("--no-status --speed max --trajectory paper --duration 8 --config " + config(1.0));
  ASSERT_EQ(second.rc, 0) << second.err;
  EXPECT_NE(second.err.find("starting from " + record.string()), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("changed since the last run beyond 10 %: platform mass"), std::string::npos) << second.err;
  const auto again = stewart::runtime::read_identification_record(record.string(), why);
  ASSERT_TRUE(again) << why;
  EXPECT_NEAR(again->platform_mass, mass / 1.3, 0.01 * mass / 1.3);

  // A record that is not one is named and ignored: the configured values are used.
  { std::ofstream(record) << "platform_mass = -3\n"; }
  const RunResult third = run("--no-status --speed max --trajectory paper --duration 8 --config " + config(1.0));
  ASSERT_EQ(third.rc, 0) << third.err;
  EXPECT_NE(third.err.find("identification.toml:1: platform_mass"), std::string::npos) << third.err;
  EXPECT_NE(third.err.find("the record is ignored"), std::string::npos) << third.err;
}

TEST(Stewartd, CheckConfigPrintsTheResolvedConfiguration) {
  const RunResult r = run(std::string("--check-config ") + STEWART_CONFIG_DIR + "/stewartd.toml");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("rate_hz"), std::string::npos);
  EXPECT_NE(r.out.find("[controller"), std::string::npos);
}

TEST(Stewartd, BadUsageExitsTwo) {
  EXPECT_EQ(run("--speed 7").rc, 2);
  EXPECT_EQ(run("--inject warp@3").rc, 2);
  EXPECT_EQ(run("--trajectory /nonexistent.csv").rc, 2);
}

TEST(Stewartd, MeasureLatencyPrintsOneComparableLine) {
  const RunResult r = run("--measure-latency --rate 1000 --cycles 300");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.rfind("latency_us min=", 0), 0u) << r.out;
  EXPECT_NE(r.out.find(" avg="), std::string::npos);
  EXPECT_NE(r.out.find(" p99="), std::string::npos);
  EXPECT_NE(r.out.find(" max="), std::string::npos);
}

}  // namespace
