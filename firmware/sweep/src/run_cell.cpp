// One cell's scripted run and its figures (see run_cell.hpp). Built like
// stewartd's sim backend (firmware/stewartd/main.cpp) and the tests' SimRig
// (tests/runtime/fixture.hpp): Plant at the park pose on its brakes,
// SimActuators at the loop's period, SimClock as fast as possible.
#include "stewart/sweep/run_cell.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <ctime>
#include <thread>

#include "stewart/runtime/log_ring.hpp"
#include "stewart/runtime/log_writer.hpp"
#include "stewart/runtime/loop.hpp"
#include "stewart/runtime/runtime.hpp"
#include "stewart/sim/sim_actuators.hpp"
#include "stewart/trajectory/paper.hpp"

namespace stewart::sweep {

using runtime::LogRecord;
using runtime::State;

bool moving_state(std::uint8_t state) noexcept {
  const auto s = static_cast<State>(state);
  return s == State::kEngaging || s == State::kEngaged || s == State::kParking || s == State::kSafeStop;
}

namespace {

double thread_cpu_seconds() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Called after every cycle, before the loop advances the plant to the next
// deadline: the plant is at the cycle's instant.
class Meter final : public runtime::CycleObserver {
 public:
  Meter(const sim::Plant& plant, runtime::LogRing* ring) noexcept : plant_(plant), ring_(ring) {}

  void on_cycle(const runtime::Runtime& rt, const LogRecord& rec) noexcept override {
    if (first_) {
      t0_ = plant_.time() - rec.t;
      first_ = false;
    }
    worst_mismatch_ = std::max(worst_mismatch_, std::abs(plant_.time() - t0_ - rec.t));
    if (rt.state() == State::kEngaging) {
      // 0 until the identification is excited (its estimate is the configured value until then).
      payload_kg_ = rt.payload().excited() ? rt.payload().estimate() : 0.0;
      payload_com_ = rt.payload().com();
    }
    if (rt.tracking()) {
      bool at_limit = false;
      for (double f : rec.tau) at_limit = at_limit || std::abs(f) >= rt.force_limit() * (1.0 - 1e-9);
      saturated_cycles_ += at_limit ? 1 : 0;
      period_s_ = rt.period();
      const LegVec& q = plant_.leg_length();
      for (std::size_t i = 0; i < rec.q_ref.size(); ++i) {
        max_dq_true_ = std::max(max_dq_true_, std::abs(rec.q_ref[i] - q[static_cast<Eigen::Index>(i)]));
        max_eps_ = std::max(max_eps_, std::abs(rec.eps[i]));
      }
    }
    const bool moving = moving_state(static_cast<std::uint8_t>(rec.state));
    bool wrote = false;
    for (double f : rec.tau) wrote = wrote || f != 0.0;
    wrote = wrote && moving;
    if (moving && prev_wrote_) {
      double step = 0.0;
      for (std::size_t i = 0; i < rec.tau.size(); ++i) step = std::max(step, std::abs(rec.tau[i] - prev_tau_[i]));
      sum_sq_ += step * step;
      max_step_ = std::max(max_step_, step);
      ++steps_;
    }
    prev_wrote_ = wrote;
    prev_tau_ = rec.tau;
    if (ring_ != nullptr) {
      // Not a real-time loop: wait for the writer rather than drop a record
      // (a failed try_push would still take a sequence number).
      while (ring_->size() >= ring_->capacity()) std::this_thread::yield();
      ring_->try_push(rec);
    }
  }

  void fill(CellMetrics& m, double& mismatch) const noexcept {
    m.max_dq_true_mm = 1e3 * max_dq_true_;
    m.max_eps_mm = 1e3 * max_eps_;
    m.force_steps = steps_;
    m.force_step_rms_n = steps_ == 0 ? 0.0 : std::sqrt(sum_sq_ / static_cast<double>(steps_));
    m.force_step_max_n = max_step_;
    m.saturated_ms = 1e3 * static_cast<double>(saturated_cycles_) * period_s_;
    mismatch = worst_mismatch_;
  }

 private:
  const sim::Plant& plant_;
  runtime::LogRing* ring_;
  bool first_ = true;
  double t0_ = 0.0;
  double worst_mismatch_ = 0.0;
  double max_dq_true_ = 0.0;
  double max_eps_ = 0.0;
  bool prev_wrote_ = false;
  std::array<double, 6> prev_tau_{};
  double sum_sq_ = 0.0;
  double max_step_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint64_t saturated_cycles_ = 0;
  double period_s_ = 0.0;
  double payload_kg_ = 0.0;
  Vec3 payload_com_ = Vec3::Zero();

 public:
  double payload_kg() const noexcept { return payload_kg_; }
  const Vec3& payload_com() const noexcept { return payload_com_; }
};

}  // namespace

CellResult run_cell(const Cell& cell, const CellConfig& config, const RunOptions& opt) {
  CellResult r;
  r.cell = cell;
  r.feedback_timeout_raised = config.feedback_timeout_raised;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_seconds();
  const daemon::DaemonConfig& cfg = config.runtime;

  sim::Plant plant(config.plant_platform, cfg.sim);
  plant.reset_at_rest(cfg.platform.park);
  sim::SimActuators drives(plant, 1.0 / cfg.loop.rate_hz);
  sim::SimClock clock(plant, 0.0);
  const trajectory::PaperTrajectory traj;
  runtime::TrajectorySource source(traj);
  runtime::Runtime rt(cfg, drives, &source);
  if (!rt.error().empty()) {
    r.error = "controller: " + rt.error();
    return r;
  }
  rt.set_scripted(true);

  std::unique_ptr<runtime::LogRing> ring;
  std::unique_ptr<runtime::LogWriter> writer;
  if (!opt.log_path.empty()) {
    ring = std::make_unique<runtime::LogRing>(cfg.log.ring_capacity);
    writer = std::make_unique<runtime::LogWriter>(*ring);
    if (std::string err = writer->open(opt.log_path); !err.empty()) {
      r.error = "log: " + err;
      return r;
    }
  }
  Meter meter(plant, ring.get());
  runtime::Loop loop(rt, clock, cfg, &meter);
  std::atomic<bool> stop{false};
  const auto max_cycles = static_cast<std::uint64_t>(std::ceil(opt.max_sim_seconds * cfg.loop.rate_hz));
  const runtime::LoopStats& st = loop.run(stop, max_cycles);

  r.cycles = st.cycles;
  r.sim_seconds = static_cast<double>(st.cycles) / cfg.loop.rate_hz;
  r.finished = rt.script_done() && rt.at_rest();
  r.m.max_dq_mm = 1e3 * rt.max_abs_dq_engaged();
  meter.fill(r.m, r.worst_time_mismatch_s);
  r.m.identification = rt.payload().adapts();
  if (rt.payload().adapts()) {
    r.m.payload_ratio = meter.payload_kg() / config.plant_platform.mass.platform.mass;
    r.m.com_error_mm = 1e3 * (meter.payload_com() - config.plant_platform.mass.platform.com).norm();
  }
  if (rt.fault().fault != runtime::Fault::kNone)
    r.fault = runtime::to_string(rt.fault().fault);
  else if (!r.finished)
    r.fault = "timeout";
  if (writer) {
    const runtime::LogSummary log = writer->stop();
    if (!log.error.empty()) r.error = "log " + opt.log_path + ": " + log.error;
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  r.cpu_seconds = thread_cpu_seconds() - cpu0;
  return r;
}

}  // namespace stewart::sweep
