// Timing of the log path: the loop's try_push (ring never full: a consumer
// thread drains it, as the writer does; and always full: the drop path), and
// the writer's row formatting.
#include <benchmark/benchmark.h>

#include <atomic>
#include <thread>
#include <vector>

#include "stewart/runtime/log_ring.hpp"
#include "stewart/runtime/log_writer.hpp"

namespace {
using stewart::runtime::LogRecord;
using stewart::runtime::LogRing;

void BM_TryPushDrained(benchmark::State& state) {
  LogRing ring(65536);
  std::atomic<bool> stop{false};
  std::thread consumer([&] {
    std::vector<LogRecord> batch(256);
    while (!stop.load(std::memory_order_relaxed)) ring.pop_batch(batch);
  });
  LogRecord rec;
  for (auto _ : state) {
    rec.t += 1e-3;
    benchmark::DoNotOptimize(ring.try_push(rec));
  }
  stop.store(true);
  consumer.join();
  state.counters["dropped"] = static_cast<double>(ring.dropped());
}
BENCHMARK(BM_TryPushDrained);

void BM_TryPushFull(benchmark::State& state) {
  LogRing ring(16);
  LogRecord rec;
  for (int i = 0; i < 16; ++i) ring.try_push(rec);
  for (auto _ : state) benchmark::DoNotOptimize(ring.try_push(rec));
}
BENCHMARK(BM_TryPushFull);

void BM_FormatRow(benchmark::State& state) {
  LogRecord rec;
  for (int k = 0; k < 6; ++k) {
    rec.q[k] = 1.61803398875 + k * 1e-4;
    rec.tau[k] = 1234.5678 * k;
    rec.pose[k] = 0.0123456789 * k;
  }
  char buf[stewart::runtime::kLogRowMaxChars];
  for (auto _ : state) {
    rec.t += 1e-3;
    benchmark::DoNotOptimize(stewart::runtime::format_log_row(rec, buf));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_FormatRow);

}  // namespace
