// stewartd's config loader: the shipped stewartd.toml, one malformed value in
// each table (error at the right file, line and key), the checks against the
// platform, error collection, describe()'s round trip, check_config_main.
// Expected lines come from the edited text itself (config_test_util.hpp).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../config/config_test_util.hpp"
#include "key_docs.hpp"
#include "stewart/config/platform_config.hpp"
#include "stewart/config/reader.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/config_loader.hpp"
#include "stewart/sim/config_loader.hpp"
#if defined(STEWART_WITH_CAN)
#include "stewart/drives/can_config.hpp"
#endif

namespace stewart::runtime {
namespace {

using config::test::all;
using config::test::find_error;
using config::test::insert_after;
using config::test::line_of;
using config::test::read_text;
using config::test::replace_line;
using config::test::replace_line_after;

const std::string kSource = "stewartd.toml";

void expect_round_trip(const daemon::DaemonConfig& c);

std::string shipped_text() { return read_text(STEWARTD_CONFIG); }

LoadResult<daemon::DaemonConfig> parse(const std::string& text) {
  return daemon::parse_daemon_config(text, kSource, STEWART_CONFIG_DIR);
}

// Appends lines; returns the number of the last one.
int append(std::string& text, const std::string& lines) {
  text += lines;
  return static_cast<int>(config::test::split_lines(text).size());
}

int count_lines(const std::vector<std::string>& errors, const std::string& needle) {
  int n = 0;
  for (const auto& e : errors) n += e.find(needle) != std::string::npos ? 1 : 0;
  return n;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("stewart_rcfg_" + name)).string();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_stream(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
  return s;
}

TEST(RuntimeConfig, ShippedFileLoadsWithTheDocumentedDefaults) {
  const auto r = daemon::load_daemon_config(STEWARTD_CONFIG);
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const daemon::DaemonConfig& c = *r.value;
  EXPECT_EQ(c.source, STEWARTD_CONFIG);

  // The platform is reference.toml's, read through platform_file.
  const auto platform = config::load_platform(STEWART_REFERENCE_CONFIG);
  ASSERT_TRUE(platform.ok()) << all(platform.errors);
  daemon::DaemonConfig expected;
  expected.source = c.source;
  expected.platform = *platform.value;
  expected.sim.sensor.latency_cycles = 1;  // the file's one [sim] key: the CAN loop's delay
  // The file states every default of config.hpp; describe() covers every field.
  EXPECT_EQ(daemon::describe(c), daemon::describe(expected));
  EXPECT_EQ(c.backend, "sim");
  EXPECT_EQ(c.loop.rate_hz, 1000.0);
  EXPECT_FALSE(c.realtime.enable);
  EXPECT_EQ(c.controller.name, "proposed");
  EXPECT_TRUE(c.log.path.empty());
  EXPECT_EQ(c.platform.neutral.position.z(), 2.0);
}

TEST(RuntimeConfig, InlinePlatformTableWorksLikePlatformFile) {
  std::string text = shipped_text();
  replace_line(text, "platform_file =", "");
  // reference.toml carries [platform] and [sim]; both are read from this file
  // now, so the shipped file's own [sim.sensor] (latency 1) moves into it.
  replace_line(text, "[sim.sensor]", "");
  replace_line(text, "latency_cycles = 1", "");
  text += read_text(STEWART_REFERENCE_CONFIG);
  replace_line(text, "latency_cycles = 0", "latency_cycles = 1");
  const auto inline_r = parse(text);
  ASSERT_TRUE(inline_r.ok()) << all(inline_r.errors);
  const auto file_r = daemon::load_daemon_config(STEWARTD_CONFIG);
  ASSERT_TRUE(file_r.ok()) << all(file_r.errors);
  daemon::DaemonConfig a = *inline_r.value;
  a.source = file_r.value->source;
  EXPECT_EQ(daemon::describe(a), daemon::describe(*file_r.value));
}

struct BadValue {
  const char* header;       // the table the line is in ("" = first match in the file)
  const char* prefix;       // the line to replace
  const char* replacement;
  const char* key;          // expected key of the error
  const char* message_part; // expected in the message
};

class RuntimeConfigBadValue : public ::testing::TestWithParam<BadValue> {};

TEST_P(RuntimeConfigBadValue, IsReportedAtItsLineAndKey) {
  const BadValue& b = GetParam();
  std::string text = shipped_text();
  const int line = std::string(b.header).empty() ? replace_line(text, b.prefix, b.replacement)
                                                 : replace_line_after(text, b.header, b.prefix, b.replacement);
  ASSERT_GT(line, 0);
  const auto r = parse(text);
  EXPECT_FALSE(r.ok());
  const std::string e = find_error(r.errors, kSource, line, b.key);
  EXPECT_NE(e.find(b.message_part), std::string::npos) << e;
  EXPECT_EQ(r.errors.size(), 1u) << all(r.errors);
}

INSTANTIATE_TEST_SUITE_P(
    EachTable, RuntimeConfigBadValue,
    ::testing::Values(
        BadValue{"", "type =", "type = \"ethercat\"", "backend.type", "must be one of \"sim\""},
        BadValue{"", "type =", "type = 1", "backend.type", "got integer 1"},
        BadValue{"[loop]", "rate_hz =", "rate_hz = 50", "loop.rate_hz", "in [100, 10000]"},
        BadValue{"[loop]", "rate_hz =", "rate_hz = 20000", "loop.rate_hz", "got 20000"},
        BadValue{"[loop]", "rate_hz =", "rate_hz = nan", "loop.rate_hz", "got nan"},
        BadValue{"[loop]", "rate_hz =", "rate_hz = \"fast\"", "loop.rate_hz", "got string"},
        BadValue{"", "enable =", "enable = \"yes\"", "realtime.enable", "true or false"},
        BadValue{"", "required =", "required = true", "realtime.required", "enable = true"},
        BadValue{"", "priority =", "priority = 0", "realtime.priority", "[1, 99]"},
        BadValue{"", "priority =", "priority = 100", "realtime.priority", "[1, 99]"},
        BadValue{"", "priority =", "priority = 80.5", "realtime.priority", "integer"},
        BadValue{"", "cpu =", "cpu = -2", "realtime.cpu", "[-1, 1023]"},
        BadValue{"", "prefault_stack_kib =", "prefault_stack_kib = -1", "realtime.prefault_stack_kib", "got -1"},
        BadValue{"", "prefault_heap_kib =", "prefault_heap_kib = 1e3", "realtime.prefault_heap_kib", "integer"},
        BadValue{"", "force =", "force = -1", "limits.force", ">= 0"},
        BadValue{"", "force =", "force = 20000", "limits.force", "peak force 16964"},
        BadValue{"", "force =", "force = inf", "limits.force", "got inf"},
        BadValue{"", "pose_min =", "pose_min = [0, 0, 1.6]", "limits.pose_min", "6 numbers"},
        BadValue{"", "pose_min =", "pose_min = -0.5", "limits.pose_min", "6 numbers"},
        BadValue{"", "pose_max =", "pose_max = [0.5, 0.5, 3.3, 0.35, -0.4, 0.5]", "limits.pose_max", "beta"},
        BadValue{"", "pose_max =", "pose_max = [0.5, 0.5, 1.9, 0.35, 0.35, 0.5]", "limits.pose_max",
                 "neutral Z = 2 m > 1.9"},
        BadValue{"", "pose_min =", "pose_min = [-0.5, -0.5, 1.9, -0.35, -0.35, -0.5]", "limits.pose_min",
                 "park Z = 1.8 m < 1.9"},
        BadValue{"", "pose_min =", "pose_min = [0.1, -0.5, 1.6, -0.35, -0.35, -0.5]", "limits.pose_min",
                 "neutral X = 0 m < 0.1, park X = 0 m < 0.1"},
        BadValue{"", "velocity =", "velocity = 0", "limits.velocity", "> 0"},
        BadValue{"", "acceleration =", "acceleration = [1, 2, 3]", "limits.acceleration", "6"},
        BadValue{"", "jerk =", "jerk = [1, 2, 3, 4, 5, nan]", "limits.jerk[5]", "got nan"},
        BadValue{"", "jerk =", "jerk = \"high\"", "limits.jerk", "array of 6"},
        BadValue{"", "overrun_consecutive =", "overrun_consecutive = 0", "watchdog.overrun_consecutive", "[1, "},
        BadValue{"", "overrun_max_periods =", "overrun_max_periods = 0.5", "watchdog.overrun_max_periods", ">= 1"},
        // The derived [watchdog] keys are commented out in the shipped file.
        BadValue{"", "# feedback_timeout =", "feedback_timeout = 0.0015", "watchdog.feedback_timeout",
                 "2 control periods = 0.002 s at loop.rate_hz = 1000, got 0.0015"},
        BadValue{"", "# feedback_timeout =", "feedback_timeout = 0", "watchdog.feedback_timeout", "> 0"},
        BadValue{"", "# feedback_jump =", "feedback_jump = -0.001", "watchdog.feedback_jump", "> 0"},
        BadValue{"", "# following_error =", "following_error = 0", "watchdog.following_error", "> 0"},
        BadValue{"", "# following_error =", "following_error = \"1 cm\"", "watchdog.following_error", "got string"},
        BadValue{"", "# following_time =", "following_time = 0.0015", "watchdog.following_time",
                 "2 control periods = 0.002 s at loop.rate_hz = 1000, got 0.0015"},
        BadValue{"", "# following_time =", "following_time = -1", "watchdog.following_time", "> 0"},
        BadValue{"", "# oscillation_force =", "oscillation_force = 0", "watchdog.oscillation_force", "> 0"},
        BadValue{"", "# oscillation_force =", "oscillation_force = 20000", "watchdog.oscillation_force",
                 "<= the force limit 16964"},
        BadValue{"", "# oscillation_min_hz =", "oscillation_min_hz = 600", "watchdog.oscillation_min_hz",
                 "<= half the loop rate = 500 Hz at loop.rate_hz = 1000, got 600"},
        BadValue{"", "# oscillation_min_hz =", "oscillation_min_hz = nan", "watchdog.oscillation_min_hz", "got nan"},
        BadValue{"", "# oscillation_time =", "oscillation_time = 0", "watchdog.oscillation_time", "> 0"},
        BadValue{"", "reference_park_after =", "reference_park_after = 0.05", "watchdog.reference_park_after",
                 "reference_timeout = 0.1"},
        BadValue{"", "systemd =", "systemd = 1", "watchdog.systemd", "true or false"},
        BadValue{"", "device =", "device = 3", "watchdog.device", "a string"},
        BadValue{"", "device_timeout =", "device_timeout = 0", "watchdog.device_timeout", "> 0"},
        BadValue{"", "engage_velocity =", "engage_velocity = 0", "motion.engage_velocity", "> 0"},
        BadValue{"", "engage_acceleration =", "engage_acceleration = nan", "motion.engage_acceleration", "nan"},
        BadValue{"", "stop_deceleration =", "stop_deceleration = -5", "motion.stop_deceleration", "> 0"},
        BadValue{"", "settle_time =", "settle_time = -1", "motion.settle_time", ">= 0"},
        BadValue{"", "name = \"proposed\"", "name = \"lqr\"", "controller.name", "\"pid\""},
        BadValue{"", "name = \"proposed\"", "name = 3", "controller.name", "a string"},
        BadValue{"", "friction_compensation =", "friction_compensation = -1", "controller.friction_compensation",
                 "in [0, 1e+05], got -1"},
        BadValue{"", "friction_velocity =", "friction_velocity = 0", "controller.friction_velocity", "in (0, 1]"},
        BadValue{"", "friction_adaptation =", "friction_adaptation = nan", "controller.friction_adaptation", "got nan"},
        BadValue{"", "friction_max =", "friction_max = \"1 kN\"", "controller.friction_max", "got string"},
        BadValue{"", "# feedback_delay_cycles =", "feedback_delay_cycles = 17", "controller.feedback_delay_cycles",
                 "[0, 16]"},
        BadValue{"", "path =", "path = 5", "log.path", "a string"},
        BadValue{"", "ring_capacity =", "ring_capacity = 1000", "log.ring_capacity", "power of two"},
        BadValue{"", "ring_capacity =", "ring_capacity = 1", "log.ring_capacity", "[2, "},
        BadValue{"", "every =", "every = 0", "log.every", "[1, 1000000]"},
        BadValue{"", "platform_file =", "platform_file = 7", "platform_file", "a string"},
        BadValue{"", "platform_file =", "platform_file = \"\"", "platform_file", "must name"}));

// The shipped file with [loop] rate_hz and [controller] feedback_delay_cycles changed.
std::string at_rate(double rate_hz, int delay) {
  std::string text = shipped_text();
  replace_line_after(text, "[loop]", "rate_hz =", "rate_hz = " + config::format_number(rate_hz));
  replace_line_after(text, "[controller]", "name =", "name = \"proposed\"\nfeedback_delay_cycles = " + std::to_string(delay));
  return text;
}

TEST(RuntimeConfig, WatchdogDefaultsFollowTheRateAndTheDelay) {
  for (const double rate : {250.0, 500.0, 1000.0, 2000.0}) {
    for (int d = 0; d <= 3; ++d) {
      SCOPED_TRACE(config::format_number(rate) + " Hz, delay " + std::to_string(d));
      const auto r = parse(at_rate(rate, d));
      ASSERT_TRUE(r.ok()) << all(r.errors);  // the rate or the delay alone never makes the file invalid
      const WatchdogConfig& w = r.value->watchdog;
      const double T = 1.0 / rate;
      EXPECT_DOUBLE_EQ(w.feedback_timeout, std::max(0.005, (d + 4) * T));
      EXPECT_DOUBLE_EQ(w.feedback_jump, 5.0 * T);
      EXPECT_DOUBLE_EQ(w.following_error, 0.010 + 5.0 * (d + 1) * T);
      EXPECT_DOUBLE_EQ(w.following_time, std::max(0.1, (50 + d) * T));
      EXPECT_DOUBLE_EQ(w.oscillation_force, 2000.0);
      EXPECT_DOUBLE_EQ(w.oscillation_min_hz, std::min(20.0, rate / (10.0 * (d + 1))));
      EXPECT_DOUBLE_EQ(w.oscillation_time, 0.2);
      // Not below what the loader accepts when given.
      EXPECT_GE(w.feedback_timeout, 2 * T);
      EXPECT_GE(w.following_time, 2 * T);
      EXPECT_LE(w.oscillation_min_hz, rate / 2);
      expect_round_trip(*r.value);
    }
  }
  // The defaults of config.hpp are those of 1 kHz and one cycle: today's
  // feedback_timeout and feedback_jump (5 ms, 5 mm).
  const WatchdogConfig w{};
  EXPECT_DOUBLE_EQ(w.feedback_timeout, 0.005);
  EXPECT_DOUBLE_EQ(w.feedback_jump, 0.005);
  EXPECT_DOUBLE_EQ(w.following_error, 0.020);
  EXPECT_DOUBLE_EQ(w.following_time, 0.1);
  EXPECT_DOUBLE_EQ(w.oscillation_min_hz, 20.0);
}

TEST(RuntimeConfig, At250HzWithThreeCyclesOfDelayTheDefaultsAreValid) {
  // Refused before the defaults followed the rate: feedback_timeout's 5 ms
  // is less than two 4 ms periods.
  const auto r = parse(at_rate(250.0, 3));
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const WatchdogConfig& w = r.value->watchdog;
  EXPECT_DOUBLE_EQ(w.feedback_timeout, 0.028);
  EXPECT_DOUBLE_EQ(w.feedback_jump, 0.02);
  EXPECT_DOUBLE_EQ(w.following_error, 0.09);
  EXPECT_DOUBLE_EQ(w.following_time, 0.212);
  EXPECT_DOUBLE_EQ(w.oscillation_min_hz, 6.25);
  // describe() writes the resolved values; they load back as given keys.
  const std::string described = daemon::describe(*r.value);
  EXPECT_NE(described.find("feedback_timeout = 0.028\n"), std::string::npos) << described;
  EXPECT_NE(described.find("following_time = 0.212\n"), std::string::npos) << described;
  EXPECT_NE(described.find("oscillation_min_hz = 6.25\n"), std::string::npos) << described;
  expect_round_trip(*r.value);
}

TEST(RuntimeConfig, GivenWatchdogKeysAreKeptWhateverTheRate) {
  std::string text = at_rate(250.0, 3);
  replace_line(text, "# feedback_timeout =", "feedback_timeout = 0.05");
  replace_line(text, "# following_error =", "following_error = 0.004");
  replace_line(text, "# oscillation_force =", "oscillation_force = 3500");
  replace_line(text, "# oscillation_min_hz =", "oscillation_min_hz = 15");
  replace_line(text, "# oscillation_time =", "oscillation_time = 0.5");
  const auto r = parse(text);
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const WatchdogConfig& w = r.value->watchdog;
  EXPECT_EQ(w.feedback_timeout, 0.05);
  EXPECT_EQ(w.following_error, 0.004);
  EXPECT_EQ(w.oscillation_force, 3500.0);
  EXPECT_EQ(w.oscillation_min_hz, 15.0);
  EXPECT_EQ(w.oscillation_time, 0.5);
  // The others still follow the rate and the delay.
  EXPECT_DOUBLE_EQ(w.feedback_jump, 0.02);
  EXPECT_DOUBLE_EQ(w.following_time, 0.212);
}

TEST(RuntimeConfig, ALowForceLimitLowersTheDerivedOscillationForce) {
  // A swing of twice 2 kN cannot happen below a 2 kN limit; the derived value
  // follows the limit, so describe() still loads back (a given value above
  // the limit is refused).
  std::string text = shipped_text();
  replace_line(text, "force =", "force = 1500");
  const auto r = parse(text);
  ASSERT_TRUE(r.ok()) << all(r.errors);
  EXPECT_EQ(r.value->watchdog.oscillation_force, 1500.0);
  expect_round_trip(*r.value);
}

TEST(RuntimeConfig, AGivenWatchdogKeyIsCheckedAgainstTheRateItRunsAt) {
  // 10 ms is fine at 1 kHz, not at 125 Hz (two periods = 16 ms); the error
  // names the key's line, the rate and the value.
  std::string text = at_rate(125.0, 1);
  const int line = replace_line(text, "# following_time =", "following_time = 0.01");
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  const std::string e = find_error(r.errors, kSource, line, "watchdog.following_time");
  EXPECT_NE(e.find("must be >= 2 control periods = 0.016 s at loop.rate_hz = 125, got 0.01"), std::string::npos) << e;
  EXPECT_EQ(r.errors.size(), 1u) << all(r.errors);
}

TEST(RuntimeConfig, BadGainIsReportedUnderItsLawsTable) {
  std::string text = shipped_text();
  append(text, "[controller.pid]\nKp = 1.0e6\n");
  const int ki = append(text, "Ki = 0\n");
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  const std::string e = find_error(r.errors, kSource, ki, "controller.pid.Ki");
  EXPECT_NE(e.find("> 0"), std::string::npos) << e;
  EXPECT_NE(e.find("got 0"), std::string::npos) << e;
  EXPECT_EQ(r.errors.size(), 1u) << all(r.errors);
}

// [controller] feedforward: "model" by default for the default law, the
// law's own for the others; A-S (a model of its own) refuses "model" at the
// key's line, and a value that is neither is named with what is accepted.
TEST(RuntimeConfig, TheFeedforwardFollowsTheLawAndIsCheckedAgainstIt) {
  {
    const auto r = parse(shipped_text());
    ASSERT_TRUE(r.ok()) << all(r.errors);
    EXPECT_EQ(r.value->controller.name, "proposed");
    EXPECT_EQ(r.value->controller.feedforward, "model");
  }
  for (const char* law : {"pid", "sun", "proposed-paper", "as"}) {
    std::string text = shipped_text();
    replace_line(text, "name = \"proposed\"", std::string("name = \"") + law + "\"");
    const auto r = parse(text);
    ASSERT_TRUE(r.ok()) << law << ": " << all(r.errors);
    EXPECT_EQ(r.value->controller.feedforward, "decentralised") << law;
  }
  {
    std::string text = shipped_text();
    replace_line(text, "name = \"proposed\"", "name = \"pid\"\nfeedforward = \"model\"");
    const auto r = parse(text);
    ASSERT_TRUE(r.ok()) << all(r.errors);
    EXPECT_EQ(r.value->controller.feedforward, "model");
  }
  {
    std::string text = shipped_text();
    replace_line(text, "name = \"proposed\"", "name = \"as\"\nfeedforward = \"model\"");
    const auto r = parse(text);
    ASSERT_FALSE(r.ok());
    const std::string e = find_error(r.errors, kSource, line_of(text, "feedforward = \"model\""), "controller.feedforward");
    EXPECT_NE(e.find("\"decentralised\""), std::string::npos) << e;
    EXPECT_EQ(r.errors.size(), 1u) << all(r.errors);
  }
  {
    std::string text = shipped_text();
    replace_line(text, "name = \"proposed\"", "name = \"proposed\"\nfeedforward = \"modle\"");
    const auto r = parse(text);
    ASSERT_FALSE(r.ok());
    const std::string e = find_error(r.errors, kSource, line_of(text, "feedforward = \"modle\""), "controller.feedforward");
    EXPECT_NE(e.find("modle"), std::string::npos) << e;
    EXPECT_NE(e.find("decentralised"), std::string::npos) << e;
  }
}

// The payload's identification needs a memory long enough to gather its
// excitation: 0 (off) or at least 2 s, named at the key's line otherwise.
TEST(RuntimeConfig, APayloadMemoryTooShortToIdentifyAnythingIsRefused) {
  std::string text = shipped_text();
  const int line = replace_line(text, "payload_forgetting_time =", "payload_forgetting_time = 1.0");
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  const std::string e = find_error(r.errors, kSource, line, "controller.payload_forgetting_time");
  EXPECT_NE(e.find("must be 0 (off) or at least 2 s"), std::string::npos) << e;
  EXPECT_NE(e.find("got 1"), std::string::npos) << e;
  replace_line(text, "payload_forgetting_time =", "payload_forgetting_time = 0");
  EXPECT_TRUE(parse(text).ok());
}

TEST(RuntimeConfig, GainKeysAreCaseSensitive) {
  std::string text = shipped_text();
  append(text, "[controller.pid]\n");
  const int ki = append(text, "ki = 0\n");
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  const std::string e = find_error(r.errors, kSource, ki, "controller.pid.ki");
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("Ki"), std::string::npos) << e;  // the accepted list names the right spelling
}

TEST(RuntimeConfig, ArrayGainIssueIsReportedAtTheArraysLine) {
  std::string text = shipped_text();
  append(text, "[controller.as]\n");
  const int theta0 = append(text, "theta0 = [1000, 40, 600]\n");
  const int coupling_line = append(text, "[controller.proposed]\ncoupling = \"loose\"\n");
  const int kr0 = append(text, "Kr0 = nan\n");
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  find_error(r.errors, kSource, theta0, "controller.as.theta0[2]");
  find_error(r.errors, kSource, coupling_line, "controller.proposed.coupling");
  find_error(r.errors, kSource, kr0, "controller.proposed.Kr0");
  EXPECT_EQ(r.errors.size(), 3u) << all(r.errors);
}

TEST(RuntimeConfig, GainOverridesStartFromTheNamedLawsDefaults) {
  std::string text = shipped_text();
  replace_line(text, "name = \"proposed\"", "name = \"sun\"");
  append(text, "[controller.proposed]\nmu = 7.5\n[controller.as]\ntheta0 = [900, 40, 80]\n");
  const auto r = parse(text);
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const auto& g = r.value->controller.gains;
  control::ProposedGains expected = control::sun_gains();
  expected.mu = 7.5;
  EXPECT_EQ(g.proposed.mu, 7.5);
  EXPECT_EQ(g.proposed.kg, expected.kg);
  EXPECT_EQ(g.proposed.kr_rate, expected.kr_rate);
  EXPECT_EQ(g.proposed.kr0, expected.kr0);
  EXPECT_EQ(g.as.theta0.x(), 900.0);
  EXPECT_EQ(g.pid.kp, control::PidGains{}.kp);
}

// stewartd --controller NAME: the law is NAME, and the gains the file gives
// for it are kept (not replaced by the law's defaults).
TEST(RuntimeConfig, AControllerGivenOnTheCommandLineKeepsTheFilesGainsForIt) {
  std::string text = shipped_text();
  append(text, "[controller.pid]\nKp = 12345\n[controller.proposed]\nmu = 7.5\n");
  runtime::LoadOptions options;
  options.controller_name = "pid";
  const auto pid = daemon::parse_daemon_config(text, kSource, STEWART_CONFIG_DIR, options);
  ASSERT_TRUE(pid.ok()) << all(pid.errors);
  EXPECT_EQ(pid.value->controller.name, "pid");
  EXPECT_EQ(pid.value->controller.gains.pid.kp, 12345.0);
  options.controller_name = "sun";
  const auto sun = daemon::parse_daemon_config(text, kSource, STEWART_CONFIG_DIR, options);
  ASSERT_TRUE(sun.ok()) << all(sun.errors);
  EXPECT_EQ(sun.value->controller.name, "sun");
  EXPECT_EQ(sun.value->controller.gains.proposed.mu, 7.5);
  EXPECT_EQ(sun.value->controller.gains.proposed.kg, control::sun_gains().kg);
}

// The shipped files are the schema's documentation: every key describe()
// writes (every key the loaders read) is named in its table's part of
// stewartd.toml, or of platforms/reference.toml for [platform] and [sim] (as
// a key, a commented-out key, or in the list of a law's gain keys). A key
// added to a loader without its line in the documentation fails here.
// [safety]: an emergency-stop chain, two interlocks, limit switches and a
// UPS input on a CiA 401 module, a beacon; read, shown, and read back.
const char kSafety[] = R"(
[safety]
power_hold_time = 60
[safety.inputs.estop]
role = "estop_chain"
source = "drive"
leg = 1
bit = 31
[safety.inputs.gate]
role = "interlock"
source = "io"
bus = 0
node = 20
bit = 0
[safety.inputs.ramp]
role = "interlock"
source = "io"
bus = 0
node = 20
bit = 1
[safety.inputs.ups]
role = "power"
source = "io"
bus = 0
node = 20
bit = 2
debounce = 0.02
[safety.inputs.leg3-lower]
role = "limit"
source = "drive"
leg = 3
bit = 0
[safety.inputs.leg4-upper]
role = "limit"
source = "gpio"
chip = "gpiochip0"
line = 17
leg = 4
side = "upper"
[safety.outputs.beacon]
role = "motion_active"
source = "io"
bus = 0
node = 20
bit = 0
)";

