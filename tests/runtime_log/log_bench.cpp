// Timing of the log path: the loop's try_push (room in the ring; against a
// draining consumer thread; and always full: the drop path), and
// the writer's row formatting, and the writer's throughput to a file.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "stewart/runtime/log_ring.hpp"
#include "stewart/runtime/log_writer.hpp"

namespace {
using stewart::runtime::LogRecord;
using stewart::runtime::LogRing;

// The loop's normal case: room in the ring. Draining happens in paused time
// once per ring's worth, so only try_push is timed. Arg: ring capacity;
// 1024 records fit in L2, 65536 (the default, ~37 MB) do not.
void BM_TryPush(benchmark::State& state) {
  const auto kCap = static_cast<std::size_t>(state.range(0));
  LogRing ring(kCap);
  std::vector<LogRecord> batch(1024);
  LogRecord rec;
  std::size_t in_ring = 0;
  for (auto _ : state) {
    if (in_ring == kCap) {
      state.PauseTiming();
      while (ring.pop_batch(batch) > 0) {}
      in_ring = 0;
      state.ResumeTiming();
    }
    rec.t += 1e-3;
    benchmark::DoNotOptimize(ring.try_push(rec));
    ++in_ring;
  }
  if (ring.dropped() != 0) state.SkipWithError("the ring dropped records");
}
BENCHMARK(BM_TryPush)->Arg(1024)->Arg(65536);

// Against a consumer thread draining as fast as it can (the cache lines move
// between cores); drops counted when the consumer falls behind.
void BM_TryPushConcurrentConsumer(benchmark::State& state) {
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
BENCHMARK(BM_TryPushConcurrentConsumer);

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

// Writer throughput: the ring is filled, then open() + stop() drain it into a
// real file (header, rows, footer, fclose). items/s = records/s.
void BM_WriterThroughput(benchmark::State& state) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("stewart_log_bench_" + std::to_string(::getpid()) + ".csv")).string();
  constexpr std::size_t kRecords = 65536;
  LogRing ring(kRecords);
  LogRecord rec;
  for (int k = 0; k < 6; ++k) {
    rec.q[k] = 1.61803398875 + k * 1e-4;
    rec.tau[k] = 1234.5678 * k;
    rec.dq[k] = 1.2345e-5 * k;
  }
  for (auto _ : state) {
    state.PauseTiming();
    for (std::size_t i = 0; i < kRecords; ++i) {
      rec.t = static_cast<double>(i) * 1e-3;
      ring.try_push(rec);
    }
    state.ResumeTiming();
    stewart::runtime::LogWriter w(ring);
    if (!w.open(path).empty()) state.SkipWithError("cannot open the bench file");
    benchmark::DoNotOptimize(w.stop());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kRecords));
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriterThroughput)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
