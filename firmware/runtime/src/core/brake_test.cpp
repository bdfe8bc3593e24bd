// The holding-brake test (see brake_test.hpp).
#include "stewart/runtime/brake_test.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <span>
#include <sstream>

#include "stewart/model/dynamics.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/runtime/safety.hpp"

namespace stewart::runtime {

namespace {
std::size_t u(int i) { return static_cast<std::size_t>(i); }
}  // namespace

std::string BrakeTestReport::text() const {
  if (!error.empty() && !started) return "brake test not run: " + error + "\n";
  std::string s;
  char buf[200];
  bool slipped = false;
  for (const LegBrakeResult& l : legs) slipped = slipped || (l.tested && !l.pass);
  for (int i = 0; i < kLegs; ++i) {
    const LegBrakeResult& l = legs[u(i)];
    if (!l.tested) {
      std::snprintf(buf, sizeof buf, "leg %d: load %.0f N; not tested (%s)\n", i + 1, l.load,
                    slipped ? "the test ended at a brake that slipped" : "the test ended before it");
      s += buf;
      continue;
    }
    std::snprintf(buf, sizeof buf, "leg %d: load %.0f N; pushing %+.0f N moved %.2f mm, pulling %+.0f N moved %.2f mm: %s\n", i + 1,
                  l.load, factor * l.load, l.push_travel * 1e3, -factor * l.load, l.pull_travel * 1e3, l.pass ? "holds" : "SLIPS");
    s += buf;
  }
  std::snprintf(buf, sizeof buf, "brake test: %s (%.2f x each leg's static load both ways for %.1f s, at most %.1f mm of travel)\n",
                pass ? "passed" : interrupted ? "STOPPED before its verdict" : "FAILED", factor, hold_time, max_travel * 1e3);
  s += buf;
  if (!error.empty()) s += "brake test ended early: " + error + "\n";
  return s;
}

std::string BrakeTestReport::record(const std::string& when) const {
  std::string s = "# stewartd --brake-test\nresult = \"" + std::string(pass ? "pass" : "fail") + "\"\nwhen = \"" + when +
                  "\"\nparks_since = 0\n";
  char buf[160];
  for (int i = 0; i < kLegs; ++i) {
    const LegBrakeResult& l = legs[u(i)];
    std::snprintf(buf, sizeof buf, "[leg%d]\nload = %.1f\ntested = %s\npush_travel = %.6f\npull_travel = %.6f\npass = %s\n", i + 1,
                  l.load, l.tested ? "true" : "false", l.push_travel, l.pull_travel, l.pass ? "true" : "false");
    s += buf;
  }
  return s;
}

bool brake_test_failed(const std::string& path, std::string& why) {
  std::ifstream in(path);
  if (!in) {
    why = path + ": no brake-test record (stewartd --brake-test makes it)";
    return false;
  }
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("result = ", 0) != 0) continue;
    if (line == "result = \"pass\"") {
      why.clear();
      return false;
    }
    if (line == "result = \"fail\"") {
      why = path + ": the last brake test failed";
      return true;
    }
  }
  // Empty, cut off, or another file: nothing says the brakes passed.
  why = path + ": not a brake-test record (no result line): counted as failed";
  return true;
}

int brake_test_parks_since(const std::string& path) {
  std::ifstream in(path);
  if (!in) return -1;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '[') break;  // the top-level keys end at the first table
    if (line.rfind("parks_since", 0) != 0) continue;
    int n = 0;
    char rest = 0;
    // Anything but a whole count >= 0: as if no test were recorded (due).
    if (std::sscanf(line.c_str(), "parks_since = %d %c", &n, &rest) != 1 || n < 0 || n > 100000000) return -1;
    return n;
  }
  return 0;
}

std::string write_brake_test_file(const std::string& path, const std::string& text) {
  // A new file, flushed to the disk, renamed over the old, and the rename
  // itself flushed: a power cut leaves the old record or the new, whole.
  const std::string tmp = path + ".new";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return tmp + ": " + std::strerror(errno);
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string e = tmp + ": " + std::strerror(errno);
      ::close(fd);
      return e;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const std::string e = tmp + ": " + std::strerror(errno);
    ::close(fd);
    return e;
  }
  if (::close(fd) != 0) return tmp + ": " + std::strerror(errno);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return path + ": " + std::strerror(errno);
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  if (const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); d >= 0) {
    ::fsync(d);
    ::close(d);
  }
  return {};
}