TEST(RuntimeConfig, SafetyLinesAreReadShownAndReadBack) {
  std::string text = shipped_text();
  append(text, kSafety);
  const auto r = parse(text);
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const SafetyConfig& s = r.value->safety;
  ASSERT_EQ(s.inputs.size(), 6u);
  EXPECT_EQ(s.inputs[0].name, "estop");
  EXPECT_EQ(s.inputs[0].role, SafetyRole::kEstopChain);
  EXPECT_FALSE(s.inputs[0].healthy_high) << "a drive's 0x60FD bit is healthy low";
  EXPECT_TRUE(s.inputs[1].healthy_high) << "an I/O module's line is healthy high (normally closed)";
  EXPECT_EQ(s.inputs[1].source.kind, hal::DigitalSource::Kind::kIoModule);
  EXPECT_EQ(s.inputs[1].source.node, 20);
  EXPECT_DOUBLE_EQ(s.inputs[3].debounce, 0.02);
  EXPECT_EQ(s.inputs[4].leg, 2);
  EXPECT_EQ(s.inputs[4].side, -1) << "0x60FD bit 0: the negative limit switch";
  EXPECT_EQ(s.inputs[5].leg, 3);
  EXPECT_EQ(s.inputs[5].side, +1);
  EXPECT_EQ(s.inputs[5].source.chip, "gpiochip0");
  ASSERT_EQ(s.outputs.size(), 1u);
  EXPECT_EQ(s.outputs[0].role, OutputRole::kMotionActive);
  const std::string shown = daemon::describe(*r.value);
  EXPECT_NE(shown.find("[safety.inputs.ups]"), std::string::npos) << shown;
  EXPECT_NE(shown.find("# input 1 (stewartd --inject input-open@SECONDS:1): input \"estop\": estop_chain, leg 1's digital inputs "
                       "0x60FD bit 31, healthy low"),
            std::string::npos)
      << shown;
  const auto back = parse(shown);
  ASSERT_TRUE(back.ok()) << all(back.errors);
  EXPECT_EQ(back.value->safety.inputs.size(), 6u);
  EXPECT_EQ(back.value->safety.inputs[5].side, +1);
  EXPECT_EQ(daemon::describe(*back.value), shown);
}

