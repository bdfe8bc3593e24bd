// Wake-up latency measurement: the control loop's sleep without the control
// law, so the figure is what the machine adds (compare with cyclictest).
#include "stewart/runtime/latency.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "stewart/runtime/monotonic.hpp"

namespace stewart::runtime {

LatencyStats measure_latency(double rate_hz, std::uint64_t cycles, int priority) {
  LatencyStats st;
  st.rate_hz = rate_hz;
  if (!(rate_hz > 0.0 && rate_hz <= 100000.0)) {
    st.error = "rate " + std::to_string(rate_hz) + " Hz: must be in (0, 100000]";
    return st;
  }
  if (cycles == 0 || cycles > 100'000'000ULL) {
    st.error = "cycles " + std::to_string(cycles) + ": must be in 1..100000000";
    return st;
  }
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));

  int old_policy = 0;
  sched_param old_param{};
  pthread_getschedparam(pthread_self(), &old_policy, &old_param);
  if (priority != 0) {
    sched_param p{};
    p.sched_priority = priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    if (err != 0) {
      st.error = "SCHED_FIFO priority " + std::to_string(priority) + ": " + std::strerror(err) +
                 (err == EPERM ? " (needs CAP_SYS_NICE or an rtprio limit; run with priority 0 to measure without)" : "");
      return st;
    }
    st.priority = priority;
  }

  std::vector<std::int64_t> lat_ns(static_cast<std::size_t>(cycles));
  std::int64_t next = monotonic_ns() + period_ns;
  for (std::uint64_t i = 0; i < cycles; ++i) {
    sleep_until_monotonic_ns(next);
    const std::int64_t now = monotonic_ns();
    lat_ns[static_cast<std::size_t>(i)] = now - next;
    next += period_ns;
    // Deadlines already passed are skipped and counted, as the control loop
    // does, rather than fired back to back with a fake latency.
    while (next <= now) {
      next += period_ns;
      ++st.missed;
    }
  }

  if (priority != 0) pthread_setschedparam(pthread_self(), old_policy, &old_param);

  const auto [mn, mx] = std::minmax_element(lat_ns.begin(), lat_ns.end());
  double sum = 0.0;
  for (const auto v : lat_ns) sum += static_cast<double>(v);
  const double min_ns = static_cast<double>(*mn);
  const double max_ns = static_cast<double>(*mx);
  // Nearest-rank 99th percentile.
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(cycles)));
  const std::size_t k = std::max<std::size_t>(rank, 1) - 1;
  std::nth_element(lat_ns.begin(), lat_ns.begin() + static_cast<std::ptrdiff_t>(k), lat_ns.end());

  st.ok = true;
  st.cycles = cycles;
  st.min_us = min_ns / 1e3;
  st.max_us = max_ns / 1e3;
  st.avg_us = sum / static_cast<double>(cycles) / 1e3;
  st.p99_us = static_cast<double>(lat_ns[k]) / 1e3;
  return st;
}

std::string format_latency(const LatencyStats& s) {
  if (!s.ok) return "latency_us error=" + s.error;
  char buf[160];
  std::snprintf(buf, sizeof buf, "latency_us min=%.1f avg=%.1f p99=%.1f max=%.1f", s.min_us, s.avg_us, s.p99_us,
                s.max_us);
  return buf;
}

}  // namespace stewart::runtime
