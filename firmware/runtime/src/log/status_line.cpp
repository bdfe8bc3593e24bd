// The terminal status line: formatting, the loop-to-printer seqlock and the
// printer thread (see status_line.hpp).
#include "stewart/runtime/status_line.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace stewart::runtime {

std::size_t format_status_line(const StatusSnapshot& s, std::span<char> out, std::span<const std::string> input_names) noexcept {
  if (out.empty()) return 0;
  int n = std::snprintf(out.data(), out.size(), "%s t=%.1fs max|dq|=%.2fmm cycle=%.1fus overruns=%u fault=%s",
                        to_string(s.state), s.t, s.max_abs_dq * 1e3, s.cycle_us, static_cast<unsigned>(s.overruns),
                        to_string(s.fault));
  if (n < 0) {
    out[0] = '\0';
    return 0;
  }
  if (s.refusals > 0 && static_cast<std::size_t>(n) < out.size()) {
    const int m = std::snprintf(out.data() + n, out.size() - static_cast<std::size_t>(n), " refused=%s:%s(x%u)",
                                to_string(s.refused_command), to_string(s.refusal), static_cast<unsigned>(s.refusals));
    if (m > 0) n += m;
  }
  if (s.safety_open != 0 && static_cast<std::size_t>(n) < out.size()) {
    int first = 0, count = 0;
    for (int i = 31; i >= 0; --i)
      if ((s.safety_open >> i) & 1u) {
        first = i;
        ++count;
      }
    const char* name = static_cast<std::size_t>(first) < input_names.size() ? input_names[static_cast<std::size_t>(first)].c_str() : "?";
    const int m = count > 1 ? std::snprintf(out.data() + n, out.size() - static_cast<std::size_t>(n), " safety=%s:open+%d", name, count - 1)
                            : std::snprintf(out.data() + n, out.size() - static_cast<std::size_t>(n), " safety=%s:open", name);
    if (m > 0) n += m;
  }
  return std::min(static_cast<std::size_t>(n), out.size() - 1);
}

std::string format_status_line(const StatusSnapshot& s, std::span<const std::string> input_names) {
  char buf[240];
  const std::size_t n = format_status_line(s, buf, input_names);
  return std::string(buf, n);
}

void LoopStatus::publish(const StatusSnapshot& s) noexcept {
  // Only the loop writes restart_=false and only readers write true, so a
  // plain load/store (no RMW) keeps the loop's cost to a few moves.
  if (restart_.load(std::memory_order_relaxed)) {
    restart_.store(false, std::memory_order_relaxed);
    writer_peak_ = 0.0;
    writer_cycle_peak_ = 0.0;
  }
  if (s.cycle_us > writer_cycle_peak_) writer_cycle_peak_ = s.cycle_us;
  // NaN does not raise the peak; a non-finite error is a fault, shown as such.
  if (s.max_abs_dq > writer_peak_) writer_peak_ = s.max_abs_dq;

  const std::uint32_t q = seq_.load(std::memory_order_relaxed);
  seq_.store(q + 1, std::memory_order_relaxed);
  // Release stores keep the odd sequence ahead of the data without fences
  // (which ThreadSanitizer does not model).
  state_.store(static_cast<std::uint8_t>(s.state), std::memory_order_release);
  fault_.store(static_cast<std::uint8_t>(s.fault), std::memory_order_release);
  overruns_.store(s.overruns, std::memory_order_release);
  refusals_.store(s.refusals, std::memory_order_release);
  refusal_.store(static_cast<std::uint8_t>(s.refusal), std::memory_order_release);
  refused_command_.store(static_cast<std::uint8_t>(s.refused_command), std::memory_order_release);
  safety_open_.store(s.safety_open, std::memory_order_release);
  t_.store(s.t, std::memory_order_release);
  peak_.store(writer_peak_, std::memory_order_release);
  cycle_peak_.store(writer_cycle_peak_, std::memory_order_release);
  seq_.store(q + 2, std::memory_order_release);
}

StatusSnapshot LoopStatus::read() const noexcept {
  StatusSnapshot s;
  for (;;) {
    const std::uint32_t q1 = seq_.load(std::memory_order_acquire);
    // Acquire loads: a value from a newer publish() makes the re-read of
    // seq_ below see that publish's odd (or later) count.
    s.state = static_cast<State>(state_.load(std::memory_order_acquire));
    s.fault = static_cast<Fault>(fault_.load(std::memory_order_acquire));
    s.overruns = overruns_.load(std::memory_order_acquire);
    s.refusals = refusals_.load(std::memory_order_acquire);
    s.refusal = static_cast<CommandRefusal>(refusal_.load(std::memory_order_acquire));
    s.refused_command = static_cast<OperatorCommand>(refused_command_.load(std::memory_order_acquire));
    s.safety_open = safety_open_.load(std::memory_order_acquire);
    s.t = t_.load(std::memory_order_acquire);
    s.max_abs_dq = peak_.load(std::memory_order_acquire);
    s.cycle_us = cycle_peak_.load(std::memory_order_acquire);
    const std::uint32_t q2 = seq_.load(std::memory_order_relaxed);
    if (q1 == q2 && (q1 & 1u) == 0) return s;
    std::this_thread::yield();
  }
}

bool StatusLine::start() {
  if (thread_.joinable() || isatty(fd_) != 1) return false;
  stop_.store(false, std::memory_order_relaxed);
  thread_ = std::thread([this] { run(); });
  return true;
}

void StatusLine::stop() noexcept {
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_relaxed);
  thread_.join();
}

namespace {
void write_all(int fd, const char* p, std::size_t n) noexcept {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w <= 0) return;  // a status line is not worth retrying for
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}
}  // namespace

void StatusLine::run() {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_));
  // Short naps so stop() returns promptly without a condition variable.
  const auto nap = std::min<Clock::duration>(period, std::chrono::milliseconds(20));
  auto next = Clock::now();
  std::size_t last_len = 0;
  bool printed = false;
  while (!stop_.load(std::memory_order_relaxed)) {
    if (Clock::now() >= next) {
      const StatusSnapshot s = status_.read();
      status_.restart_peak();
      char line[240];
      line[0] = '\r';
      std::size_t n = 1 + format_status_line(s, std::span<char>(line + 1, 200), names_);
      // Blank out the rest of a longer previous line.
      const std::size_t shown = n - 1;
      for (std::size_t k = shown; k < last_len && n < sizeof line; ++k) line[n++] = ' ';
      last_len = shown;
      write_all(fd_, line, n);
      printed = true;
      next += period;
      if (next < Clock::now()) next = Clock::now() + period;
    }
    std::this_thread::sleep_for(nap);
  }
  if (printed) write_all(fd_, "\n", 1);
}

}  // namespace stewart::runtime
