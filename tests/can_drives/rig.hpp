// A master (CanActuators) on FakeTransports with simulated drives
// (drive_sim::SimulatedDrive) behind them: legs 0..5 as nodes 1..6, spread
// over `buses` buses in order, each at zero_offset 3 m and 1000 counts.
#pragma once

#include <memory>
#include <vector>

#include "fake_bus.hpp"
#include "stewart/drives/can_actuators.hpp"

namespace stewart::test {

struct Rig {
  using Setup = std::function<void(int leg, drive_sim::DriveSettings&)>;
  explicit Rig(int buses = 1, drives::MasterOptions o = default_options(), std::function<void(Rig&)> before_boot = {},
               const Setup& setup = {}) {
    std::vector<std::unique_ptr<can::Transport>> t;
    for (int b = 0; b < buses; ++b) {
      auto ft = std::make_unique<FakeTransport>("fake" + std::to_string(b));
      bus.push_back(ft.get());
      sim.push_back(std::make_unique<SimDrives>(*ft, clock.now));
      t.push_back(std::move(ft));
    }
    std::array<drives::DriveSpec, hal::kLegs> spec{};
    for (int i = 0; i < hal::kLegs; ++i) {
      auto& s = spec[static_cast<std::size_t>(i)];
      s.bus = i * buses / hal::kLegs;
      s.node = static_cast<std::uint8_t>(i + 1);
      s.scaling.zero_offset = 3.0;
      sim[static_cast<std::size_t>(s.bus)]->add(s.node, [&](drive_sim::DriveSettings& d) {
        if (setup) setup(i, d);
      });
    }
    if (before_boot) before_boot(*this);
    for (int i = 0; i < hal::kLegs; ++i) spec[static_cast<std::size_t>(i)].watch = watch[static_cast<std::size_t>(i)];
    act = std::make_unique<drives::CanActuators>(std::move(t), spec, o, &clock);
  }
  static drives::MasterOptions default_options() {
    drives::MasterOptions o;
    o.sdo_timeout = 0.005;
    o.boot_timeout = 0.01;
    return o;
  }
  drive_sim::SimulatedDrive& drive(int leg) { return drives_of(leg).drive(node(leg)); }
  SimDrives& drives_of(int leg) {
    const int buses = static_cast<int>(bus.size());
    return *sim[static_cast<std::size_t>(leg * buses / hal::kLegs)];
  }
  // Where the leg stands (the drive reports it at the next SYNC).
  sim::LegSample& leg(int leg) { return drives_of(leg).sample(node(leg)); }
  void move_counts(int l, std::int32_t counts) { leg(l).position += counts / canopen::DriveScaling{}.counts_per_metre; }
  void set_counts(int l, std::int32_t counts) { leg(l).position = 3.0 + counts / canopen::DriveScaling{}.counts_per_metre; }
  std::vector<std::uint16_t>& controlwords(int leg) { return drives_of(leg).controlwords(node(leg)); }
  static std::uint8_t node(int leg) { return static_cast<std::uint8_t>(leg + 1); }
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

  // How each leg's drive watches the master (before_boot may change it).
  std::array<drives::MasterWatch, hal::kLegs> watch{};
  FakeClock clock;
  std::vector<FakeTransport*> bus;
  std::vector<std::unique_ptr<SimDrives>> sim;
  std::unique_ptr<drives::CanActuators> act;
  hal::Feedback fb;
};

}  // namespace stewart::test
