// stewart-can through the real binary, as separate processes on a
// user-space bus in a temporary directory: dump prints what send, gen and
// error put on the bus, in candump -L format; bad arguments exit 2 with a
// precise message; SIGTERM ends a dump cleanly.
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string line;
  while (std::getline(ss, line)) v.push_back(line);
  return v;
}

class ToolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "stewart-can-tool-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    bus_ = "udp:" + (dir_ / "bus0").string();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Starts stewart-can with args; stdout and stderr go to files named by tag.
  pid_t spawn(const std::vector<std::string>& args, const std::string& tag) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int out = ::open((dir_ / (tag + ".out")).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      const int err = ::open((dir_ / (tag + ".err")).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      ::dup2(out, 1);
      ::dup2(err, 2);
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(STEWART_CAN_TOOL));
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(STEWART_CAN_TOOL, argv.data());
      ::_exit(127);
    }
    return pid;
  }
  static int wait_exit(pid_t pid) {
    int status = 0;
    if (::waitpid(pid, &status, 0) != pid) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  int run(const std::vector<std::string>& args, const std::string& tag) { return wait_exit(spawn(args, tag)); }
  std::string out(const std::string& tag) const { return slurp(dir_ / (tag + ".out")); }
  std::string err(const std::string& tag) const { return slurp(dir_ / (tag + ".err")); }

  std::size_t bus_sockets() const {
    std::size_t n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir_ / "bus0", ec))
      if (e.path().extension() == ".sock") ++n;
    return n;
  }
  // A dump is on the bus once its socket exists (then it sees every frame sent after).
  void wait_for_sockets(std::size_t n) const {
    for (int i = 0; i < 1000 && bus_sockets() < n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_GE(bus_sockets(), n) << "stewart-can dump did not open " << bus_;
  }

  fs::path dir_;
  std::string bus_;
};

const std::regex kLine(R"(\((\d{10})\.(\d{6})\) bus0 ([0-9A-F]{3}|[0-9A-F]{8})#(R[0-8]?|([0-9A-F]{2}){0,8}))");

TEST_F(ToolTest, DumpPrintsWhatSendSendsInCandumpFormat) {
  const pid_t dump = spawn({"dump", bus_, "--count", "4", "--timeout", "30"}, "dump");
  wait_for_sockets(1);
  ASSERT_EQ(run({"send", bus_, "123#DEADBEEF", "1ABCDEF0#01.02", "7FF#R", "000#"}, "send"), 0) << err("send");
  ASSERT_EQ(wait_exit(dump), 0) << err("dump");
  const auto got = lines(out("dump"));
  ASSERT_EQ(got.size(), 4u) << out("dump");
  const char* frames[] = {"123#DEADBEEF", "1ABCDEF0#0102", "7FF#R", "000#"};
  const long long now = static_cast<long long>(std::time(nullptr));
  for (std::size_t i = 0; i < got.size(); ++i) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(got[i], m, kLine)) << got[i];
    EXPECT_LE(std::llabs(std::stoll(m[1]) - now), 120) << got[i];
    EXPECT_EQ(got[i].substr(got[i].find(") ") + 2), std::string("bus0 ") + frames[i]);
  }
  EXPECT_EQ(bus_sockets(), 0u);  // both processes removed their sockets
}

TEST_F(ToolTest, DumpSeesEveryGeneratedFrameInOrderAndTheSeedRepeats) {
  const pid_t d1 = spawn({"dump", bus_, "--count", "25", "--timeout", "60"}, "d1");
  wait_for_sockets(1);
  ASSERT_EQ(run({"gen", bus_, "--count", "25", "--gap-us", "2000", "--id-range", "180-1FF", "--seed", "7"}, "gen1"), 0)
      << err("gen1");
  ASSERT_EQ(wait_exit(d1), 0) << err("d1");
  EXPECT_NE(err("gen1").find("seed 7"), std::string::npos);
  const pid_t d2 = spawn({"dump", bus_, "--count", "25", "--timeout", "60"}, "d2");
  wait_for_sockets(1);
  ASSERT_EQ(run({"gen", bus_, "--count", "25", "--gap-us", "2000", "--id-range", "180-1FF", "--seed", "7"}, "gen2"), 0)
      << err("gen2");
  ASSERT_EQ(wait_exit(d2), 0) << err("d2");
  const auto a = lines(out("d1")), b = lines(out("d2"));
  ASSERT_EQ(a.size(), 25u);
  ASSERT_EQ(b.size(), 25u);
  std::set<std::size_t> lengths;
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(a[i], m, kLine)) << a[i];
    const unsigned long id = std::stoul(m[3], nullptr, 16);
    EXPECT_GE(id, 0x180u);
    EXPECT_LE(id, 0x1FFu);
    lengths.insert(m[4].length() / 2);
    EXPECT_EQ(a[i].substr(a[i].find(") ")), b[i].substr(b[i].find(") ")));  // same seed, same frames
  }
  EXPECT_GT(lengths.size(), 3u);  // random lengths
}

