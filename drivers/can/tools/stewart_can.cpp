// stewart-can: dump, send and generate CAN frames, and inject error frames,
// on either transport (socketcan:IFNAME / IFNAME, or the user-space bus
// udp:PATH), in can-utils' formats (candump -L, cansend, cangen). Tests use it
// to put traffic and faults on the user-space bus, as can-utils does on vcan.
// Exit codes: 0 done, 1 the bus could not be opened or a frame was not sent
// or not all frames arrived in time, 2 bad arguments.
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "stewart/can/text.hpp"
#include "stewart/can/transport.hpp"

namespace {

using namespace stewart::can;

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// SIGINT/SIGTERM end the loops (and interrupt wait()), so the transport's
// destructor runs and the user-space bus loses no socket files.
void catch_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::int64_t now_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool is_socketcan(const std::string& spec) { return spec.rfind("udp:", 0) != 0; }

std::unique_ptr<Transport> open_or_report(const std::string& spec, std::span<const Filter> filters = {}) {
  OpenResult r = open_transport(spec, filters, true);
  if (!r.ok()) std::fprintf(stderr, "stewart-can: %s\n", r.error.c_str());
  return std::move(r.transport);
}

const char* status_text(SendStatus s) {
  switch (s) {
    case SendStatus::kSent: return "sent";
    case SendStatus::kBusy: return "busy (a transmit or receive queue is full)";
    case SendStatus::kFailed: return "failed";
  }
  return "?";
}

// "123:7FF" (candump's id:mask, hex) → Filter.
bool parse_filter(const std::string& s, Filter& f, std::string& error) {
  const auto colon = s.find(':');
  auto hex = [](const std::string& t, std::uint32_t& v) {
    if (t.empty() || t.size() > 8) return false;
    char* end = nullptr;
    errno = 0;
    const unsigned long x = std::strtoul(t.c_str(), &end, 16);
    if (errno != 0 || *end != '\0' || x > 0x1FFFFFFFUL) return false;
    v = static_cast<std::uint32_t>(x);
    return true;
  };
  if (colon == std::string::npos || !hex(s.substr(0, colon), f.id) || !hex(s.substr(colon + 1), f.mask)) {
    error = "--filter '" + s + "': expected ID:MASK in hex, e.g. 180:780 (ids up to 1FFFFFFF)";
    return false;
  }
  return true;
}

int dump(const std::string& spec, int count, double timeout_s, const std::vector<std::string>& filter_texts) {
  std::vector<Filter> filters;
  for (const std::string& t : filter_texts) {
    Filter f;
    std::string error;
    if (!parse_filter(t, f, error)) {
      std::fprintf(stderr, "stewart-can dump: %s\n", error.c_str());
      return 2;
    }
    filters.push_back(f);
  }
  // Before the bus opens: a SIGTERM as soon as its socket is there (a
  // supervisor, the tool test) ends the dump cleanly, files removed.
  catch_stop_signals();
  auto bus = open_or_report(spec, filters);
  if (!bus) return 1;
  const std::string label = bus_label(spec);
  const std::int64_t deadline =
      timeout_s > 0 ? now_ns(CLOCK_MONOTONIC) + static_cast<std::int64_t>(timeout_s * 1e9) : INT64_MAX;
  int got = 0;
  Frame f;
  while (!g_stop && (count == 0 || got < count)) {
    if (bus->receive(f)) {
      const std::string line = format_candump(f, label, now_ns(CLOCK_REALTIME));
      std::fprintf(stdout, "%s\n", line.c_str());
      std::fflush(stdout);
      ++got;
      continue;
    }
    const std::int64_t left = deadline - now_ns(CLOCK_MONOTONIC);
    if (left <= 0) break;
    // In slices: a signal that comes between the g_stop check and the
    // wait does not interrupt it, and must not leave the dump hanging.
    bus->wait(std::min<std::int64_t>(left, 100'000'000));
  }
  if (count > 0 && got < count && !g_stop) {
    std::fprintf(stderr, "stewart-can dump: %s: %d of %d frames within %.3g s\n", spec.c_str(), got, count, timeout_s);
    return 1;
  }
  return 0;
}

int send(const std::string& spec, const std::vector<std::string>& texts) {
  std::vector<Frame> frames;
  for (const std::string& t : texts) {
    Frame f;
    std::string error;
    if (!parse_frame(t, f, error)) {
      std::fprintf(stderr, "stewart-can send: %s\n", error.c_str());
      return 2;
    }
    frames.push_back(f);
  }
  auto bus = open_or_report(spec);
  if (!bus) return 1;
  int rc = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const SendStatus s = bus->send(frames[i]);
    if (s != SendStatus::kSent) {
      std::fprintf(stderr, "stewart-can send: %s: frame %zu (%s): %s%s%s\n", spec.c_str(), i + 1, texts[i].c_str(),
                   status_text(s), s == SendStatus::kFailed ? ": " : "",
                   s == SendStatus::kFailed ? std::strerror(bus->counters().last_errno) : "");
      rc = 1;
    }
  }
  return rc;
}