TEST(RuntimeConfig, BadSafetyLinesAreReportedAtTheirKey) {
  struct Case {
    std::string tables, want;
  };
  const std::vector<Case> cases = {
      {"[safety.inputs.x]\nrole = \"limit\"\nsource = \"io\"\nbus = 0\nnode = 20\nbit = 3\n",
       "safety.inputs.x.leg: a limit switch on an I/O module or a GPIO line must say its leg"},
      {"[safety.inputs.x]\nrole = \"door\"\nsource = \"io\"\nbus = 0\nnode = 20\nbit = 3\n", "safety.inputs.x.role"},
      {"[safety.inputs.x]\nrole = \"interlock\"\nsource = \"drive\"\nleg = 7\nbit = 3\n", "safety.inputs.x.leg"},
      {"[safety.inputs.x]\nrole = \"interlock\"\nsource = \"io\"\nbus = 0\nnode = 20\nbit = 8\n", "safety.inputs.x.bit"},
      {"[safety.inputs.a]\nrole = \"interlock\"\nsource = \"io\"\nbus = 0\nnode = 20\nbit = 1\n"
       "[safety.inputs.b]\nrole = \"interlock\"\nsource = \"io\"\nbus = 0\nnode = 20\nbit = 1\n",
       "safety.inputs.b.source: the same line as input \"a\""},
      {"[safety.inputs.x]\nrole = \"power\"\nsource = \"io\"\nbus = 0\nnode = 20\nbit = 3\n",
       "safety.power_hold_time: a power input is configured"},
      {"[safety]\npower_hold_time = 2\n[safety.inputs.x]\nrole = \"power\"\nsource = \"io\"\nbus = 0\nnode = 20\nbit = 3\n",
       "safety.power_hold_time: the UPS holds 2 s, but the park after a mains failure can take"},
      {"[safety.outputs.x]\nrole = \"ready\"\nsource = \"drive\"\nleg = 1\nbit = 0\n", "safety.outputs.x.source"},
      {"[safety]\nbrake_test_every_parks = 10\n", "safety.brake_test_every_parks: counts the parks in brake_test_record"},
      {"[safety]\nbrake_test_every_parks = -1\nbrake_test_record = \"r.toml\"\n", "safety.brake_test_every_parks"},
      {"[safety.inputs.x]\nrole = \"interlock\"\nsource = \"io\"\nbus = 0\nnode = 20\nbit = 3\ncolour = 2\n",
       "safety.inputs.x.colour"},
  };
  for (const Case& c : cases) {
    std::string text = shipped_text();
    append(text, "\n" + c.tables);
    const auto r = parse(text);
    EXPECT_FALSE(r.ok()) << c.tables;
    EXPECT_EQ(count_lines(r.errors, c.want), 1) << "want: " << c.want << "\ngot:\n" << all(r.errors);
  }
}

