// stewartctl drives stewartd over real UDP on loopback (sim backend, wall-clock
// time): the paper trajectory streamed at 60 Hz is engaged, tracked and parked,
// with the tracking error reported; MDA cues go through the on-board washout;
// a flood of 10 000 hostile packets during a stream is rejected and counted,
// and the platform stays inside its limits.
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <netinet/in.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "stewart/model/platform.hpp"

namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("stewart-host-test-" + std::to_string(getpid()));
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

int free_udp_port() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  close(fd);
  return ntohs(a.sin_port);
}

struct Rig {
  fs::path config, key, log, err;
  int port = 0, telemetry = 0;
};

Rig make_setup(const std::string& name) {
  Rig s;
  s.key = temp_dir() / (name + ".key");
  {
    std::ofstream f(s.key, std::ios::binary);
    std::random_device rd;
    for (int i = 0; i < 32; ++i) f.put(static_cast<char>(rd() & 0xff));
  }
  chmod(s.key.c_str(), 0600);
  s.port = free_udp_port();
  s.telemetry = free_udp_port();
  s.config = temp_dir() / (name + ".toml");
  s.log = temp_dir() / (name + ".csv");
  s.err = temp_dir() / (name + ".err");
  std::ofstream f(s.config);
  f << "platform_file = \"" << STEWART_CONFIG_DIR << "/platforms/reference.toml\"\n"
    << "[motion]\nengage_velocity = 0.4\nengage_acceleration = 2.0\n"
    << "[host]\nenable = true\nbind_address = \"127.0.0.1\"\nport = " << s.port << "\nkey_file = \"" << s.key.string()
    << "\"\nrequire_auth = true\nallow = \"127.0.0.1\"\ntelemetry_to = \"127.0.0.1:" << s.telemetry << "\"\n"
    << "telemetry_rate_hz = 50\n";
  return s;
}

pid_t start_stewartd(const Rig& s) {
  const std::string cmd = std::string(STEWARTD) + " --no-status --speed 1 --config " + s.config.string() + " --log " +
                          s.log.string() + " 2>" + s.err.string();
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), nullptr);
    _exit(127);
  }
  for (int k = 0; k < 200; ++k) {
    if (slurp(s.err).find("listening on") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return pid;
}

int stop_stewartd(pid_t pid) {
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct CtlResult {
  int rc = -1;
  std::string out;
};

CtlResult run(const std::string& args, const std::string& name) {
  const fs::path o = temp_dir() / (name + ".out");
  const int status = std::system((std::string(STEWARTCTL) + " " + args + " >" + o.string() + " 2>&1").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(o)};
}

std::string ctl(const Rig& s) {
  return "--config " + s.config.string() + " --telemetry-port " + std::to_string(s.telemetry);
}

double number_after(const std::string& text, const std::string& what) {
  const auto p = text.find(what);
  if (p == std::string::npos) return -1.0;
  return std::stod(text.substr(p + what.size()));
}

struct Log {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t col(const std::string& n) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == n) return i;
    ADD_FAILURE() << "no column " << n;
    return 0;
  }
};

Log read_log(const fs::path& p) {
  Log log;
  std::ifstream f(p);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (log.header.empty())
      log.header = cells;
    else
      log.rows.push_back(cells);
  }
  return log;
}

// The states the log went through. The first cycle always enters PARKED
// (from BOOT) before it takes commands: a first row (t = 0) already ENGAGING
// took an engage received before the loop started, parked first.
std::vector<std::string> states(const Log& log) {
  std::vector<std::string> s;
  const auto c = log.col("state");
  if (!log.rows.empty() && log.rows.front()[log.col("t")] == "0" && log.rows.front()[c] == "ENGAGING") s.push_back("PARKED");
  for (const auto& r : log.rows)
    if (s.empty() || s.back() != r[c]) s.push_back(r[c]);
  return s;
}

