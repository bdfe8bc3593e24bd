// stewart-latency-probe [rate_hz [cycles [priority]]]: prints the one
// latency_us line of measure_latency (default 1000 Hz, 5000 cycles, priority
// 0 = unchanged), to compare with cyclictest on the same machine.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "stewart/runtime/latency.hpp"

int main(int argc, char** argv) {
  double rate = 1000.0;
  unsigned long long cycles = 5000;
  int priority = 0;
  char* end = nullptr;
  if (argc > 1) rate = std::strtod(argv[1], &end);
  if (argc > 2) cycles = std::strtoull(argv[2], &end, 10);
  if (argc > 3) priority = static_cast<int>(std::strtol(argv[3], &end, 10));
  if (argc > 4) {
    std::fprintf(stderr, "usage: %s [rate_hz [cycles [priority]]]\n", argv[0]);
    return 2;
  }
  const auto stats = stewart::runtime::measure_latency(rate, cycles, priority);
  std::printf("%s\n", stewart::runtime::format_latency(stats).c_str());
  if (stats.missed > 0) std::fprintf(stderr, "missed deadlines: %llu\n", static_cast<unsigned long long>(stats.missed));
  return stats.ok ? 0 : 1;
}
