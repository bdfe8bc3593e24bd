// The stewart-platform tool, run as a real process: exit status 0 and a full
// dump for a valid file (which reads back as the same platform), exit status 2
// and every error line on stderr for a bad file or bad usage.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "config_test_util.hpp"
#include "stewart/config/platform_config.hpp"
#include "stewart/model/dynamics.hpp"

namespace stewart::config {
namespace {

namespace fs = std::filesystem;

struct ToolRun {
  int status = -1;
  std::string out, err;
};

fs::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path d = fs::path(::testing::TempDir()) / (std::string("stewart_cli_") + info->name());
  fs::create_directories(d);
  return d;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

ToolRun run(const std::string& args) {
  const fs::path d = temp_dir();
  const std::string out = (d / "stdout").string(), err = (d / "stderr").string();
  const std::string cmd = shell_quote(STEWART_PLATFORM_EXE) + " " + args + " >" + shell_quote(out) + " 2>" +
                          shell_quote(err);
  const int raw = std::system(cmd.c_str());
  ToolRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = test::read_text(out);
  r.err = test::read_text(err);
  return r;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

TEST(Cli, ReferenceConfigPrintsThePlatformAndExitsZero) {
  const ToolRun r = run(std::string("--config ") + shell_quote(STEWART_REFERENCE_CONFIG));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const PlatformDescription ref = reference_platform();
  EXPECT_NE(r.out.find("# force limit [N]: " + format_number(ref.actuator.force_limit())), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("# neutral leg lengths [m]: "), std::string::npos);
  EXPECT_NE(r.out.find("# park leg lengths [m]: "), std::string::npos);
  const LegVec f = Dynamics(ref.geometry, ref.mass).static_forces(ref.neutral);
  EXPECT_NE(r.out.find("# static leg forces at neutral [N]: [" + format_number(f(0))), std::string::npos) << r.out;
}

TEST(Cli, PrintedPlatformReadsBackAsTheSamePlatform) {
  const ToolRun r = run(std::string("--config ") + shell_quote(STEWART_REFERENCE_CONFIG));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto back = parse_platform(r.out, "printed.toml");
  ASSERT_TRUE(back.ok()) << test::all(back.errors) << r.out;
  const PlatformDescription ref = reference_platform();
  for (std::size_t i = 0; i < static_cast<std::size_t>(kLegs); ++i) {
    EXPECT_LT((back.value->geometry.base_joints[i] - ref.geometry.base_joints[i]).norm(), 1e-12);
    EXPECT_LT((back.value->geometry.top_joints[i] - ref.geometry.top_joints[i]).norm(), 1e-12);
  }
  EXPECT_EQ(back.value->mass.lower.com_from_joint, ref.mass.lower.com_from_joint);
  EXPECT_EQ(back.value->actuator.counts_per_metre, ref.actuator.counts_per_metre);
  EXPECT_EQ(back.value->park.as_vec(), ref.park.as_vec());
}

TEST(Cli, CheckOnlyValidates) {
  const ToolRun r = run(std::string("--check --config ") + shell_quote(STEWART_REFERENCE_CONFIG));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, std::string(STEWART_REFERENCE_CONFIG) + ": ok\n");
}

TEST(Cli, BadConfigPrintsEveryErrorAndExitsTwo) {
  const std::string path = std::string(STEWART_CONFIG_TEST_DATA) + "/many_errors.toml";
  const auto expected = load_platform(path);
  ASSERT_FALSE(expected.ok());
  for (const char* flags : {"", "--check "}) {
    const ToolRun r = run(std::string(flags) + "--config " + shell_quote(path));
    EXPECT_EQ(r.status, 2) << flags;
    EXPECT_TRUE(r.out.empty()) << r.out;
    for (const auto& e : expected.errors) EXPECT_NE(r.err.find(e + "\n"), std::string::npos) << e << "\n" << r.err;
  }
}

TEST(Cli, EachKindOfErrorExitsTwoWithFileLineKey) {
  struct Case {
    const char* prefix;
    const char* replacement;
    const char* key;
  };
  const Case cases[] = {
      {"mass = 1216.9", "mass = -3", "platform.bodies.platform.mass"},
      {"gravity = 9.81", "gravity = nan", "platform.gravity"},
      {"rated_torque", "rated_torque = inf", "platform.actuator.rated_torque"},
      {"efficiency", "efficiency = 'x'", "platform.actuator.efficiency"},
      {"soft_max", "soft_max = 4.8", "platform.legs.hard_max"},
      {"neutral = ", "neutral = [0, 0, 4.5, 0, 0, 0]", "platform.poses.neutral"},
      {"top_angles_deg", "top_angles_deg = [-50.0, 50.0, 70.0, 170.0, -50.0, -70.0]", "platform.geometry.top_angles_deg"},
      {"coulomb = ", "coulomb = -1", "sim.friction.coulomb"},
      {"rate_hz", "rate_hz = 1000\nrate_hz = 2000", "syntax error"},
  };
  int n = 0;
  for (const Case& c : cases) {
    std::string text = test::reference_text();
    int line = test::replace_line(text, c.prefix, c.replacement);
    if (std::string(c.key) == "platform.legs.hard_max") line = test::line_of(text, "hard_max");
    if (std::string(c.key) == "syntax error") ++line;  // the second definition
    const std::string path = write_temp("case" + std::to_string(n++) + ".toml", text);
    const ToolRun r = run("--config " + shell_quote(path));
    EXPECT_EQ(r.status, 2) << c.replacement;
    const std::string prefix = path + ":" + std::to_string(line) + ": " + c.key + ": ";
    EXPECT_TRUE(r.err.starts_with(prefix)) << "want prefix " << prefix << "\ngot\n" << r.err;
  }
}

TEST(Cli, UnknownTopLevelTableIsAnErrorForTheWholeFileCheck) {
  std::string text = test::reference_text();
  text += "\n[simm]\nrate_hz = 1000.0\n";
  const int line = static_cast<int>(test::split_lines(text).size()) - 1;
  const std::string path = write_temp("typo.toml", text);
  const ToolRun r = run("--check --config " + shell_quote(path));
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.err.starts_with(path + ":" + std::to_string(line) + ": simm: unknown key at the top level")) << r.err;
}

TEST(Cli, MissingFileExitsTwo) {
  const ToolRun r = run("--config /nonexistent/x.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.err.starts_with("/nonexistent/x.toml: cannot open the file: ")) << r.err;
}

TEST(Cli, BadUsageExitsTwo) {
  for (const char* args : {"", "--config", "--bogus", "--config a.toml extra"}) {
    const ToolRun r = run(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_FALSE(r.err.empty()) << args;
  }
  EXPECT_EQ(run("--help").status, 0);
}

}  // namespace
}  // namespace stewart::config