// While ENGAGED (the host's setpoints drive): measured legs inside the soft
// limits, measured and reference pose inside the [limits] pose box (the
// defaults); every row: legs inside the hard limits.
void expect_inside_limits(const Log& log) {
  const stewart::PlatformDescription p = stewart::reference_platform();
  const double lo[6] = {-0.5, -0.5, 1.6, -0.35, -0.35, -0.5}, hi[6] = {0.5, 0.5, 3.3, 0.35, 0.35, 0.5};
  const char* axes[6] = {"X", "Y", "Z", "alpha", "beta", "gamma"};
  double qmin = 1e9, qmax = -1e9;
  int bad = 0;
  int outside_hard = 0;
  std::size_t engaged = 0;
  for (const auto& r : log.rows) {
    for (int i = 1; i <= 6; ++i) {
      const double q = std::stod(r[log.col("q" + std::to_string(i))]);
      if (q < p.limits.hard_min || q > p.limits.hard_max) ++outside_hard;
    }
    if (r[log.col("state")] != "ENGAGED") continue;
    ++engaged;
    for (int i = 1; i <= 6; ++i) {
      const double q = std::stod(r[log.col("q" + std::to_string(i))]);
      qmin = std::min(qmin, q);
      qmax = std::max(qmax, q);
    }
    for (int i = 0; i < 6; ++i) {
      for (const std::string& n : {std::string(axes[i]), std::string(axes[i]) + "d"}) {
        const double x = std::stod(r[log.col(n)]);
        if (x < lo[i] || x > hi[i]) ++bad;
      }
    }
  }
  std::printf("[ host ] legs while ENGAGED (%zu rows): %.4f .. %.4f m (soft limits %.3f .. %.3f)\n", engaged, qmin, qmax,
              p.limits.soft_min, p.limits.soft_max);
  EXPECT_GT(engaged, 5000u);
  EXPECT_EQ(outside_hard, 0);
  EXPECT_GE(qmin, p.limits.soft_min);
  EXPECT_LE(qmax, p.limits.soft_max);
  EXPECT_EQ(bad, 0) << "pose samples outside the pose box";
}

TEST(HostLink, StewartctlStreamsThePaperTrajectoryAt60HzAndStewartdTracksIt) {
  const Rig s = make_setup("stream");
  const pid_t pid = start_stewartd(s);
  const CtlResult r = run(ctl(s) + " stream paper --rate 60 --engage --park-at-end", "stream");
  const int rc = stop_stewartd(pid);
  const std::string err = slurp(s.err);
  std::printf("[ host ] %s[ host ] %s", r.out.c_str(), err.c_str());
  ASSERT_EQ(r.rc, 0) << r.out;
  ASSERT_EQ(rc, 0) << err;
  EXPECT_NE(r.out.find("streamed 601 setpoints of paper at 60 Hz"), std::string::npos) << r.out;
  const double dq_mm = number_after(err, "max|dq| while tracking ");
  const double overruns = number_after(err, "cycles), ");
  std::printf("[ host ] tracking error over the 60 Hz stream: max|dq| %.3f mm; overruns %.0f\n", dq_mm, overruns);
  ::testing::Test::RecordProperty("max_abs_dq_mm", std::to_string(dq_mm));
  EXPECT_GE(dq_mm, 0.0);
  EXPECT_LT(dq_mm, 3.0);  // measured 0.5-0.6 mm on the shared 2-core VM
  EXPECT_NE(err.find("rejected 0;"), std::string::npos) << err;
  const Log log = read_log(s.log);
  const std::vector<std::string> want{"PARKED", "ENGAGING", "ENGAGED", "PARKING", "PARKED"};
  EXPECT_EQ(states(log), want);
  expect_inside_limits(log);
}

