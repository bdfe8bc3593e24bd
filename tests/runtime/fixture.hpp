// A runtime on the simulated plant, as stewartd builds it: plant at the park
// pose on its brakes, simulated drives, simulated time.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <vector>

#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/loop.hpp"
#include "stewart/runtime/runtime.hpp"
#include "stewart/sim/sim_actuators.hpp"
#include "stewart/trajectory/paper.hpp"

namespace stewart::runtime::test {

inline daemon::DaemonConfig sim_config() {
  daemon::DaemonConfig c;
  c.platform = reference_platform();
  c.sim.sensor.latency_cycles = 1;  // as over CAN
  return c;
}

// Records the state sequence and lets a test act at a given time.
class Recorder final : public CycleObserver {
 public:
  std::vector<State> states;
  std::function<void(const Runtime&, const LogRecord&)> hook;
  void on_cycle(const Runtime& rt, const LogRecord& rec) noexcept override {
    if (states.empty() || states.back() != rec.state) states.push_back(rec.state);
    if (hook) hook(rt, rec);
  }
};

struct SimRig {
  explicit SimRig(const daemon::DaemonConfig& cfg, ReferenceSource* source)
      : config(cfg), plant(cfg.platform, cfg.sim) {
    plant.reset_at_rest(cfg.platform.park);
    drives = std::make_unique<sim::SimActuators>(plant);
    clock = std::make_unique<sim::SimClock>(plant);
    runtime = std::make_unique<Runtime>(config, *drives, source);
    loop = std::make_unique<Loop>(*runtime, *clock, config, &recorder);
  }
  const LoopStats& run(std::uint64_t max_cycles) { return loop->run(stop, max_cycles); }
  double time() const { return plant.time(); }

  daemon::DaemonConfig config;
  sim::Plant plant;
  std::unique_ptr<sim::SimActuators> drives;
  std::unique_ptr<sim::SimClock> clock;
  std::unique_ptr<Runtime> runtime;
  Recorder recorder;
  std::unique_ptr<Loop> loop;
  std::atomic<bool> stop{false};
};

}  // namespace stewart::runtime::test