TEST_F(ToolTest, ErrorFramesReachADumpOnTheUserSpaceBus) {
  const pid_t dump = spawn({"dump", bus_, "--count", "3", "--timeout", "30"}, "dump");
  wait_for_sockets(1);
  ASSERT_EQ(run({"error", bus_, "bus-off"}, "e1"), 0) << err("e1");
  ASSERT_EQ(run({"error", bus_, "passive"}, "e2"), 0) << err("e2");
  ASSERT_EQ(run({"error", bus_, "restarted"}, "e3"), 0) << err("e3");
  ASSERT_EQ(wait_exit(dump), 0) << err("dump");
  const auto got = lines(out("dump"));
  ASSERT_EQ(got.size(), 3u);
  EXPECT_NE(got[0].find(" bus0 20000040#0000000000000000"), std::string::npos) << got[0];
  EXPECT_NE(got[1].find(" bus0 20000004#0030000000000000"), std::string::npos) << got[1];
  EXPECT_NE(got[2].find(" bus0 20000100#0000000000000000"), std::string::npos) << got[2];
}

TEST_F(ToolTest, DumpFiltersAndCountsATimeout) {
  const pid_t dump = spawn({"dump", bus_, "--count", "2", "--timeout", "30", "--filter", "180:780"}, "dump");
  wait_for_sockets(1);
  ASSERT_EQ(run({"send", bus_, "201#01", "181#02", "701#05", "1FF#03"}, "send"), 0) << err("send");
  ASSERT_EQ(wait_exit(dump), 0) << err("dump");
  const auto got = lines(out("dump"));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_NE(got[0].find("bus0 181#02"), std::string::npos);
  EXPECT_NE(got[1].find("bus0 1FF#03"), std::string::npos);
  EXPECT_EQ(run({"dump", bus_, "--count", "1", "--timeout", "0.2"}, "quiet"), 1);
  EXPECT_NE(err("quiet").find("0 of 1 frames within 0.2 s"), std::string::npos) << err("quiet");
}

TEST_F(ToolTest, SigtermEndsADumpCleanly) {
  const pid_t dump = spawn({"dump", bus_}, "dump");
  wait_for_sockets(1);
  ::kill(dump, SIGTERM);
  EXPECT_EQ(wait_exit(dump), 0) << err("dump");
  EXPECT_EQ(bus_sockets(), 0u);
}

TEST_F(ToolTest, LatencyMeasuresBothWaysAndLeavesNoSockets) {
  ASSERT_EQ(run({"latency", bus_, "--count", "200"}, "lat"), 0) << err("lat");
  const auto got = lines(out("lat"));
  ASSERT_EQ(got.size(), 2u) << out("lat");
  EXPECT_EQ(got[0].rfind("send -> receive, two transports in one process: n=200 min=", 0), 0u) << got[0];
  EXPECT_EQ(got[1].rfind("round trip to an echoing process: n=200 min=", 0), 0u) << got[1];
  EXPECT_EQ(bus_sockets(), 0u);
}

TEST_F(ToolTest, BadArgumentsExit2WithAPreciseMessage) {
  EXPECT_EQ(run({"send", bus_, "12#00"}, "a"), 2);
  EXPECT_NE(err("a").find("'12#00': the id must be 3 hex digits"), std::string::npos) << err("a");
  EXPECT_EQ(run({"send", bus_, "123#ABC"}, "b"), 2);
  EXPECT_NE(err("b").find("whole bytes"), std::string::npos) << err("b");
  EXPECT_EQ(run({"error", "socketcan:vcan0", "bus-off"}, "c"), 2);
  EXPECT_NE(err("c").find("user space cannot send error frames there"), std::string::npos) << err("c");
  EXPECT_EQ(run({"error", bus_, "on-fire"}, "d"), 2);
  EXPECT_NE(err("d").find("unknown error 'on-fire'; expected bus-off, passive or restarted"), std::string::npos) << err("d");
  EXPECT_EQ(run({"gen", bus_, "--gap-us", "10"}, "e"), 2);
  EXPECT_NE(err("e").find("--count"), std::string::npos) << err("e");
  EXPECT_EQ(run({"gen", bus_, "--count", "1", "--gap-us", "1", "--id-range", "7FF-100"}, "f"), 2);
  EXPECT_NE(err("f").find("--id-range '7FF-100'"), std::string::npos) << err("f");
  EXPECT_EQ(run({"dump", bus_, "--filter", "12x"}, "g"), 2);
  EXPECT_NE(err("g").find("--filter '12x': expected ID:MASK"), std::string::npos) << err("g");
  EXPECT_EQ(run({"frobnicate"}, "h"), 2);
  EXPECT_EQ(run({"dump", "udp:"}, "i"), 1);
  EXPECT_NE(err("i").find("no directory after 'udp:'"), std::string::npos) << err("i");
}

}  // namespace
