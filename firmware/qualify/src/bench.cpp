// The host session (see bench.hpp): built like the sweep's scripted run
// (Plant at the park pose on its brakes, SimActuators, SimClock as fast as
// possible), with the host reference of firmware/host fed by a simulated
// host on the loop's own clock.
#include "stewart/qualify/bench.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>

#include "stewart/host/host_interface.hpp"
#include "stewart/runtime/loop.hpp"
#include "stewart/runtime/runtime.hpp"
#include "stewart/sim/sim_actuators.hpp"

namespace stewart::qualify {

namespace {

using runtime::State;

// The simulated clock the host reference reads (it takes a plain function).
std::int64_t g_now_ns = 0;
std::int64_t sim_now() noexcept { return g_now_ns; }

class Session final : public runtime::CycleObserver {
 public:
  Session(runtime::Runtime& rt, host::HostReference& ref, const daemon::DaemonConfig& cfg, const HostSignal& sig,
          const BenchOptions& opt, BenchResult& out, std::atomic<bool>& stop)
      : rt_(rt), ref_(ref), neutral_(cfg.platform.neutral.as_vec()), dt_(1.0 / cfg.loop.rate_hz), sig_(sig), opt_(opt),
        out_(out), stop_(stop) {
    out_.samples.reserve(static_cast<std::size_t>((sig.duration() + 2.0 * opt.settle + 1.0) * cfg.loop.rate_hz));
  }

  void on_cycle(const runtime::Runtime& rt, const runtime::LogRecord& rec) noexcept override {
    const double next = rec.t + dt_;
    if (rec.fault != 0 && out_.fault.empty()) out_.fault = runtime::to_string(static_cast<runtime::Fault>(rec.fault));
    // Engage once booted and parked (asked again until it is taken).
    if (phase_ == 0 && rt.state() == State::kParked && rec.fault == 0 && ++engage_wait_ % 100 == 1)
      rt_.post(runtime::OperatorCommand::kEngage);
    if (phase_ == 0 && rt.state() == State::kEngaged) {
      if (engaged_at_ < 0.0) engaged_at_ = rec.t;
      if (rec.t - engaged_at_ >= opt_.settle) {
        phase_ = 1;
        t0_ = next;
        out_.engaged = true;
      }
    }
    if (phase_ == 1 && rec.t - t0_ >= sig_.duration() + opt_.settle) {
      rt_.post(runtime::OperatorCommand::kPark);
      phase_ = 2;
    }
    if (phase_ == 2 && rt.state() == State::kParked) {
      out_.parked = true;
      stop_.store(true);
    }
    if (rt.state() == State::kParked && !out_.fault.empty()) stop_.store(true);
    // The host's setpoints due before the next cycle, then the reference
    // takes them (as the host interface does after every cycle).
    while (next_tick_ <= next + 1e-12) {
      Vec6 off = Vec6::Zero(), rate = Vec6::Zero();
      if (phase_ >= 1) signal_at(next_tick_ - t0_, off, rate);
      host::Setpoint s;
      s.has_pose = true;
      s.has_velocity = opt_.send_velocity;
      s.new_stream = ticks_ == 0;
      s.host_time_ns = s.arrival_ns = static_cast<std::int64_t>(std::llround(next_tick_ * 1e9));
      for (int i = 0; i < 6; ++i) {
        s.pose[static_cast<std::size_t>(i)] = neutral_(i) + off(i);
        s.velocity[static_cast<std::size_t>(i)] = opt_.send_velocity ? rate(i) : 0.0;
      }
      ref_.deliver(s, rt_);  // on the loop's thread: the one that delivers
      ++ticks_;
      next_tick_ = static_cast<double>(ticks_) / opt_.host_rate_hz;
    }
    ref_.drain();
    g_now_ns = static_cast<std::int64_t>(std::llround(next * 1e9));
    if (phase_ >= 1 && out_.samples.size() < out_.samples.capacity()) {
      BenchSample b;
      b.t = rec.t - t0_;
      b.state = static_cast<std::uint8_t>(rec.state);
      Vec6 off = Vec6::Zero(), rate = Vec6::Zero();
      signal_at(b.t, off, rate);
      for (int i = 0; i < 6; ++i) {
        b.pose(i) = rec.pose[static_cast<std::size_t>(i)];
        b.pose_ref(i) = rec.pose_ref[static_cast<std::size_t>(i)];
      }
      b.host = neutral_ + off;
      b.tau = rec.tau;
      out_.samples.push_back(b);
    }
  }

