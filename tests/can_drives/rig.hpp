// A master (CanActuators) on FakeTransports with FakeDrives behind them:
// legs 0..5 as nodes 1..6, spread over `buses` buses in order.
#pragma once

#include <memory>
#include <vector>

#include "fake_bus.hpp"
#include "stewart/drives/can_actuators.hpp"

namespace stewart::test {

struct Rig {
  explicit Rig(int buses = 1, drives::MasterOptions o = default_options(), std::function<void(Rig&)> before_boot = {}) {
    std::vector<std::unique_ptr<can::Transport>> t;
    for (int b = 0; b < buses; ++b) {
      auto ft = std::make_unique<FakeTransport>("fake" + std::to_string(b));
      bus.push_back(ft.get());
      sim.push_back(std::make_unique<FakeDrives>(*ft));
      t.push_back(std::move(ft));
    }
    std::array<drives::DriveSpec, hal::kLegs> spec{};
    for (int i = 0; i < hal::kLegs; ++i) {
      auto& s = spec[static_cast<std::size_t>(i)];
      s.bus = i * buses / hal::kLegs;
      s.node = static_cast<std::uint8_t>(i + 1);
      s.scaling.zero_offset = 3.0;
      sim[static_cast<std::size_t>(s.bus)]->add(s.node);
    }
    if (before_boot) before_boot(*this);
    act = std::make_unique<drives::CanActuators>(std::move(t), spec, o, &clock);
  }
  static drives::MasterOptions default_options() {
    drives::MasterOptions o;
    o.sdo_timeout = 0.005;
    o.boot_timeout = 0.01;
    return o;
  }
  FakeDrives::Drive& drive(int leg) {
    const int buses = static_cast<int>(bus.size());
    return sim[static_cast<std::size_t>(leg * buses / hal::kLegs)]->drive(static_cast<std::uint8_t>(leg + 1));
  }
  FakeDrives& drives_of(int leg) {
    const int buses = static_cast<int>(bus.size());
    return *sim[static_cast<std::size_t>(leg * buses / hal::kLegs)];
  }
  // One loop cycle: read, command, write, then the period passes.
  void cycle(const hal::Command& cmd = {}) {
    act->read(fb);
    act->write(cmd);
    act->end_cycle();  // as the backend's clock does: a no-op after write()
    clock.now += 1'000'000;
  }
  // A cycle in which the runtime does not write (parked, awaiting enable).
  void idle_cycle() {
    act->read(fb);
    act->end_cycle();
    clock.now += 1'000'000;
  }

  FakeClock clock;
  std::vector<FakeTransport*> bus;
  std::vector<std::unique_ptr<FakeDrives>> sim;
  std::unique_ptr<drives::CanActuators> act;
  hal::Feedback fb;
};

}  // namespace stewart::test