TEST(RuntimeConfig, EveryKeyIsDocumentedInTheShippedFiles) {
  const auto r = daemon::load_daemon_config(STEWARTD_CONFIG);
  ASSERT_TRUE(r.ok()) << all(r.errors);
  // The lines of `doc` from the header of [table] (a "[table]" or "# [table]"
  // line, or one that starts with it), with the comment block just above it,
  // to the next such header of another table.
  const auto section = [](const std::string& doc, const std::string& table) {
    const std::regex header(R"(^\s*#?\s*\[([A-Za-z0-9_.]+)\])");
    std::istringstream in(doc);
    std::string line, out, comments;
    bool inside = false;
    while (std::getline(in, line)) {
      std::smatch m;
      if (std::regex_search(line, m, header)) {
        inside = m[1] == table;
        if (inside) out += comments;
      }
      if (inside) out += line + "\n";
      comments = !line.empty() && line[0] == '#' ? comments + line + "\n" : std::string();
    }
    return out;
  };
  const std::string shipped = shipped_text(), reference = read_text(STEWART_REFERENCE_CONFIG);
  std::istringstream described(daemon::describe(*r.value));
  std::string line, table, missing;
  int keys = 0;
  while (std::getline(described, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      table = line.substr(1, line.find(']') - 1);
      continue;
    }
    const std::string key = line.substr(0, line.find(' '));
    const bool plant = table.rfind("platform", 0) == 0 || table.rfind("sim", 0) == 0;
    const std::string text = section(plant ? reference : shipped, table);
    ++keys;
    if (!std::regex_search(text, std::regex("(^|[^A-Za-z0-9_])" + key + "([^A-Za-z0-9_]|$)")))
      missing += "\n  [" + table + "] " + key + (plant ? " (platforms/reference.toml)" : " (stewartd.toml)");
  }
  EXPECT_GT(keys, 150);
  EXPECT_TRUE(missing.empty()) << "keys describe() writes that the shipped files do not document:" << missing;
}

