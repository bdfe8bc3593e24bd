// One control cycle of the runtime alone (read, checks, FK, reference,
// limits, IK, the default law, write, the record), tracking the demo
// sinusoid: the drives are a stand-in that reports each leg where the
// runtime's reference put it a cycle before (a plant that follows
// perfectly), so no plant cost is in the figure.
//
//   build/default/bin/stewart-runtime-bench --benchmark_repetitions=9
//
// The same file builds against the previous HAL (enable()/reset_faults()
// returning hal::Result) with -DSTEWART_BENCH_OLD_HAL, to compare two
// versions side by side.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <cstdio>

#include "stewart/model/kinematics.hpp"
#include "stewart/runtime/runtime.hpp"
#include "stewart/trajectory/sinusoid.hpp"

namespace {

using namespace stewart;

class Follower final : public hal::Actuators {
 public:
  Follower(const LegVec& q, double period) : q_(q), prev_(q), period_ns_(static_cast<std::int64_t>(period * 1e9)) {}
#ifdef STEWART_BENCH_OLD_HAL
  hal::Result enable() override {
    enabled_ = true;
    return hal::Result::success();
  }
  hal::Result reset_faults() override { return hal::Result::success(); }
#else
  hal::RequestResult request_enable() noexcept override {
    enabled_ = true;
    return hal::RequestResult::accepted();
  }
  hal::RequestResult request_fault_reset() noexcept override { return hal::RequestResult::accepted(); }
#endif
  void disable() noexcept override { enabled_ = false; }
  void quick_stop() noexcept override {}
  void read(hal::Feedback& out) noexcept override {
    ++seq_;
    for (int i = 0; i < kLegs; ++i) {
      hal::LegFeedback& f = out.leg[static_cast<std::size_t>(i)];
      f.position = q_[i];
      f.velocity = (q_[i] - prev_[i]) / (static_cast<double>(period_ns_) * 1e-9);
      f.force = cmd_.force[static_cast<std::size_t>(i)];
      f.state = enabled_ ? hal::DriveState::kEnabled : hal::DriveState::kDisabled;
      f.stamp_ns = now_ns_ - period_ns_;
      f.sequence = seq_;
    }
  }
  void write(const hal::Command& cmd) noexcept override { cmd_ = cmd; }
#ifndef STEWART_BENCH_OLD_HAL
  void end_cycle() noexcept override {}
  hal::OutputCounters output_counters() const noexcept override { return {}; }
#endif
  // After a cycle at now_ns: the legs are where that cycle's reference is
  // (while the runtime drives them; parked, they rest on their brakes).
  void follow(const runtime::LogRecord& rec, std::int64_t now_ns) noexcept {
    prev_ = q_;
    const bool driven = rec.state != runtime::State::kBoot && rec.state != runtime::State::kParked;
    if (driven && enabled_)
      for (int i = 0; i < kLegs; ++i) q_[i] = rec.q_ref[static_cast<std::size_t>(i)];
    now_ns_ = now_ns;
  }

 private:
  LegVec q_, prev_;
  std::int64_t period_ns_;
  std::int64_t now_ns_ = 0;
  std::uint32_t seq_ = 0;
  bool enabled_ = false;
  hal::Command cmd_{};
};

void BM_RuntimeCycleTracking(benchmark::State& state) {
  runtime::RuntimeConfig cfg;
  cfg.platform = reference_platform();
  // Arg 1: with the friction's online identification ([controller]
  // friction_adaptation, on by default); 0: without it.
  if (state.range(0) == 0) cfg.controller.friction_adaptation = 0.0;
  // Second arg: 0 the decentralised feedforward without the payload's
  // identification (the law before the model feedforward), 1 the model
  // feedforward with the configured mass, 2 the model feedforward with the
  // payload identified on line (the default).
  cfg.controller.feedforward = state.range(1) == 0 ? "decentralised" : "model";
  if (state.range(1) < 2) cfg.controller.payload_forgetting_time = 0.0;
  const double period = 1.0 / cfg.loop.rate_hz;
  const auto period_ns = static_cast<std::int64_t>(period * 1e9);
  trajectory::SinusoidOptions so;
  so.amplitude_scale = 0.3;
  so.duration = 1e6;
  const trajectory::DemoSinusoid traj(so);
  runtime::TrajectorySource source(traj);
  Follower drives(leg_lengths(cfg.platform.geometry, cfg.platform.park), period);
  runtime::Runtime rt(cfg, drives, &source);
  std::int64_t now = 0;
  const auto step = [&] {
    now += period_ns;
    rt.cycle(now);
    drives.follow(rt.record(), now);
  };
  rt.post(runtime::OperatorCommand::kEngage);
  // Engage, rise, and the approach to the sinusoid's start (a minute of
  // simulated time at most).
  for (int i = 0; i < 200000 && !rt.tracking(); ++i) step();
  if (!rt.tracking()) {
    std::fprintf(stderr, "stewart-runtime-bench: %s, fault %s (leg %d) after %.3f s\n", runtime::to_string(rt.state()),
                 runtime::to_string(rt.fault().fault), rt.fault().leg, static_cast<double>(now) * 1e-9);
    state.SkipWithError("the runtime did not reach tracking");
    return;
  }
  for (auto _ : state) {
    step();
    benchmark::DoNotOptimize(rt.record().tau[0]);
  }
  if (rt.state() != runtime::State::kEngaged) state.SkipWithError("left ENGAGED while measuring");
}
BENCHMARK(BM_RuntimeCycleTracking)->Args({0, 0})->Args({1, 0})->Args({1, 1})->Args({1, 2});

}  // namespace

BENCHMARK_MAIN();