 private:
  void signal_at(double t, Vec6& off, Vec6& rate) const noexcept {
    if (t < 0.0 || t > sig_.duration()) return;
    sig_.at(t, off, rate);
  }

  runtime::Runtime& rt_;
  host::HostReference& ref_;
  Vec6 neutral_;
  double dt_;
  const HostSignal& sig_;
  BenchOptions opt_;
  BenchResult& out_;
  std::atomic<bool>& stop_;
  std::uint64_t engage_wait_ = 0;
  int phase_ = 0;  // 0 engaging, 1 the signal, 2 parking
  double engaged_at_ = -1.0, t0_ = 0.0;
  double next_tick_ = 0.0;
  std::uint64_t ticks_ = 0;
};

constexpr const char* kDofName[6] = {"X", "Y", "Z", "alpha", "beta", "gamma"};

// Why a signal may not run ("" when it may): its largest offset beyond the
// limit, or a pose outside [limits]'s box.
std::string check_signal(const daemon::DaemonConfig& cfg, const HostSignal& sig, const OffsetLimit& limit) {
  const Vec6 neutral = cfg.platform.neutral.as_vec();
  const auto steps = static_cast<std::size_t>(std::ceil(sig.duration() * 1000.0));
  for (std::size_t k = 0; k <= steps; ++k) {
    const double t = std::min(sig.duration(), 1e-3 * static_cast<double>(k));
    Vec6 off = Vec6::Zero(), rate = Vec6::Zero();
    sig.at(t, off, rate);
    for (int i = 0; i < 6; ++i) {
      const double cap = i < 3 ? limit.translation_m : limit.rotation_rad;
      char why[256];
      if (!std::isfinite(off(i)) || std::abs(off(i)) > cap) {
        std::snprintf(why, sizeof why, "refused before enabling: the signal's offset in %s reaches %.4g %s at t = %.3f s, beyond %.4g",
                      kDofName[i], off(i), i < 3 ? "m" : "rad", t, cap);
        return why;
      }
      const double p = neutral(i) + off(i);
      if (p < cfg.limits.pose_min(i) || p > cfg.limits.pose_max(i)) {
        std::snprintf(why, sizeof why, "refused before enabling: the signal takes %s to %.4g at t = %.3f s, outside [limits] [%.4g, %.4g]",
                      kDofName[i], p, t, cfg.limits.pose_min(i), cfg.limits.pose_max(i));
        return why;
      }
    }
  }
  return "";
}

BenchResult run_session(runtime::Runtime& rt, host::HostReference& ref, hal::Clock& clock, const daemon::DaemonConfig& cfg,
                        const HostSignal& signal, const BenchOptions& opt) {
  BenchResult r;
  if (!rt.error().empty()) {
    r.fault = "controller: " + rt.error();
    return r;
  }
  std::atomic<bool> stop{false};
  Session session(rt, ref, cfg, signal, opt, r, stop);
  runtime::Loop loop(rt, clock, cfg, &session);
  // Engage, the signal and park take far less than a minute beyond the signal.
  const double limit = std::min(opt.max_seconds, signal.duration() + 2.0 * opt.settle + 60.0);
  loop.run(stop, static_cast<std::uint64_t>(limit * cfg.loop.rate_hz));
  r.friction_estimate = rt.friction_estimate();
  return r;
}

}  // namespace

BenchResult run_host_session(const daemon::DaemonConfig& cfg, const HostSignal& signal, const BenchOptions& opt,
                             const BenchBackendFactory* backend, const OffsetLimit& limit) {
  BenchResult r;
  r.fault = check_signal(cfg, signal, limit);
  if (!r.fault.empty()) return r;
  g_now_ns = 0;
  host::HostReference ref(cfg, &sim_now);
  if (backend != nullptr) {
    std::string error;
    std::unique_ptr<BenchBackend> b = (*backend)(cfg, error);
    if (!b) {
      r.fault = "backend: " + error;
      return r;
    }
    runtime::Runtime rt(cfg, b->actuators(), &ref);
    return run_session(rt, ref, b->clock(), cfg, signal, opt);
  }
  sim::Plant plant(cfg.platform, cfg.sim);
  plant.reset_at_rest(cfg.platform.park);
  sim::SimActuators drives(plant, 1.0 / cfg.loop.rate_hz);
  sim::SimClock clock(plant, 0.0);
  runtime::Runtime rt(cfg, drives, &ref);
  return run_session(rt, ref, clock, cfg, signal, opt);
}

}  // namespace stewart::qualify