// The tables declared as key lists (stewart/config/section.hpp): each key's
// line in the file that documents it (the key, or the key commented out)
// names the key's unit and what it accepts, as the list has them. Empty when
// they match, else what does not.
std::string undocumented(const std::string& text, const std::vector<config::KeyDoc>& docs) {
  std::string wrong;
  for (const config::KeyDoc& k : docs) {
    const std::string found = test::documenting_line(text, k.table, k.name).line;
    if (found.empty()) {
      wrong += "\n  [" + std::string(k.table) + "] " + k.name + ": no line";
      continue;
    }
    if (found.find(k.unit) == std::string::npos) wrong += "\n  [" + std::string(k.table) + "] " + k.name + ": no " + k.unit;
    if (found.find(k.accepted) == std::string::npos)
      wrong += "\n  [" + std::string(k.table) + "] " + k.name + ": does not say " + k.accepted;
  }
  return wrong;
}

TEST(RuntimeConfig, TheShippedFileDocumentsEachListedKeysUnitAndRange) {
  const std::vector<config::KeyDoc> docs = runtime::documented_keys();
  ASSERT_GE(docs.size(), 12u);
  const std::string wrong = undocumented(shipped_text(), docs);
  EXPECT_TRUE(wrong.empty()) << "stewartd.toml does not match the key lists:" << wrong;
}