// MDA on our own protocol: `stewartctl mda braking` engages, streams cue
// packets (specific force, angular rate) at 60 Hz through stewartd's
// on-board washout, parks. The measured platform surges and tilts as the
// washout alone does for that manoeuvre (stewart-washout: 168.4 mm,
// 11.76 deg, the telemetry sampling it at 50 Hz).
TEST(HostLink, MdaCuesOnOurProtocolGoThroughTheOnBoardWashout) {
  const Rig s = make_setup("mda");
  const pid_t pid = start_stewartd(s);
  const CtlResult r = run(ctl(s) + " mda braking --rate 60", "mda");
  const int rc = stop_stewartd(pid);
  const std::string err = slurp(s.err);
  std::printf("[ host ] %s[ host ] %s", r.out.c_str(), err.c_str());
  ASSERT_EQ(r.rc, 0) << r.out;
  ASSERT_EQ(rc, 0) << err;
  EXPECT_NE(r.out.find("streamed 961 cue packets of braking"), std::string::npos) << r.out;
  const double surge_mm = number_after(r.out, "surge up to ");
  const double pitch_deg = number_after(r.out, "pitch up to ");
  EXPECT_NEAR(surge_mm, 168.4, 10.0) << r.out;
  EXPECT_NEAR(pitch_deg, 11.76, 0.5) << r.out;
  EXPECT_NE(err.find("accepted 961 setpoints"), std::string::npos) << err;
  EXPECT_EQ(err.find("FAULT"), std::string::npos) << err;
  const Log log = read_log(s.log);
  const std::vector<std::string> want{"PARKED", "ENGAGING", "ENGAGED", "PARKING", "PARKED"};
  EXPECT_EQ(states(log), want);
  expect_inside_limits(log);
}

TEST(HostLink, TenThousandHostilePacketsDuringAStreamAreRejectedAndCounted) {
  const Rig s = make_setup("hostile");
  const pid_t pid = start_stewartd(s);
  CtlResult stream;
  std::thread streamer([&] { stream = run(ctl(s) + " stream paper --rate 60 --engage --park-at-end", "hostile-stream"); });
  std::this_thread::sleep_for(std::chrono::seconds(3));  // engaged by now (about 2 s)
  const CtlResult h = run("--config " + s.config.string() + " hostile --count 10000 --rate 2500", "hostile");
  streamer.join();
  const int rc = stop_stewartd(pid);
  const std::string err = slurp(s.err);
  std::printf("[ host ] %s[ host ] %s[ host ] %s", h.out.c_str(), stream.out.c_str(), err.c_str());
  ASSERT_EQ(h.rc, 0) << h.out;
  ASSERT_EQ(stream.rc, 0) << stream.out;
  ASSERT_EQ(rc, 0) << err;
  EXPECT_NE(err.find("rejected 10000 ("), std::string::npos) << err;
  for (const char* reason : {"too-short", "bad-length", "bad-magic", "bad-version", "bad-flags", "bad-command", "bad-tag",
                             "replayed", "non-finite", "velocity", "outside-pose-box", "outside-leg-limits"})
    EXPECT_NE(err.find(std::string(reason) + " "), std::string::npos) << reason << " not counted: " << err;
  EXPECT_EQ(err.find("stale"), std::string::npos) << err;
  EXPECT_EQ(err.find("queue-full"), std::string::npos) << err;
  const double overruns = number_after(err, "cycles), ");
  const double dq_mm = number_after(err, "max|dq| while tracking ");
  std::printf("[ host ] with the flood: max|dq| %.3f mm; overruns %.0f\n", dq_mm, overruns);
  EXPECT_LT(dq_mm, 3.0);  // measured 0.5-0.6 mm on the shared 2-core VM
  EXPECT_EQ(err.find("FAULT"), std::string::npos) << err;
  const Log log = read_log(s.log);
  const std::vector<std::string> want{"PARKED", "ENGAGING", "ENGAGED", "PARKING", "PARKED"};
  EXPECT_EQ(states(log), want);
  expect_inside_limits(log);
}

TEST(HostLink, MissingKeyFileIsAConfigErrorAndNothingIsEnabled) {
  Rig s = make_setup("nokey");
  fs::remove(s.key);
  const int status = std::system((std::string(STEWARTD) + " --no-status --config " + s.config.string() + " 2>" +
                                  s.err.string()).c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string err = slurp(s.err);
  EXPECT_NE(err.find("host.key_file: cannot read key file \"" + s.key.string() + "\""), std::string::npos) << err;
  EXPECT_NE(err.find("nothing was enabled"), std::string::npos) << err;
}

TEST(HostLink, StewartctlUsageErrorsExitTwo) {
  EXPECT_EQ(run("command fly", "usage1").rc, 2);
  EXPECT_EQ(run("--host nowhere command park", "usage2").rc, 2);
  const CtlResult r = run("stream /nonexistent.csv", "usage3");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("/nonexistent.csv"), std::string::npos) << r.out;
}

}  // namespace
