// stewart-drive-sim through the real binary on the user-space bus (udp:DIR in
// a temporary directory), talked to from the test with a can::Transport:
// boot-up of six drives, an SDO read of 0x1000, PDOs after NMT start and
// SYNC, SIGTERM exits 0 with the summary; a CiA 401 module (--io-module)
// booting, answering, taking its outputs, in the --record-inputs record;
// bad arguments exit 2.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "stewart/can/transport.hpp"
#include "stewart/canopen/canopen.hpp"

extern char** environ;

namespace {

using namespace std::chrono_literals;
using stewart::can::Frame;
namespace co = stewart::canopen;

struct TempDir {
  std::string path;
  TempDir() {
    std::string t = (std::filesystem::temp_directory_path() / "dsimXXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

pid_t spawn(const std::vector<std::string>& args, const std::string& err_file) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Exit status, or -1 if it did not exit within `limit`.
int wait_exit(pid_t pid, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    std::this_thread::sleep_for(10ms);
  }
  return -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Frames until pred says stop or the time is up.
template <class Pred>
bool receive_until(stewart::can::Transport& t, std::chrono::milliseconds limit, Pred pred) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    t.wait(5'000'000);
    Frame f;
    while (t.receive(f))
      if (pred(f)) return true;
  }
  return false;
}

// Under qemu or ASan everything is slower: generous limits, never sleeps as sync.
constexpr auto kLimit = 20s;

TEST(DriveSimProgram, BootsAnswersSdoRunsPdosAndExitsZeroOnSigterm) {
  TempDir dir;
  const std::string spec = "udp:" + dir.path;
  stewart::can::OpenResult bus = stewart::can::open_transport(spec);
  ASSERT_TRUE(bus.ok()) << bus.error;
  const std::string err = dir.path + "/stderr.txt";
  const pid_t pid = spawn({STEWART_DRIVE_SIM_BIN, "--config", STEWART_SOURCE_CONFIG, "--bus", spec, "--exit-after-idle", "30"}, err);
  ASSERT_GT(pid, 0);

  std::set<std::uint32_t> booted;
  EXPECT_TRUE(receive_until(*bus.transport, kLimit, [&](const Frame& f) {
    if (f.id >= 0x701 && f.id <= 0x706 && f.len == 1 && f.data[0] == 0x00) booted.insert(f.id);
    return booted.size() == 6;
  })) << "boot-up messages seen: " << booted.size() << "\n" << slurp(err);

  // SDO read of 0x1000 from node 1.
  ASSERT_EQ(bus.transport->send(co::sdo_upload(1, 0x1000, 0)), stewart::can::SendStatus::kSent);
  Frame reply;
  EXPECT_TRUE(receive_until(*bus.transport, kLimit, [&](const Frame& f) {
    reply = f;
    return f.id == 0x581;
  }));
  EXPECT_EQ(reply, Frame::make(0x581, {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));

  // Operational, one SYNC: TPDO1 from each of the six drives.
  ASSERT_EQ(bus.transport->send(co::nmt(co::NmtCommand::kStart, 0)), stewart::can::SendStatus::kSent);
  ASSERT_EQ(bus.transport->send(co::sync_frame()), stewart::can::SendStatus::kSent);
  std::set<std::uint32_t> tpdos;
  EXPECT_TRUE(receive_until(*bus.transport, kLimit, [&](const Frame& f) {
    const co::CobInfo c = co::classify(f.id);
    if (c.kind == co::CobKind::kTpdo) tpdos.insert(f.id);
    return tpdos.size() == 6;
  })) << "TPDOs seen: " << tpdos.size();

  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  EXPECT_EQ(wait_exit(pid, kLimit), 0);
  const std::string text = slurp(err);
  EXPECT_NE(text.find("stewart-drive-sim: ready: bus 0 " + spec + " (legs 1,2,3,4,5,6 = nodes 1,2,3,4,5,6);"), std::string::npos) << text;
  EXPECT_NE(text.find("stewart-drive-sim: exiting: 1 SYNC cycles"), std::string::npos) << text;
}

// A module at node 20 (two input groups, one output group): its boot-up
// next to the drives', 0x1000 = 0x000F0191 (CiA 401), its inputs closed;
// operational, an RPDO1 (power-on type 255: taken on reception) sets its
// outputs, which the second record (rec-io.csv) and the summary show.
TEST(DriveSimProgram, RunsAnIoModuleAndRecordsItsOutputs) {
  TempDir dir;
  const std::string spec = "udp:" + dir.path;
  stewart::can::OpenResult bus = stewart::can::open_transport(spec);
  ASSERT_TRUE(bus.ok()) << bus.error;
  const std::string err = dir.path + "/stderr.txt";
  const std::string rec = dir.path + "/rec.csv";
  const pid_t pid = spawn({STEWART_DRIVE_SIM_BIN, "--config", STEWART_SOURCE_CONFIG, "--bus", spec, "--exit-after-idle", "30",
                           "--io-module", "0:20:2:1", "--record-inputs", rec},
                          err);
  ASSERT_GT(pid, 0);
  std::set<std::uint32_t> booted;
  EXPECT_TRUE(receive_until(*bus.transport, kLimit, [&](const Frame& f) {
    if (f.len == 1 && f.data[0] == 0x00 && (f.id == 0x714 || (f.id >= 0x701 && f.id <= 0x706))) booted.insert(f.id);
    return booted.size() == 7;
  })) << "boot-up messages seen: " << booted.size() << "\n" << slurp(err);
  auto sdo = [&](const Frame& request, std::uint32_t reply_id) {
    EXPECT_EQ(bus.transport->send(request), stewart::can::SendStatus::kSent);
    Frame reply;
    EXPECT_TRUE(receive_until(*bus.transport, kLimit, [&](const Frame& f) {
      reply = f;
      return f.id == reply_id;
    }));
    return reply;
  };
  EXPECT_EQ(sdo(co::sdo_upload(20, 0x1000, 0), 0x594), Frame::make(0x594, {0x43, 0x00, 0x10, 0x00, 0x91, 0x01, 0x0F, 0x00}));
  EXPECT_EQ(sdo(co::sdo_upload(20, 0x6000, 2), 0x594), Frame::make(0x594, {0x4F, 0x00, 0x60, 0x02, 0xFF, 0x00, 0x00, 0x00}));
  ASSERT_EQ(bus.transport->send(co::nmt(co::NmtCommand::kStart, 0)), stewart::can::SendStatus::kSent);
  Frame inputs;
  EXPECT_TRUE(receive_until(*bus.transport, kLimit, [&](const Frame& f) {
    inputs = f;
    return f.id == 0x194;
  })) << "TPDO1 at NMT start";
  EXPECT_EQ(inputs, Frame::make(0x194, {0xFF, 0xFF}));
  ASSERT_EQ(bus.transport->send(Frame::make(0x214, {0x05})), stewart::can::SendStatus::kSent);
  // The RPDO taken: read back by SDO (the same process handles both in order).
  EXPECT_EQ(sdo(co::sdo_upload(20, 0x6200, 1), 0x594), Frame::make(0x594, {0x4F, 0x00, 0x62, 0x01, 0x05, 0x00, 0x00, 0x00}));
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  EXPECT_EQ(wait_exit(pid, kLimit), 0);
  const std::string text = slurp(err);
  EXPECT_NE(text.find(" I/O module node 20 on bus 0 (2 input group(s), 1 output group(s));"), std::string::npos) << text;
  EXPECT_NE(text.find("stewart-drive-sim: I/O module node 20 on bus 0: operational,"), std::string::npos) << text;
  EXPECT_NE(text.find("outputs 0x05\n"), std::string::npos) << text;
  std::istringstream io(slurp(dir.path + "/rec-io.csv"));
  std::vector<std::string> lines;
  for (std::string l; std::getline(io, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 3u) << slurp(dir.path + "/rec-io.csv");
  EXPECT_EQ(lines[0], "t,clock,bus,node,outputs,cause");
  EXPECT_NE(lines[1].find(",0,20,0x00,power-on"), std::string::npos) << lines[1];
  EXPECT_NE(lines[2].find(",0,20,0x05,rpdo"), std::string::npos) << lines[2];
}

TEST(DriveSimProgram, ExitsZeroAfterIdle) {
  TempDir dir;
  const std::string err = dir.path + "/stderr.txt";
  const pid_t pid = spawn({STEWART_DRIVE_SIM_BIN, "--config", STEWART_SOURCE_CONFIG, "--bus", "udp:" + dir.path, "--exit-after-idle", "0.3"}, err);
  ASSERT_GT(pid, 0);
  EXPECT_EQ(wait_exit(pid, kLimit), 0);
  EXPECT_NE(slurp(err).find("stewart-drive-sim: idle, exiting: 0 SYNC cycles"), std::string::npos) << slurp(err);
}

TEST(DriveSimProgram, BadArgumentsExitTwoWithAPreciseMessage) {
  TempDir dir;
  const std::string err = dir.path + "/stderr.txt";
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--fault", "melt@1"}, "stewart-drive-sim: --fault melt@1: unknown kind 'melt' (accepted: drop, delay, heartbeat-stop, drive-fault, silent, bus-off, glitch, seize, gain, "
                                "no-object, no-boot-up, slow-enable, drift, input, io-input, io-silent, undervoltage, brake-slip, dc-link)"},
      {{"--fault", "drop@1:9"}, "stewart-drive-sim: --fault drop@1:9: leg '9' must be 1..6"},
      {{"--leg-bus", "0,0,0,1,1,1"}, "stewart-drive-sim: leg 4 is on bus 1, but 1 bus(es) are given (--bus / [can] buses)"},
      {{"--leg-node", "1,1,2,3,4,5"}, "stewart-drive-sim: legs 1 and 2 are both node 1 on bus 0 (nodes must be unique per bus)"},
      {{"--config", dir.path + "/missing.toml"}, "missing.toml"},
      {{"--io-module", "0:1"}, "stewart-drive-sim: --io-module 0:1: node 1 on bus 0 is leg 1's drive"},
      {{"--io-module", "1:20"}, "stewart-drive-sim: --io-module 1:20: bus 1, but 1 bus(es) are given (--bus / [can] buses)"},
      {{"--io-module", "0:20:9"}, "stewart-drive-sim: --io-module 0:20:9: input groups '9' must be 1..8 (0x6000 sub 0)"},
      {{"--io-module", "0:20:1:9"}, "stewart-drive-sim: --io-module 0:20:1:9: output groups '9' must be 0..8 (0x6200 sub 0)"},
      {{"--io-module", "0:128"}, "stewart-drive-sim: --io-module 0:128: node '128' must be 1..127"},
      {{"--io-module", "20"}, "stewart-drive-sim: --io-module 20: expected BUS:NODE[:GROUPS_IN[:GROUPS_OUT]]"},
      {{"--io-module", "0:20", "--io-module", "0:20:2"}, "stewart-drive-sim: --io-module 0:20:2: node 20 on bus 0 is already a module"},
      {{"--io-module", "0:20", "--fault", "io-silent@1:21"}, "stewart-drive-sim: --fault io-silent@1:21: no I/O module is node 21 (--io-module BUS:NODE)"},
      {{"--io-module", "0:20:2", "--fault", "io-input@1:20:3.0"},
       "stewart-drive-sim: --fault io-input@1:20:3.0: module node 20 has 2 input group(s) (--io-module BUS:NODE:GROUPS_IN)"},
      {{"--fault", "input@1:2:40"}, "stewart-drive-sim: --fault input@1:2:40: bit '40' must be 0..31 (of 0x60FD)"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {STEWART_DRIVE_SIM_BIN, "--bus", "udp:" + dir.path};
    if (c.args[0] != "--config") args.insert(args.end(), {"--config", STEWART_SOURCE_CONFIG});
    args.insert(args.end(), c.args.begin(), c.args.end());
    const pid_t pid = spawn(args, err);
    ASSERT_GT(pid, 0);
    EXPECT_EQ(wait_exit(pid, kLimit), 2) << c.args[0] << " " << c.args.back();
    EXPECT_NE(slurp(err).find(c.message), std::string::npos) << slurp(err);
  }
}

}  // namespace