// [sim] is documented with the reference platform (platforms/reference.toml),
// [can] in the shipped CAN configuration.
TEST(RuntimeConfig, TheBackendsTablesAreDocumentedWithUnitAndRange) {
  const std::string dir = STEWART_CONFIG_DIR;
  const std::vector<config::KeyDoc> sim_docs = sim::documented_keys();
  ASSERT_GE(sim_docs.size(), 14u);
  std::string wrong = undocumented(read_text(dir + "/platforms/reference.toml"), sim_docs);
  EXPECT_TRUE(wrong.empty()) << "platforms/reference.toml does not match the [sim] key lists:" << wrong;
#if defined(STEWART_WITH_CAN)
  const std::vector<config::KeyDoc> can_docs = drives::documented_can_keys();
  ASSERT_GE(can_docs.size(), 17u);
  wrong = undocumented(read_text(dir + "/stewartd-can.toml"), can_docs);
  EXPECT_TRUE(wrong.empty()) << "stewartd-can.toml does not match the [can] key lists:" << wrong;
#endif
}

// [platform] is documented in the reference platform file, every key on its
// own line with its unit and range.
TEST(RuntimeConfig, ThePlatformKeysAreDocumentedWithUnitAndRange) {
  const std::vector<config::KeyDoc> docs = config::documented_platform_keys();
  ASSERT_GE(docs.size(), 20u);
  const std::string wrong = undocumented(read_text(std::string(STEWART_CONFIG_DIR) + "/platforms/reference.toml"), docs);
  EXPECT_TRUE(wrong.empty()) << "platforms/reference.toml does not match the [platform] key lists:" << wrong;
}