std::string record_brake_test_parks(const std::string& path, int parks_since) {
  std::ifstream in(path);
  if (!in) return path + ": no brake-test record to count parks in (stewartd --brake-test makes it)";
  std::string out, line;
  bool top = true, done = false;
  while (std::getline(in, line)) {
    if (top && !line.empty() && line[0] == '[') {
      if (!done) out += "parks_since = " + std::to_string(parks_since) + "\n";
      top = false;
      done = true;
    }
    if (top && line.rfind("parks_since", 0) == 0) {
      if (!done) out += "parks_since = " + std::to_string(parks_since) + "\n";
      done = true;
      continue;
    }
    out += line + "\n";
  }
  if (!done) out += "parks_since = " + std::to_string(parks_since) + "\n";
  return write_brake_test_file(path, out);
}

BrakeTestReport run_brake_test(hal::Actuators& act, hal::Clock& clock, const RuntimeConfig& cfg, const std::atomic<bool>& stop,
                               hal::DigitalIo* io, BrakeTestWatcher* watcher) {
  BrakeTestReport r;
  const SafetyConfig& s = cfg.safety;
  r.factor = s.brake_test_factor;
  r.hold_time = s.brake_test_time;
  r.max_travel = s.brake_test_max_travel;
  const auto period = static_cast<std::int64_t>(std::llround(1e9 / cfg.loop.rate_hz));
  const Dynamics model(cfg.platform.geometry, cfg.platform.mass);
  const double limit = cfg.limits.force > 0.0 ? cfg.limits.force : cfg.platform.actuator.force_limit();
  hal::Feedback fb;
  hal::Command cmd;
  // The safety lines, watched as the runtime watches them: the test runs
  // only with every line heard and closed, and ends when one opens.
  SafetyMonitor lines(s);
  const auto n_lines = static_cast<std::size_t>(io != nullptr ? lines.inputs() : 0);
  std::array<hal::InputLevel, kMaxSafetyInputs> levels{};
  bool watcher_stop = false;
  auto cycle = [&](bool write) {
    if (write) act.write(cmd);
    act.end_cycle();
    clock.sleep_until(clock.now_ns() + period);
    act.read(fb);
    if (n_lines > 0) {
      io->read_inputs(std::span<hal::InputLevel>(levels.data(), n_lines));
      lines.update(std::span<const hal::InputLevel>(levels.data(), n_lines), clock.now_ns());
    }
    if (watcher != nullptr &&
        !watcher->on_cycle(fb, write ? cmd : hal::Command{}, n_lines > 0 ? lines.open_mask() : 0u, n_lines > 0 ? lines.unknown_mask() : 0u))
      watcher_stop = true;
  };
  // Why the test is to end now though nothing went wrong (nullptr: it goes on).
  auto halted = [&]() -> const char* {
    if (stop.load()) return "stopped by a signal";
    if (watcher_stop) return "stopped by a stop command";
    return nullptr;
  };
  auto open_line = [&]() -> std::string {
    if (n_lines == 0) return {};
    for (std::size_t i = 0; i < n_lines; ++i)
      if (!lines.closed(static_cast<int>(i)))
        return "safety input " + std::to_string(i + 1) + " (" + s.inputs[i].name + ", " + to_string(s.inputs[i].role) + ") is " +
               ((lines.unknown_mask() & (1u << i)) != 0 ? "not confirmed by its source" : "open");
    return {};
  };
  act.read(fb);
  // At least 5 cycles; with safety lines, until every source was heard (a
  // drive's TPDO3 or a module's TPDO1 within its event timer), at most 1 s.
  const int settle = n_lines == 0 ? 5 : std::max(5, static_cast<int>(cfg.loop.rate_hz));
  for (int k = 0; k < settle && (k < 5 || !lines.all_heard()); ++k) {
    cycle(false);
    if (const char* why = halted()) {
      r.error = std::string(why) + " (nothing was enabled)";
      r.interrupted = true;
      return r;
    }
  }
  if (const std::string why = open_line(); !why.empty()) {
    r.error = why + ": close it first (nothing was enabled)";
    return r;
  }
  LegVec q;
  for (int i = 0; i < kLegs; ++i) {
    const hal::LegFeedback& f = fb.leg[u(i)];
    if (f.state != hal::DriveState::kDisabled) {
      r.error = "leg " + std::to_string(i + 1) + "'s drive is " + hal::to_string(f.state) + ", not disabled on its brake";
      return r;
    }
    q[i] = f.position;
  }
  const FkResult fk = forward_kinematics(cfg.platform.geometry, q, cfg.platform.park);
  if (!fk.ok()) {
    r.error = "the legs' lengths make no pose";
    return r;
  }
  const LegVec load = model.static_forces(fk.pose);
  for (int i = 0; i < kLegs; ++i) {
    r.legs[u(i)].load = load[i];
    if (s.brake_test_factor * std::abs(load[i]) > limit) {
      r.error = "leg " + std::to_string(i + 1) + ": " + std::to_string(s.brake_test_factor) + " x its load is more than the force limit";
      return r;
    }
  }
  if (!act.hold_brakes(true)) {
    r.error = act.hold_brakes_error();
    return r;
  }
  // The brakes handed back to the drives: a hold that stays set would have
  // the next engage drive against closed brakes.
  auto release = [&]() -> std::string {
    return act.hold_brakes(false) ? std::string()
                                  : "the brakes' test hold is still set (" + act.hold_brakes_error() +
                                        "): the next start of stewartd releases it at its boot";
  };
  auto give_up = [&](const std::string& why) {
    act.disable();
    for (int k = 0; k < 20; ++k) cycle(false);
    const std::string held = release();
    r.error = held.empty() ? why : why + "; " + held;
    r.pass = false;
    return r;
  };
  for (int i = 0; i < kLegs; ++i) cmd.force[u(i)] = load[i];
  if (const hal::RequestResult e = act.request_enable(); !e.ok()) return give_up("enable refused: " + hal::describe(e));
  // The drives come up holding the load they will carry (the brakes take it all the while).
  const auto enable_cycles = static_cast<int>(cfg.watchdog.enable_timeout * cfg.loop.rate_hz);
  bool all = false;
  for (int k = 0; k < enable_cycles && !all; ++k) {
    cycle(true);
    all = std::all_of(fb.leg.begin(), fb.leg.end(), [](const hal::LegFeedback& f) { return f.state == hal::DriveState::kEnabled; });
    if (const char* why = halted()) {
      r.interrupted = true;
      return give_up(why);
    }
    if (std::string why = open_line(); !why.empty()) return give_up(why);
  }
  if (!all) return give_up("not every drive reached operation enabled within enable_timeout");
  r.started = true;  // from here on, a test that does not pass is recorded as failed
  const auto ramp = std::max(1, static_cast<int>(s.brake_test_ramp * cfg.loop.rate_hz));
  const auto hold = std::max(1, static_cast<int>(s.brake_test_time * cfg.loop.rate_hz));
  r.pass = true;
  for (int leg = 0; leg < kLegs; ++leg) {
    for (const double sign : {+1.0, -1.0}) {
      const double start = fb.leg[u(leg)].position;
      const double target = sign * s.brake_test_factor * load[leg];
      double travel = 0.0;
      // Up to the test torque, held, and back to the load.
      for (int k = 0; k < 2 * ramp + hold; ++k) {
        const double a = k < ramp ? static_cast<double>(k + 1) / ramp : k < ramp + hold ? 1.0 : static_cast<double>(2 * ramp + hold - k - 1) / ramp;
        for (int i = 0; i < kLegs; ++i) cmd.force[u(i)] = load[i];
        cmd.force[u(leg)] = load[leg] + a * (target - load[leg]);
        cycle(true);
        const hal::LegFeedback& f = fb.leg[u(leg)];
        if (f.state != hal::DriveState::kEnabled) return give_up("leg " + std::to_string(leg + 1) + "'s drive left operation enabled");
        if (std::string why = open_line(); !why.empty()) return give_up(why + " during the test");
        travel = std::max(travel, std::abs(f.position - start));
        if (travel > s.brake_test_max_travel) break;  // it slips: no further push on a failed brake (a verdict, whatever else)
        if (const char* why = halted()) {
          r.interrupted = true;
          return give_up(why);
        }
      }
      (sign > 0 ? r.legs[u(leg)].push_travel : r.legs[u(leg)].pull_travel) = travel;
      if (travel > s.brake_test_max_travel) break;
    }
    LegBrakeResult& l = r.legs[u(leg)];
    l.tested = true;
    l.pass = l.push_travel <= s.brake_test_max_travel && l.pull_travel <= s.brake_test_max_travel;
    r.pass = r.pass && l.pass;
    if (!l.pass) break;  // a brake that slips ends the test: the others are not pushed on a platform it no longer holds
  }
  act.disable();
  for (int k = 0; k < 20; ++k) cycle(false);
  if (std::string held = release(); !held.empty()) {
    r.error = std::move(held);
    r.pass = false;
  }
  return r;
}

}  // namespace stewart::runtime