bool parse_id_range(const std::string& s, std::uint32_t& lo, std::uint32_t& hi) {
  const auto dash = s.find('-');
  if (dash == std::string::npos) return false;
  auto hex = [](const std::string& t, std::uint32_t& v) {
    if (t.empty() || t.size() > 8) return false;
    char* end = nullptr;
    const unsigned long x = std::strtoul(t.c_str(), &end, 16);
    if (*end != '\0' || x > 0x1FFFFFFFUL) return false;
    v = static_cast<std::uint32_t>(x);
    return true;
  };
  return hex(s.substr(0, dash), lo) && hex(s.substr(dash + 1), hi) && lo <= hi;
}

int gen(const std::string& spec, int count, std::int64_t gap_us, const std::string& id_range, std::uint64_t seed,
        bool seed_given) {
  std::uint32_t lo = 0, hi = 0;
  if (!parse_id_range(id_range, lo, hi)) {
    std::fprintf(stderr,
                 "stewart-can gen: --id-range '%s': expected LO-HI in hex with LO <= HI <= 1FFFFFFF, e.g. 180-1FF "
                 "(ids above 7FF are sent as 29-bit frames)\n",
                 id_range.c_str());
    return 2;
  }
  if (!seed_given) seed = std::random_device{}();
  catch_stop_signals();  // before the bus opens, as dump's
  auto bus = open_or_report(spec);
  if (!bus) return 1;
  std::fprintf(stderr, "stewart-can gen: seed %" PRIu64 "\n", seed);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::uint32_t> id_dist(lo, hi);
  std::uniform_int_distribution<int> len_dist(0, 8), byte_dist(0, 255);
  int sent = 0, busy = 0, failed = 0;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (int i = 0; i < count && !g_stop; ++i) {
    Frame f;
    f.id = id_dist(rng);
    if (f.id > 0x7FF) f.flags = Frame::kExtended;
    f.len = static_cast<std::uint8_t>(len_dist(rng));
    for (std::size_t k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(byte_dist(rng));
    switch (bus->send(f)) {
      case SendStatus::kSent: ++sent; break;
      case SendStatus::kBusy: ++busy; break;
      case SendStatus::kFailed: ++failed; break;
    }
    if (i + 1 < count && gap_us > 0) {  // absolute deadlines: the gap does not drift
      const std::int64_t ns = static_cast<std::int64_t>(next.tv_nsec) + gap_us * 1000;
      next.tv_sec += static_cast<time_t>(ns / 1'000'000'000);
      next.tv_nsec = static_cast<long>(ns % 1'000'000'000);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR && !g_stop) {
      }
    }
  }
  if (busy > 0 || failed > 0) {
    std::fprintf(stderr, "stewart-can gen: %s: %d sent, %d busy, %d failed%s%s\n", spec.c_str(), sent, busy, failed,
                 failed > 0 ? ": " : "", failed > 0 ? std::strerror(bus->counters().last_errno) : "");
    return 1;
  }
  return 0;
}

int error(const std::string& spec, const std::string& kind) {
  if (is_socketcan(spec)) {
    std::fprintf(stderr,
                 "stewart-can error: '%s' is a SocketCAN interface: user space cannot send error frames there (the "
                 "controller's driver makes them from the bus state, and vcan has none); inject them on the "
                 "user-space bus (udp:PATH) instead\n",
                 spec.c_str());
    return 2;
  }
  Frame f;
  f.flags = Frame::kError;
  f.len = 8;
  if (kind == "bus-off") {
    f.id = err::kBusOff;
  } else if (kind == "passive") {
    f.id = err::kController;
    f.data[1] = err::kCtrlRxPassive | err::kCtrlTxPassive;
  } else if (kind == "restarted") {
    f.id = err::kRestarted;
  } else {
    std::fprintf(stderr, "stewart-can error: unknown error '%s'; expected bus-off, passive or restarted\n", kind.c_str());
    return 2;
  }
  auto bus = open_or_report(spec);
  if (!bus) return 1;
  const SendStatus s = bus->send(f);
  if (s != SendStatus::kSent) {
    std::fprintf(stderr, "stewart-can error: %s: %s\n", spec.c_str(), status_text(s));
    return 1;
  }
  return 0;
}

// Waits up to 1 s for the next frame on t.
bool next_frame(Transport& t, Frame& f) {
  const std::int64_t deadline = now_ns(CLOCK_MONOTONIC) + 1'000'000'000;
  while (!t.receive(f)) {
    const std::int64_t left = deadline - now_ns(CLOCK_MONOTONIC);
    if (left <= 0) return false;
    t.wait(left);
  }
  return true;
}

void print_stats(const char* what, std::vector<double>& us) {
  std::sort(us.begin(), us.end());
  auto at = [&](double q) { return us[static_cast<std::size_t>(q * static_cast<double>(us.size() - 1))]; };
  std::printf("%s: n=%zu min=%.1f median=%.1f p99=%.1f max=%.1f us\n", what, us.size(), us.front(), at(0.5), at(0.99),
              us.back());
}

// Two measurements on the bus: send → wait → receive between two transports
// in this process, and the round trip to a forked process that echoes every
// frame back (id + 1), which adds two wake-ups of a blocked process.
int latency(const std::string& spec, int count) {
  std::vector<double> one_way, round_trip;
  one_way.reserve(static_cast<std::size_t>(count));
  round_trip.reserve(static_cast<std::size_t>(count));
  {
    auto a = open_or_report(spec), b = open_or_report(spec);
    if (!a || !b) return 1;
    Frame f;
    for (int i = 0; i < count; ++i) {
      const std::int64_t t0 = now_ns(CLOCK_MONOTONIC);
      if (a->send(Frame::make(0x101, {static_cast<std::uint8_t>(i)})) != SendStatus::kSent || !next_frame(*b, f)) {
        std::fprintf(stderr, "stewart-can latency: %s: frame %d did not arrive\n", spec.c_str(), i);
        return 1;
      }
      one_way.push_back(static_cast<double>(now_ns(CLOCK_MONOTONIC) - t0) / 1e3);
    }
  }
  int ready[2];
  if (pipe(ready) != 0) return 1;
  const pid_t child = fork();
  if (child == 0) {
    close(ready[0]);
    int child_rc = 0;
    {  // destroyed before _exit: the transport removes its socket files
      auto echo = open_or_report(spec);
      const char c = echo ? 'y' : 'n';
      (void)!write(ready[1], &c, 1);
      Frame f;
      for (int i = 0; echo && i < count && next_frame(*echo, f);) {
        if (f.id != 0x200) continue;
        f.id = 0x201;
        for (int tries = 0; echo->send(f) == SendStatus::kBusy && tries < 1000; ++tries) {
          const timespec pause{0, 100'000};  // the reader is behind: give it 0.1 ms
          nanosleep(&pause, nullptr);
        }
        ++i;
      }
      child_rc = echo ? 0 : 1;
    }
    _exit(child_rc);
  }
  close(ready[1]);
  char c = 'n';
  (void)!read(ready[0], &c, 1);
  close(ready[0]);
  int rc = c == 'y' ? 0 : 1;
  if (rc == 0) {
    auto a = open_or_report(spec);
    Frame f;
    for (int i = 0; a && i < count; ++i) {
      const std::int64_t t0 = now_ns(CLOCK_MONOTONIC);
      bool ok = a->send(Frame::make(0x200, {static_cast<std::uint8_t>(i)})) == SendStatus::kSent;
      while (ok && (ok = next_frame(*a, f)) && f.id != 0x201) {
      }
      if (!ok) {
        std::fprintf(stderr, "stewart-can latency: %s: no echo for frame %d\n", spec.c_str(), i);
        rc = 1;
        break;
      }
      round_trip.push_back(static_cast<double>(now_ns(CLOCK_MONOTONIC) - t0) / 1e3);
    }
    if (!a) rc = 1;
  }
  if (rc != 0) kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
  print_stats("send -> receive, two transports in one process", one_way);
  if (!round_trip.empty()) print_stats("round trip to an echoing process", round_trip);
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "stewart-can: CAN frames on SocketCAN (socketcan:IFNAME or IFNAME) or on the user-space bus (udp:PATH), in "
      "can-utils' formats.\nExit codes: 0 done, 1 the bus could not be opened / a frame was not sent / too few frames "
      "arrived, 2 bad arguments."};
  app.require_subcommand(1);

  std::string bus;
  int count = 0;
  double timeout_s = 0;
  std::vector<std::string> filters;
  auto* dump_cmd = app.add_subcommand(
      "dump",
      "print received frames as candump -L does: (SECONDS.MICROS) IFNAME ID#DATA, where IFNAME is the interface "
      "name, or the last component of PATH for udp:PATH; the time is the receive time");
  dump_cmd->add_option("bus", bus, "socketcan:IFNAME, IFNAME or udp:PATH")->required();
  dump_cmd->add_option("--count", count, "stop after N frames (0 = no limit)")->check(CLI::NonNegativeNumber);
  dump_cmd->add_option("--timeout", timeout_s, "stop after S seconds in all; with --count, exit 1 if fewer arrived")
      ->check(CLI::NonNegativeNumber);
  dump_cmd->add_option("--filter", filters, "receive only ids with (id & MASK) == (ID & MASK), hex ID:MASK, repeatable");

  std::vector<std::string> frames;
  auto* send_cmd = app.add_subcommand("send", "send frames in cansend syntax: 123#DEADBEEF, 12345678#00, 123#R, 123#R4");
  send_cmd->add_option("bus", bus, "socketcan:IFNAME, IFNAME or udp:PATH")->required();
  send_cmd->add_option("frames", frames, "one or more frames, sent in order")->required();

  int gen_count = 0;
  std::int64_t gap_us = 0;
  std::string id_range = "000-7FF";
  std::uint64_t seed = 0;
  auto* gen_cmd = app.add_subcommand("gen", "send random frames as cangen does: random id in a range, length and data");
  gen_cmd->add_option("bus", bus, "socketcan:IFNAME, IFNAME or udp:PATH")->required();
  gen_cmd->add_option("--count", gen_count, "number of frames")->required()->check(CLI::PositiveNumber);
  gen_cmd->add_option("--gap-us", gap_us, "time between frames [µs]")->required()->check(CLI::Range(0, 60'000'000));
  gen_cmd->add_option("--id-range", id_range, "LO-HI, hex; ids above 7FF are 29-bit frames")->capture_default_str();
  auto* seed_opt = gen_cmd->add_option("--seed", seed, "random seed (default: a fresh one, printed on stderr)");

  std::string kind;
  auto* error_cmd =
      app.add_subcommand("error", "send an error frame on the user-space bus, as a controller would report it");
  error_cmd->add_option("bus", bus, "udp:PATH (SocketCAN refuses error frames from user space)")->required();
  error_cmd->add_option("kind", kind, "bus-off, passive (error passive, rx and tx) or restarted")->required();

  int lat_count = 10000;
  auto* latency_cmd = app.add_subcommand(
      "latency", "measure send -> receive on the bus: in one process, and the round trip to a forked echo process");
  latency_cmd->add_option("bus", bus, "socketcan:IFNAME, IFNAME or udp:PATH")->required();
  latency_cmd->add_option("--count", lat_count, "frames per measurement")->capture_default_str()->check(CLI::Range(1, 10'000'000));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (*dump_cmd) return dump(bus, count, timeout_s, filters);
  if (*send_cmd) return send(bus, frames);
  if (*gen_cmd) return gen(bus, gen_count, gap_us, id_range, seed, seed_opt->count() > 0);
  if (*error_cmd) return error(bus, kind);
  if (*latency_cmd) return latency(bus, lat_count);
  return 2;
}