TEST(RuntimeConfig, UnknownKeysAreReportedInEveryTableAndAtTheTop) {
  std::string text = shipped_text();
  const int top = insert_after(text, "platform_file =", "frobnicate = 1");
  const int in_loop = insert_after(text, "[loop]", "rate = 500");
#if defined(STEWART_WITH_CAN)
  append(text, "[can]\n");
  const int table = append(text, "bitrat = 1000000\n");
#endif
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(find_error(r.errors, kSource, in_loop, "loop.rate").find("accepted: rate_hz"), std::string::npos);
  EXPECT_NE(find_error(r.errors, kSource, top, "frobnicate").find("unknown key at the top level"),
            std::string::npos);
#if defined(STEWART_WITH_CAN)
  find_error(r.errors, kSource, table, "can.bitrat");
  EXPECT_EQ(r.errors.size(), 3u) << all(r.errors);
#else
  EXPECT_EQ(r.errors.size(), 2u) << all(r.errors);
#endif
}

TEST(RuntimeConfig, MissingPlatformIsReported) {
  std::string text = shipped_text();
  replace_line(text, "platform_file =", "");
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(find_error(r.errors, kSource, 1, "platform").find("missing table [platform]"), std::string::npos);
}

TEST(RuntimeConfig, PlatformFileAndPlatformTableAreExclusive) {
  std::string text = shipped_text();
  const int line = line_of(text, "platform_file =");
  replace_line(text, "[sim.sensor]", "");  // reference.toml has one
  replace_line(text, "latency_cycles = 1", "");
  text += read_text(STEWART_REFERENCE_CONFIG);
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(find_error(r.errors, kSource, line, "platform_file").find("not both"), std::string::npos);
  EXPECT_EQ(r.errors.size(), 1u) << all(r.errors);
}

TEST(RuntimeConfig, ErrorsInThePlatformFileNameThatFile) {
  std::string platform = read_text(STEWART_REFERENCE_CONFIG);
  const int lead = replace_line(platform, "screw_lead =", "screw_lead = -0.01");
  const std::string platform_path = temp_path("bad_platform.toml");
  write_file(platform_path, platform);

  std::string text = shipped_text();
  replace_line(text, "platform_file =", "platform_file = \"" + platform_path + "\"");
  const int rate = replace_line_after(text, "[loop]", "rate_hz =", "rate_hz = 1");
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  find_error(r.errors, platform_path, lead, "platform.actuator.screw_lead");
  find_error(r.errors, kSource, rate, "loop.rate_hz");

  replace_line(text, "platform_file =", "platform_file = \"no/such/platform.toml\"");
  const auto missing = parse(text);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(count_lines(missing.errors, std::string(STEWART_CONFIG_DIR) + "/no/such/platform.toml: cannot open"), 1)
      << all(missing.errors);
  std::filesystem::remove(platform_path);
}

TEST(RuntimeConfig, AllErrorsOfOneFileAreCollectedInFileOrder) {
  std::string text = shipped_text();
  struct Edit {
    const char* prefix;
    const char* replacement;
    const char* key;
  };
  const Edit edits[] = {
      {"type =", "type = \"x\"", "backend.type"},
      {"priority =", "priority = 0", "realtime.priority"},
      {"velocity =", "velocity = -1", "limits.velocity"},
      {"# feedback_jump =", "feedback_jump = 0", "watchdog.feedback_jump"},
      {"settle_time =", "settle_time = nan", "motion.settle_time"},
      {"name = \"proposed\"", "name = \"none\"", "controller.name"},
      {"ring_capacity =", "ring_capacity = 3", "log.ring_capacity"},
  };
  std::vector<int> lines;
  for (const Edit& e : edits) lines.push_back(replace_line(text, e.prefix, e.replacement));
  const int rate = replace_line_after(text, "[loop]", "rate_hz =", "rate_hz = 0");
  append(text, "[controller.pid]\n");
  const int ki = append(text, "Ki = -1\n");
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  for (std::size_t i = 0; i < lines.size(); ++i) find_error(r.errors, kSource, lines[i], edits[i].key);
  find_error(r.errors, kSource, rate, "loop.rate_hz");
  find_error(r.errors, kSource, ki, "controller.pid.Ki");
  EXPECT_EQ(r.errors.size(), lines.size() + 2) << all(r.errors);
  // Ordered by line, like the file.
  int previous = 0;
  for (const auto& e : r.errors) {
    const int n = std::stoi(e.substr(kSource.size() + 1));
    EXPECT_GE(n, previous) << all(r.errors);
    previous = n;
  }
}

