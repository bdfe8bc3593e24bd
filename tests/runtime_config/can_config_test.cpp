// [can]: defaults from the platform, every key read, each error at its line
// naming what would be accepted (bus specs, leg_bus range, duplicate node ids
// on one bus, ...), the example configs and describe()'s round trip.
#include <string>
#include <vector>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/config_loader.hpp"

namespace stewart::runtime {
namespace {

const std::string kHead = "platform_file = \"platforms/reference.toml\"\n[backend]\ntype = \"can\"\n";

LoadResult<daemon::DaemonConfig> parse(const std::string& can_text) {
  return daemon::parse_daemon_config(kHead + can_text, "can.toml", STEWART_CONFIG_DIR);
}

std::string errors_of(const LoadResult<daemon::DaemonConfig>& r) {
  std::string s;
  for (const auto& e : r.errors) s += e + "\n";
  return s;
}

TEST(CanConfig, DefaultsFollowThePlatform) {
  const auto r = parse("");
  ASSERT_TRUE(r.ok()) << errors_of(r);
  const drives::CanConfig& c = r.value->can;
  EXPECT_EQ(c.buses, std::vector<std::string>{"can0"});
  EXPECT_EQ(c.bitrate, 1000000u);
  EXPECT_DOUBLE_EQ(c.load_limit, 0.8);
  EXPECT_EQ(c.leg_node, (std::array<int, 6>{1, 2, 3, 4, 5, 6}));
  EXPECT_DOUBLE_EQ(c.drive.scaling.lead, r.value->platform.actuator.screw_lead);
  EXPECT_DOUBLE_EQ(c.drive.scaling.rated_torque, 10.0);
  EXPECT_EQ(c.drive.scaling.max_torque_permille, 3000);
  EXPECT_DOUBLE_EQ(c.drive.scaling.counts_per_metre, 13107200);
  EXPECT_DOUBLE_EQ(c.drive.zero_offset[3], r.value->platform.limits.hard_min);
  EXPECT_FALSE(c.lockstep);
  EXPECT_FALSE(c.velocity_pdo);
  EXPECT_EQ(c.velocity_bandwidth_hz, 0.0) << "0: the loop rate / 4";
}

TEST(CanConfig, ReadsEveryKey) {
  const auto r = parse(
      "[can]\nbuses = \"vcan0, socketcan:vcan1\"\nbitrate = 500000\nload_limit = 0.7\n"
      "leg_bus = [0, 0, 0, 1, 1, 1]\nleg_node = [1, 2, 3, 1, 2, 3]\nmaster_node = 100\nheartbeat_ms = 10\n"
      "heartbeat_timeout_ms = 35\nmaster_heartbeat_ms = 15\nsdo_timeout = 0.1\nboot_timeout = 3.0\nlockstep = true\n"
      "lockstep_timeout = 0.5\nvelocity_pdo = true\nvelocity_bandwidth_hz = 80.5\n"
      "[can.drive]\nlead = 0.02\nefficiency = 0.85\nrated_torque = 12.5\nmax_torque_permille = 2500\n"
      "counts_per_metre = 1048576\nzero_offset = [3.0, 3.0, 3.0, 3.1, 3.1, 3.1]\n");
  ASSERT_TRUE(r.ok()) << errors_of(r);
  const drives::CanConfig& c = r.value->can;
  EXPECT_EQ(c.buses, (std::vector<std::string>{"vcan0", "socketcan:vcan1"}));
  EXPECT_EQ(c.bitrate, 500000u);
  EXPECT_EQ(c.leg_bus, (std::array<int, 6>{0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(c.leg_node, (std::array<int, 6>{1, 2, 3, 1, 2, 3}));
  EXPECT_EQ(c.master_node, 100);
  EXPECT_EQ(c.heartbeat_ms, 10u);
  EXPECT_EQ(c.heartbeat_timeout_ms, 35u);
  EXPECT_EQ(c.master_heartbeat_ms, 15u);
  EXPECT_DOUBLE_EQ(c.sdo_timeout, 0.1);
  EXPECT_DOUBLE_EQ(c.boot_timeout, 3.0);
  EXPECT_TRUE(c.lockstep);
  EXPECT_DOUBLE_EQ(c.lockstep_timeout, 0.5);
  EXPECT_TRUE(c.velocity_pdo);
  EXPECT_DOUBLE_EQ(c.velocity_bandwidth_hz, 80.5);
  EXPECT_DOUBLE_EQ(c.drive.scaling.lead, 0.02);
  EXPECT_DOUBLE_EQ(c.drive.scaling.efficiency, 0.85);
  EXPECT_DOUBLE_EQ(c.drive.scaling.rated_torque, 12.5);
  EXPECT_EQ(c.drive.scaling.max_torque_permille, 2500);
  EXPECT_DOUBLE_EQ(c.drive.scaling.counts_per_metre, 1048576);
  EXPECT_DOUBLE_EQ(c.drive.zero_offset[4], 3.1);
}

struct Bad {
  const char* name;
  const char* text;
  const char* error;  // a substring of the one error
};

class CanConfigErrors : public ::testing::TestWithParam<Bad> {};

TEST_P(CanConfigErrors, AreReportedAtTheirLine) {
  const Bad b = GetParam();
  const auto r = parse(b.text);
  ASSERT_FALSE(r.ok()) << b.name;
  ASSERT_EQ(r.errors.size(), 1u) << errors_of(r);
  EXPECT_NE(r.errors[0].find(b.error), std::string::npos) << r.errors[0];
  EXPECT_EQ(r.errors[0].rfind("can.toml:", 0), 0u) << r.errors[0];
}

INSTANTIATE_TEST_SUITE_P(
    Can, CanConfigErrors,
    ::testing::Values(
        Bad{"bus_spec", "[can]\nbuses = \"vcan0, tcp:x\"\nleg_bus = [0,0,0,1,1,1]\n",
            "can.toml:5: can.buses: bus 1 \"tcp:x\" has an unknown transport \"tcp\"; accepted: comma-separated \"IFNAME\", "
            "\"socketcan:IFNAME\" or \"udp:PATH\""},
        Bad{"bus_empty_udp", "[can]\nbuses = \"udp:\"\n", "bus 0 \"udp:\" needs a directory after \"udp:\""},
        Bad{"bus_long_name", "[can]\nbuses = \"averyveryverylongname\"\n", "is not an interface name (1..15 characters"},
        Bad{"bus_twice", "[can]\nbuses = \"vcan0, vcan0\"\n", "bus \"vcan0\" is named twice"},
        Bad{"bus_array", "[can]\nbuses = [\"vcan0\"]\n", "can.buses"},
        Bad{"leg_bus_range", "[can]\nbuses = \"vcan0, vcan1\"\nleg_bus = [0, 0, 0, 1, 1, 2]\n",
            "can.toml:6: can.leg_bus: leg 5 names bus 2 but buses has 2 (\"vcan0\", ...): each entry must be in [0, 1]"},
        Bad{"leg_bus_int", "[can]\nleg_bus = [0, 0, 0, 0, 0, 0.5]\n", "entry 5 must be an integer in [0, 63], got 0.5"},
        Bad{"duplicate_node", "[can]\nbuses = \"vcan0, vcan1\"\nleg_bus = [0, 0, 0, 1, 1, 1]\nleg_node = [1, 2, 3, 1, 3, 3]\n",
            "can.toml:7: can.leg_node: legs 4 and 5 are both node 3 on bus \"vcan1\": node ids must be unique per bus"},
        Bad{"node_range", "[can]\nleg_node = [1, 2, 3, 4, 5, 128]\n", "can.leg_node"},
        Bad{"master_node", "[can]\nmaster_node = 3\n", "must differ from every drive's node id; leg 2 is node 3"},
        Bad{"unused_bus", "[can]\nbuses = \"vcan0, vcan1\"\n", "bus 1 \"vcan1\" has no leg"},
        Bad{"heartbeat", "[can]\nheartbeat_ms = 50\nheartbeat_timeout_ms = 50\n", "must be > heartbeat_ms = 50"},
        Bad{"load_limit", "[can]\nload_limit = 1.5\n", "can.load_limit"},
        Bad{"bitrate", "[can]\nbitrate = 2000000\n", "can.bitrate"},
        Bad{"velocity_bandwidth", "[can]\nvelocity_bandwidth_hz = -10\n", "can.toml:5: can.velocity_bandwidth_hz"},
        Bad{"velocity_bandwidth_type", "[can]\nvelocity_bandwidth_hz = \"fast\"\n", "can.velocity_bandwidth_hz"},
        Bad{"unknown_key", "[can]\nbitrat = 500000\n", "can.bitrat"},
        Bad{"sdo_retries", "[can]\nsdo_retries = 11\n", "can.sdo_retries"},
        Bad{"drive_efficiency", "[can.drive]\nefficiency = 0\n", "can.drive.efficiency"},
        Bad{"drive_torque_limit", "[can.drive]\nmax_torque_permille = 40000\n", "can.drive.max_torque_permille"},
        Bad{"zero_offset_fit", "[can.drive]\nzero_offset = 500.0\n", "do not fit in the drive's 32-bit position count"},
        Bad{"guard_timeout", "[can]\nmaster_heartbeat_ms = 60\n[can.drive]\ndrive_watches_master = \"node-guarding\"\n",
            "can.heartbeat_timeout_ms: must be > master_heartbeat_ms = 60 with node-guarded drives"},
        Bad{"watch_name", "[can.drive]\ndrive_watches_master = \"guarding\"\n",
            "can.toml:5: can.drive.drive_watches_master: must be one of \"heartbeat\", \"node-guarding\", \"none\", got \"guarding\""},
        Bad{"watch_count", "[can.drive]\ndrive_watches_master = [\"none\", \"none\"]\n",
            "can.drive.drive_watches_master: expected one of \"heartbeat\", \"node-guarding\", \"none\" or an array of 6 of them"},
        Bad{"watch_entry", "[can.drive]\ndrive_watches_master = [\"none\", \"none\", \"none\", \"none\", \"none\", 5]\n",
            "can.drive.drive_watches_master[5]: expected one of \"heartbeat\", \"node-guarding\", \"none\", got"}),
    [](const ::testing::TestParamInfo<Bad>& p) { return std::string(p.param.name); });

TEST(CanConfig, HowEachDriveWatchesTheMasterIsOneChoiceOrSix) {
  const auto d = parse("");
  ASSERT_TRUE(d.ok()) << errors_of(d);
  for (const auto& w : d.value->can.drive.watches_master) EXPECT_EQ(w, "heartbeat");
  const auto r = parse("[can.drive]\ndrive_watches_master = [\"heartbeat\", \"none\", \"heartbeat\", \"heartbeat\", \"heartbeat\", \"none\"]\n");
  ASSERT_TRUE(r.ok()) << errors_of(r);
  EXPECT_EQ(r.value->can.drive.watches_master[1], "none");
  EXPECT_EQ(r.value->can.drive.watches_master[5], "none");
  EXPECT_EQ(r.value->can.drive.watches_master[0], "heartbeat");
  const std::string text = daemon::describe(*r.value);
  EXPECT_NE(text.find("drive_watches_master = [\"heartbeat\", \"none\", \"heartbeat\", \"heartbeat\", \"heartbeat\", \"none\"]"),
            std::string::npos)
      << text;
  const auto all = parse("[can.drive]\ndrive_watches_master = \"none\"\n");
  ASSERT_TRUE(all.ok()) << errors_of(all);
  for (const auto& w : all.value->can.drive.watches_master) EXPECT_EQ(w, "none");
}

// [can.drive] dcf: the shipped profile of the simulated drive, relative to
// the configuration file; [can.drive.sdo] adds one-off writes, typed by the
// profile or by a prefix.
TEST(CanConfig, ADriveProfileAndOneOffWritesBecomeBootWrites) {
  const auto r = parse("[can.drive]\ndcf = \"drives/stewart-drive-sim.dcf\"\n[can.drive.sdo]\n\"0x2000:2\" = \"7\"\n"
                       "\"0x6072:0\" = \"u16:2500\"\n");
  ASSERT_TRUE(r.ok()) << errors_of(r);
  const auto& w = r.value->can.drive.boot_writes;
  ASSERT_EQ(w.size(), 4u);
  EXPECT_EQ(w[0].index, 0x2000);
  EXPECT_EQ(w[0].origin.find(std::string(STEWART_CONFIG_DIR) + "/drives/stewart-drive-sim.dcf:"), 0u) << w[0].origin;
  EXPECT_EQ(w[2].data_type, canopen::dtype::kUint32) << "typed by the profile";
  EXPECT_EQ(w[2].text, "7");
  EXPECT_EQ(w[3].data_type, canopen::dtype::kUint16);
  EXPECT_EQ(w[3].origin, "[can.drive.sdo] \"0x6072:0\"");
  // describe() gives both back, and they load again.
  const std::string text = daemon::describe(*r.value);
  EXPECT_NE(text.find("dcf = \"drives/stewart-drive-sim.dcf\""), std::string::npos) << text;
  EXPECT_NE(text.find("[can.drive.sdo]\n\"0x2000:2\" = \"7\"\n\"0x6072:0\" = \"u16:2500\""), std::string::npos) << text;
  const auto back = daemon::parse_daemon_config(text, "described.toml", STEWART_CONFIG_DIR);
  ASSERT_TRUE(back.ok()) << errors_of(back);
  EXPECT_EQ(back.value->can.drive.boot_writes.size(), 4u);
}

TEST(CanConfig, BadOneOffWritesAreNamed) {
  const auto r = parse("[can.drive.sdo]\n\"0x2000\" = \"u8:1\"\n\"0x2000:1\" = \"7\"\n\"0x2000:2\" = \"x16:7\"\n"
                       "\"0x1600:1\" = \"u32:0\"\n\"0x2000:3\" = \"u8:300\"\n");
  ASSERT_EQ(r.errors.size(), 5u) << errors_of(r);
  EXPECT_NE(r.errors[0].find("can.toml:5: can.drive.sdo.0x2000: is not an object address; expected \"0xINDEX:SUB\""), std::string::npos)
      << r.errors[0];
  EXPECT_NE(r.errors[1].find("\"7\" has no type (no dcf gives it); accepted: \"TYPE:VALUE\""), std::string::npos) << r.errors[1];
  EXPECT_NE(r.errors[2].find("unknown type \"x16\""), std::string::npos) << r.errors[2];
  EXPECT_NE(r.errors[3].find("is a PDO object: the master maps the PDOs itself"), std::string::npos) << r.errors[3];
  EXPECT_NE(r.errors[4].find("\"u8:300\": 300 does not fit UNSIGNED8 [0, 255]"), std::string::npos) << r.errors[4];
}

TEST(CanConfig, AProfileTheMasterCannotUseIsRefusedAtItsLines) {
  const std::string dir = std::filesystem::path(::testing::TempDir()).lexically_normal().string() + "stewart-can-config";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/bad.eds");
    f << "[6071]\nParameterName=Target torque\nDataType=0x0003\nAccessType=ro\nPDOMapping=1\n";
  }
  const auto r = daemon::parse_daemon_config(kHead + "[can.drive]\ndcf = \"" + dir + "/bad.eds\"\n", "can.toml", STEWART_CONFIG_DIR);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(errors_of(r).find("can.toml:5: can.drive.dcf: the drive cannot run: " + dir + "/bad.eds:1: object 0x6071 sub 0 (target "
                              "torque, in RPDO1) is not writable (AccessType ro)"),
            std::string::npos)
      << errors_of(r);
  EXPECT_NE(errors_of(r).find(dir + "/bad.eds: object 0x6040 sub 0 (controlword, in RPDO1) is missing"), std::string::npos) << errors_of(r);
  const auto missing = parse("[can.drive]\ndcf = \"no/such.dcf\"\n");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(errors_of(missing).find("can.toml:5: can.drive.dcf: " + std::string(STEWART_CONFIG_DIR) + "/no/such.dcf: cannot open the file"),
            std::string::npos)
      << errors_of(missing);
}

TEST(CanConfig, ExampleConfigsLoad) {
  for (const char* name : {"stewartd-can.toml", "stewartd-can-udp.toml"}) {
    const auto r = daemon::load_daemon_config(std::string(STEWART_CONFIG_DIR) + "/" + name);
    ASSERT_TRUE(r.ok()) << name << "\n" << errors_of(r);
    EXPECT_EQ(r.value->backend, "can") << name;
  }
  const auto r = daemon::load_daemon_config(std::string(STEWART_CONFIG_DIR) + "/stewartd-can.toml");
  EXPECT_EQ(r.value->can.buses, (std::vector<std::string>{"vcan0", "vcan1"}));
  EXPECT_EQ(r.value->can.leg_bus, (std::array<int, 6>{0, 0, 0, 1, 1, 1}));
}

TEST(CanConfig, TheShippedDefaultStaysOnTheSimBackend) {
  const auto r = daemon::load_daemon_config(std::string(STEWART_CONFIG_DIR) + "/stewartd.toml");
  ASSERT_TRUE(r.ok()) << errors_of(r);
  EXPECT_EQ(r.value->backend, "sim");
}

TEST(CanConfig, DescribeRoundTrips) {
  const auto r = parse(
      "[can]\nbuses = \"udp:/tmp/x, vcan1\"\nleg_bus = [1, 0, 1, 0, 1, 0]\nvelocity_pdo = true\nvelocity_bandwidth_hz = 0.1\n");
  ASSERT_TRUE(r.ok()) << errors_of(r);
  const std::string text = daemon::describe(*r.value);
  EXPECT_NE(text.find("buses = \"udp:/tmp/x, vcan1\""), std::string::npos) << text;
  const auto back = daemon::parse_daemon_config(text, "described.toml", STEWART_CONFIG_DIR);
  ASSERT_TRUE(back.ok()) << errors_of(back);
  EXPECT_EQ(back.value->can.buses, r.value->can.buses);
  EXPECT_EQ(back.value->can.leg_bus, r.value->can.leg_bus);
  EXPECT_EQ(back.value->can.velocity_pdo, true);
  EXPECT_EQ(back.value->can.velocity_bandwidth_hz, 0.1);
  // describe() -> parse -> describe() gives the same text (past its first line, which names the source).
  const std::string again = daemon::describe(*back.value);
  EXPECT_EQ(again.substr(again.find('\n')), text.substr(text.find('\n')));
  EXPECT_EQ(back.value->can.drive.zero_offset, r.value->can.drive.zero_offset);
}

}  // namespace
}  // namespace stewart::runtime
