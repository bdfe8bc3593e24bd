// [host]: the shipped defaults, every key's errors at its line, the key file
// (missing, unreadable, too short, too open: precise errors naming it), the
// auth default by bind address, and describe()'s loadable [host] table.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "../config/config_test_util.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/config_loader.hpp"

namespace stewart::runtime {
namespace {

using config::test::all;
using config::test::find_error;

const std::string kSource = "stewartd.toml";

std::string base_text() {
  return std::string("platform_file = \"") + STEWART_CONFIG_DIR + "/platforms/reference.toml\"\n";
}

LoadResult<daemon::DaemonConfig> parse(const std::string& host_table) {
  return daemon::parse_daemon_config(base_text() + "[host]\n" + host_table, kSource, STEWART_CONFIG_DIR);
}

std::string key_file(const std::string& name, std::size_t bytes, mode_t mode = 0600) {
  const auto p = std::filesystem::temp_directory_path() / ("stewart_hostcfg_" + std::to_string(getpid()) + "_" + name);
  {
    std::ofstream f(p, std::ios::binary);
    for (std::size_t i = 0; i < bytes; ++i) f.put(static_cast<char>(i * 7 + 1));
  }
  chmod(p.c_str(), mode);
  return p.string();
}

TEST(HostConfig, ShippedFileHasTheHostInterfaceOff) {
  const auto r = daemon::load_daemon_config(STEWART_CONFIG_DIR "/stewartd.toml");
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const HostConfig& h = r.value->host;
  EXPECT_FALSE(h.enable);
  EXPECT_EQ(h.bind_address, "127.0.0.1");
  EXPECT_EQ(h.port, 7410);
  EXPECT_FALSE(h.require_auth);  // loopback
  EXPECT_TRUE(h.key.empty());
  EXPECT_EQ(h.replay_window, 64u);
  EXPECT_EQ(h.telemetry_rate_hz, 50.0);
}

TEST(HostConfig, EveryKeyIsRead) {
  const std::string key = key_file("full", 40);
  const auto r = parse("enable = true\nbind_address = \"0.0.0.0\"\nport = 9000\nkey_file = \"" + key +
                       "\"\nallow = \"10.0.0.5, 192.168.1.0/24\"\nreplay_window = 128\ninterpolation_delay = 0.03\n"
                       "max_extrapolation = 0.02\nmax_velocity_ratio = 1.5\ntelemetry_to = \"10.0.0.5:9001\"\n"
                       "telemetry_reply = true\ntelemetry_rate_hz = 100\n");
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const HostConfig& h = r.value->host;
  EXPECT_TRUE(h.enable);
  EXPECT_TRUE(h.require_auth);  // not loopback: the default is true
  EXPECT_EQ(h.port, 9000);
  EXPECT_EQ(h.key.size(), 40u);
  ASSERT_EQ(h.allow_parsed.size(), 2u);
  EXPECT_TRUE(h.allow_parsed[0].matches(0x0a000005));
  EXPECT_FALSE(h.allow_parsed[0].matches(0x0a000006));
  EXPECT_TRUE(h.allow_parsed[1].matches(0xc0a801fe));
  EXPECT_FALSE(h.allow_parsed[1].matches(0xc0a802fe));
  EXPECT_EQ(h.telemetry_ip, 0x0a000005u);
  EXPECT_EQ(h.telemetry_port, 9001);
  EXPECT_EQ(h.replay_window, 128u);
  EXPECT_TRUE(h.telemetry_reply);
}

TEST(HostConfig, NonLoopbackWithoutAKeyIsRefused) {
  const auto r = parse("enable = true\nbind_address = \"0.0.0.0\"\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(find_error(r.errors, kSource, 2, "host.key_file").find("required by default"), std::string::npos) << all(r.errors);
  const auto r2 = parse("enable = true\nrequire_auth = true\n");
  ASSERT_FALSE(r2.ok());
  find_error(r2.errors, kSource, 4, "host.require_auth");
  // Disabled, it needs no key (and describe() of such a config loads back).
  EXPECT_TRUE(parse("bind_address = \"254.0.0.1\"\nrequire_auth = true\n").ok());
  EXPECT_TRUE(parse("enable = true\nbind_address = \"0.0.0.0\"\nrequire_auth = false\n").ok());
}

// protocol = "moog" has no authentication: refused without an allow list
// or on 0.0.0.0, at the key's line, unless insecure_ok; no key is needed,
// and require_auth is refused with it; an unknown protocol names the two.
TEST(HostConfig, TheMoogProtocolNeedsAnAllowListAndABoundInterface) {
  const auto none = parse("enable = true\nprotocol = \"moog\"\nbind_address = \"192.168.1.10\"\n");
  ASSERT_FALSE(none.ok());
  EXPECT_NE(find_error(none.errors, kSource, 4, "host.protocol").find("give [host] allow"), std::string::npos) << all(none.errors);
  const auto any = parse("enable = true\nprotocol = \"moog\"\nbind_address = \"0.0.0.0\"\nallow = \"10.0.0.5\"\n");
  ASSERT_FALSE(any.ok());
  EXPECT_NE(find_error(any.errors, kSource, 5, "host.bind_address").find("every interface"), std::string::npos) << all(any.errors);
  const auto ok = parse("enable = true\nprotocol = \"moog\"\nbind_address = \"192.168.1.10\"\nport = 991\nallow = \"192.168.1.20\"\n");
  ASSERT_TRUE(ok.ok()) << all(ok.errors);
  EXPECT_EQ(ok.value->host.protocol, "moog");
  EXPECT_FALSE(ok.value->host.require_auth) << "nothing to authenticate";
  EXPECT_TRUE(parse("enable = true\nprotocol = \"moog\"\nbind_address = \"0.0.0.0\"\ninsecure_ok = true\n").ok());
  const auto auth = parse("enable = true\nprotocol = \"moog\"\nrequire_auth = true\nallow = \"127.0.0.1\"\n");
  ASSERT_FALSE(auth.ok());
  EXPECT_NE(find_error(auth.errors, kSource, 5, "host.require_auth").find("no authentication"), std::string::npos) << all(auth.errors);
  const auto unknown = parse("enable = true\nprotocol = \"mcis\"\n");
  ASSERT_FALSE(unknown.ok());
  const std::string e = find_error(unknown.errors, kSource, 4, "host.protocol");
  EXPECT_NE(e.find("stewart"), std::string::npos) << e;
  EXPECT_NE(e.find("moog"), std::string::npos) << e;
}

TEST(HostConfig, KeyFileProblemsNameTheFile) {
  const auto missing = parse("key_file = \"/nonexistent/host.key\"\n");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(find_error(missing.errors, kSource, 3, "host.key_file").find("cannot read key file \"/nonexistent/host.key\": No such file"),
            std::string::npos);
  const std::string short_key = key_file("short", 31);
  const auto too_short = parse("key_file = \"" + short_key + "\"\n");
  ASSERT_FALSE(too_short.ok());
  EXPECT_NE(find_error(too_short.errors, kSource, 3, "host.key_file").find("holds 31 bytes; a key must be 32..4096 bytes"),
            std::string::npos);
  const std::string open_key = key_file("open", 32, 0644);
  const auto too_open = parse("key_file = \"" + open_key + "\"\n");
  ASSERT_FALSE(too_open.ok());
  EXPECT_NE(find_error(too_open.errors, kSource, 3, "host.key_file").find("(mode 644); chmod 600 it"), std::string::npos);
  const auto dir = parse("key_file = \"/tmp\"\n");
  ASSERT_FALSE(dir.ok());
  EXPECT_NE(find_error(dir.errors, kSource, 3, "host.key_file").find("not a regular file"), std::string::npos);
}

TEST(HostConfig, RelativeKeyFileIsResolvedAgainstTheConfigsDirectory) {
  const std::string key = key_file("rel", 32);
  const std::filesystem::path p(key);
  const auto r = daemon::parse_daemon_config(base_text() + "[host]\nkey_file = \"" + p.filename().string() + "\"\n",
                                      (p.parent_path() / "x.toml").string());
  ASSERT_TRUE(r.ok()) << all(r.errors);
  EXPECT_EQ(r.value->host.key_file, key);
}

struct BadHostValue {
  const char* line;
  const char* key;
  const char* message_part;
};

class HostConfigBadValue : public ::testing::TestWithParam<BadHostValue> {};

TEST_P(HostConfigBadValue, IsReportedAtItsLineAndKey) {
  const BadHostValue& b = GetParam();
  const auto r = parse(std::string("enable = false\n") + b.line + "\n");
  ASSERT_FALSE(r.ok()) << b.line;
  EXPECT_NE(find_error(r.errors, kSource, 4, std::string("host.") + b.key).find(b.message_part), std::string::npos)
      << all(r.errors);
}

INSTANTIATE_TEST_SUITE_P(
    EveryKey, HostConfigBadValue,
    ::testing::Values(BadHostValue{"telemetry_reply = 1", "telemetry_reply", "true or false"},
                      BadHostValue{"bind_address = \"localhost\"", "bind_address", "IPv4 address"},
                      BadHostValue{"bind_address = \"1.2.3.256\"", "bind_address", "IPv4 address"},
                      BadHostValue{"port = 70000", "port", "65535"},
                      BadHostValue{"allow = \"10.0.0.0/33\"", "allow", "\"10.0.0.0/33\""},
                      BadHostValue{"allow = \"10.0.0.1, nope\"", "allow", "\"nope\""},
                      BadHostValue{"replay_window = 0", "replay_window", "1"},
                      BadHostValue{"replay_window = 2048", "replay_window", "1024"},
                      BadHostValue{"interpolation_delay = -0.1", "interpolation_delay", "[0, 1]"},
                      BadHostValue{"max_extrapolation = 2", "max_extrapolation", "[0, 1]"},
                      BadHostValue{"max_velocity_ratio = 0.5", "max_velocity_ratio", ">= 1"},
                      BadHostValue{"telemetry_to = \"127.0.0.1\"", "telemetry_to", "ADDR:PORT"},
                      BadHostValue{"telemetry_to = \"127.0.0.1:0\"", "telemetry_to", "ADDR:PORT"},
                      BadHostValue{"telemetry_rate_hz = 0", "telemetry_rate_hz", "(0, 1000]"},
                      BadHostValue{"telemetry_rate_hz = 2000", "telemetry_rate_hz", "(0, 1000]"},
                      BadHostValue{"frobnicate = 1", "frobnicate", "unknown key"}));

TEST(HostConfig, DescribeWritesALoadableHostTable) {
  const std::string key = key_file("describe", 32);
  const auto r = parse("enable = true\nport = 0\nkey_file = \"" + key +
                       "\"\nallow = \"127.0.0.1, 10.0.0.0/8\"\ntelemetry_to = \"127.0.0.1:7411\"\ninterpolation_delay = 0.1\n");
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const std::string text = daemon::describe(*r.value);
  EXPECT_NE(text.find("[host]\nenable = true\n"), std::string::npos) << text;
  const auto back = daemon::parse_daemon_config(text, "described.toml");
  ASSERT_TRUE(back.ok()) << all(back.errors) << text;
  EXPECT_EQ(daemon::describe(*back.value).substr(daemon::describe(*back.value).find("[host]")), text.substr(text.find("[host]")));
  EXPECT_EQ(back.value->host.key, r.value->host.key);
  EXPECT_EQ(back.value->host.allow, r.value->host.allow);
}

}  // namespace
}  // namespace stewart::runtime

namespace stewart::runtime {
namespace {

const std::string kStringFormat = "format = \"<255><255><Axis1a><Axis2a><Axis3a><Axis4a><Axis5a><Axis6a><10><13>\"\n";

// [host] protocol lists several, each on its own port; [host.string] is
// read with its defaults (mid scale at neutral, the pose box), and each of
// its mistakes is reported at its line and key with what is accepted.
TEST(HostConfig, SeveralProtocolsEachOnItsOwnPort) {
  const auto r = parse("enable = true\nprotocol = [\"stewart\", \"string\", \"moog\"]\nport = 7410\nallow = \"127.0.0.1\"\n"
                       "[host.moog]\nport = 991\n[host.string]\nport = 4123\n" + kStringFormat);
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const HostConfig& h = r.value->host;
  EXPECT_EQ(h.protocols, (std::vector<std::string>{"stewart", "string", "moog"}));
  EXPECT_EQ(h.protocol, "stewart");
  EXPECT_EQ(h.stewart_port, 7410);
  EXPECT_EQ(h.moog_port, 991);
  EXPECT_EQ(h.string.port, 4123);
  EXPECT_EQ(h.string.bits, 16);
  // The default span of a DOF: the pose box, symmetric about neutral.
  const double n = r.value->platform.neutral.position.z();
  const double half = std::min(r.value->limits.pose_max(2) - n, n - r.value->limits.pose_min(2));
  EXPECT_DOUBLE_EQ(h.string.min[2], -half);
  EXPECT_DOUBLE_EQ(h.string.max[2], half);
  // describe() writes what loads back the same.
  const std::string text = daemon::describe(*r.value);
  const auto back = daemon::parse_daemon_config(text, "described.toml");
  ASSERT_TRUE(back.ok()) << all(back.errors) << text;
  const std::string again = daemon::describe(*back.value);
  EXPECT_EQ(again.substr(again.find("[host]")), text.substr(text.find("[host]")));

  const auto first = parse("enable = true\nprotocol = \"string\"\nallow = \"127.0.0.1\"\n[host.string]\nport = 4123\n" + kStringFormat);
  ASSERT_FALSE(first.ok());
  EXPECT_NE(find_error(first.errors, kSource, 7, "host.string.port").find("listens on [host] port"), std::string::npos)
      << all(first.errors);
  const auto missing = parse("enable = true\nprotocol = [\"stewart\", \"moog\"]\nallow = \"127.0.0.1\"\n");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(find_error(missing.errors, kSource, 4, "host.protocol").find("[host.moog] port"), std::string::npos) << all(missing.errors);
  const auto same = parse("enable = true\nprotocol = [\"stewart\", \"moog\"]\nport = 991\nallow = \"127.0.0.1\"\n[host.moog]\nport = 991\n");
  ASSERT_FALSE(same.ok());
  EXPECT_NE(all(same.errors).find("both listen on UDP port 991"), std::string::npos) << all(same.errors);
  const auto twice = parse("protocol = [\"stewart\", \"stewart\"]\n");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(find_error(twice.errors, kSource, 3, "host.protocol[1]").find("listed twice"), std::string::npos) << all(twice.errors);
  const auto unknown = parse("protocol = [\"stewart\", \"simtools\"]\n");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(find_error(unknown.errors, kSource, 3, "host.protocol[1]").find("\"string\""), std::string::npos) << all(unknown.errors);
}

TEST(HostConfig, TheStringProtocolsMistakesAreReportedAtTheirLine) {
  auto string_only = [](const std::string& table) {
    return parse("enable = true\nprotocol = \"string\"\nallow = \"127.0.0.1\"\n[host.string]\n" + table);
  };
  EXPECT_TRUE(string_only(kStringFormat + "engage = \"first-frame\"\n").ok());
  // Alone and engaged by an operator: nothing could engage it.
  const auto alone = string_only(kStringFormat);
  ASSERT_FALSE(alone.ok());
  EXPECT_NE(find_error(alone.errors, kSource, 4, "host.protocol").find("nothing could engage the base"), std::string::npos)
      << all(alone.errors);
  const auto no_format = string_only("engage = \"first-frame\"\n");
  ASSERT_FALSE(no_format.ok());
  EXPECT_NE(all(no_format.errors).find("host.string.format"), std::string::npos) << all(no_format.errors);
  const auto bad_format = string_only("format = \"<255><Axis9a>\"\nengage = \"first-frame\"\n");
  ASSERT_FALSE(bad_format.ok());
  EXPECT_NE(find_error(bad_format.errors, kSource, 7, "host.string.format").find("<Axis1a> .. <Axis6a>"), std::string::npos)
      << all(bad_format.errors);
  const auto bits = string_only(kStringFormat + "bits = 12\nengage = \"first-frame\"\n");
  ASSERT_FALSE(bits.ok());
  EXPECT_NE(find_error(bits.errors, kSource, 8, "host.string.bits").find("8, 16 or 24 (whole bytes)"), std::string::npos)
      << all(bits.errors);
  EXPECT_TRUE(string_only("format = \"X<Axis1a><10>\"\nencoding = \"decimal\"\nbits = 10\nengage = \"first-frame\"\n").ok());
  const auto mixed = string_only(kStringFormat + "axes = [\"leg1\", \"sway\", \"heave\", \"roll\", \"pitch\", \"yaw\"]\n"
                                                 "engage = \"first-frame\"\n");
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(find_error(mixed.errors, kSource, 8, "host.string.axes").find("mixes pose DOFs and leg lengths"), std::string::npos)
      << all(mixed.errors);
  const auto serial = string_only(kStringFormat + "transport = \"serial\"\nengage = \"first-frame\"\n");
  ASSERT_FALSE(serial.ok());
  EXPECT_NE(find_error(serial.errors, kSource, 8, "host.string.transport").find("needs device"), std::string::npos)
      << all(serial.errors);
  const auto flat = string_only(kStringFormat + "min = 0.1\nmax = 0.1\nengage = \"first-frame\"\n");
  ASSERT_FALSE(flat.ok());
  EXPECT_NE(all(flat.errors).find("max must differ from min"), std::string::npos) << all(flat.errors);
  // Over UDP it has no authentication, like moog: an allow list is needed.
  const auto open = parse("enable = true\nprotocol = \"string\"\n[host.string]\n" + kStringFormat + "engage = \"first-frame\"\n");
  ASSERT_FALSE(open.ok());
  EXPECT_NE(find_error(open.errors, kSource, 4, "host.protocol").find("give [host] allow"), std::string::npos) << all(open.errors);
  // On a serial port, no network: no allow list needed.
  EXPECT_TRUE(parse("enable = true\nprotocol = \"string\"\n[host.string]\n" + kStringFormat +
                    "transport = \"serial\"\ndevice = \"/dev/ttyUSB0\"\nengage = \"first-frame\"\n")
                  .ok());
}

}  // namespace
}  // namespace stewart::runtime