TEST(RuntimeConfig, SyntaxErrorIsReportedAlone) {
  std::string text = shipped_text();
  const int line = replace_line(text, "every =", "every = = 3");
  const auto r = parse(text);
  ASSERT_FALSE(r.ok());
  find_error(r.errors, kSource, line, "syntax error");
  EXPECT_EQ(r.errors.size(), 1u) << all(r.errors);
}

void expect_round_trip(const daemon::DaemonConfig& c) {
  const std::string text = daemon::describe(c);
  const auto again = daemon::parse_daemon_config(text, "described.toml");
  ASSERT_TRUE(again.ok()) << all(again.errors) << text;
  daemon::DaemonConfig d = *again.value;
  EXPECT_EQ(d.source, "described.toml");
  d.source = c.source;
  EXPECT_EQ(daemon::describe(d), text);
  // A few fields directly, so a describe() that drops a value cannot hide it.
  EXPECT_EQ(d.platform.geometry.base_joints[3], c.platform.geometry.base_joints[3]);
  EXPECT_EQ(d.platform.neutral.as_vec(), c.platform.neutral.as_vec());
  EXPECT_EQ(d.limits.jerk, c.limits.jerk);
  EXPECT_EQ(d.sim.friction.coulomb, c.sim.friction.coulomb);
  EXPECT_EQ(d.controller.gains.as.p0, c.controller.gains.as.p0);
  EXPECT_EQ(d.controller.gains.proposed.coupling, c.controller.gains.proposed.coupling);
  EXPECT_EQ(d.log.path, c.log.path);
  EXPECT_EQ(d.watchdog.device, c.watchdog.device);
}

TEST(RuntimeConfig, DescribeReadsBackToTheSameConfig) {
  const auto shipped = daemon::load_daemon_config(STEWARTD_CONFIG);
  ASSERT_TRUE(shipped.ok()) << all(shipped.errors);
  expect_round_trip(*shipped.value);

  // Every table away from its default, with values that do not print short.
  std::string text = shipped_text();
#if defined(STEWART_WITH_CAN)
  replace_line(text, "type =", "type = \"can\"");
#endif
  replace_line_after(text, "[loop]", "rate_hz =", "rate_hz = 2500");
  replace_line(text, "enable =", "enable = true");
  replace_line(text, "required =", "required = true");
  replace_line(text, "cpu =", "cpu = 3");
  replace_line(text, "force =", "force = 12345.678");
  replace_line(text, "jerk =", "jerk = [100, 200, 300, 0.1, 0.2, 0.30000000000000004]");
  replace_line(text, "device =", "device = \"/dev/watch\\\"dog\\\\1\"");
  replace_line(text, "reference_park_after =", "reference_park_after = 3.3333333333333335");
  replace_line(text, "name = \"proposed\"", "name = \"as\"");
  replace_line(text, "path =", "path = \"/var/log/stewart d.csv\"");
  replace_line(text, "every =", "every = 7");
  append(text,
         "[controller.as]\nP0 = [1000, 50, 60]\nk0 = 2e4\n[controller.proposed]\ncoupling = \"constant\"\n"
         "force_limit = 1e12\n[controller.pid]\npreload_force = 4000.125\n"
         "[sim]\nrate_hz = 20000\n[sim.friction]\ncoulomb = [1, 2, 3, 4, 5, 6]\n");
  replace_line(text, "latency_cycles = 1", "latency_cycles = 1\nseed = 123456789");  // in the file's [sim.sensor]
  const auto custom = parse(text);
  ASSERT_TRUE(custom.ok()) << all(custom.errors);
  EXPECT_EQ(custom.value->watchdog.device, "/dev/watch\"dog\\1");
  expect_round_trip(*custom.value);
}

TEST(RuntimeConfig, CheckConfigMainPrintsTheConfigOrEveryError) {
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  ASSERT_NE(out, nullptr);
  ASSERT_NE(err, nullptr);
  EXPECT_EQ(daemon::check_config_main(STEWARTD_CONFIG, out, err), 0);
  const std::string printed = read_stream(out);
  EXPECT_TRUE(read_stream(err).empty());
  const auto shipped = daemon::load_daemon_config(STEWARTD_CONFIG);
  ASSERT_TRUE(shipped.ok());
  EXPECT_EQ(printed, daemon::describe(*shipped.value));
  std::fclose(out);
  std::fclose(err);

  std::string text = shipped_text();
  const int priority = replace_line(text, "priority =", "priority = 0");
  const int every = replace_line(text, "every =", "every = 0");
  const std::string bad = temp_path("bad_stewartd.toml");
  write_file(bad, text);
  out = std::tmpfile();
  err = std::tmpfile();
  EXPECT_EQ(daemon::check_config_main(bad, out, err), 2);
  EXPECT_TRUE(read_stream(out).empty());
  const std::string errors = read_stream(err);
  EXPECT_NE(errors.find(bad + ":" + std::to_string(priority) + ": realtime.priority: "), std::string::npos) << errors;
  EXPECT_NE(errors.find(bad + ":" + std::to_string(every) + ": log.every: "), std::string::npos) << errors;
  std::fclose(out);
  std::fclose(err);

  out = std::tmpfile();
  err = std::tmpfile();
  EXPECT_EQ(daemon::check_config_main(temp_path("does_not_exist.toml"), out, err), 2);
  EXPECT_NE(read_stream(err).find("cannot open"), std::string::npos);
  std::fclose(out);
  std::fclose(err);
  std::filesystem::remove(bad);
}

}  // namespace
}  // namespace stewart::runtime
