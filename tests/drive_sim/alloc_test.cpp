// The per-SYNC path of the drive simulator allocates nothing: six enabled
// drives with 0x60FD in an event-driven TPDO3 and a CiA 401 module (its
// RPDO1 at every SYNC, its inputs event-driven), 10 000 SYNCs with their
// RPDOs, the TPDOs and heartbeats out, the plant advanced, the safety knobs
// and the modules' output record on the way (operator new and malloc
// counted, tests/support/alloc_counter.hpp).
#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "drive_sim/fake_bus.hpp"
#include "stewart/canopen/cia402.hpp"
#include "stewart/drive_sim/simulator.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::drive_sim {
namespace {

namespace co = canopen;

struct CountingObserver final : CycleObserver {
  void on_cycle(double, const sim::Plant&) noexcept override { ++cycles; }
  void on_io_outputs(double, int, const SimulatedIoModule&, SimulatedIoModule::OutputCause) noexcept override { ++changes; }
  long cycles = 0, changes = 0;
};

TEST(DriveSimAlloc, TenThousandSyncsAllocateNothing) {
  const PlatformDescription p = reference_platform();
  sim::Plant plant(p, sim::PlantConfig{});
  plant.reset_at_rest(p.neutral);
  auto bus = std::make_unique<test::FakeBus>();
  std::array<can::Transport*, 1> buses{bus.get()};
  SimulatorSettings s;
  for (auto& k : s.scaling) k.zero_offset = p.limits.hard_min;
  FaultSpec drop;
  drop.kind = FaultSpec::Kind::kDelay;  // exercise the delay ring on the way
  drop.at = 1.0;
  drop.leg = 1;
  drop.arg = 3;
  s.io_modules = {IoModuleSpec{0, 20, 2, 1}};
  FaultSpec limit;
  limit.kind = FaultSpec::Kind::kInput;  // 0x60FD bit 1 of leg 3 at 2 s: TPDO3 on change
  limit.at = 2.0;
  limit.leg = 2;
  limit.bit = 1;
  FaultSpec gate;
  gate.kind = FaultSpec::Kind::kIoInput;  // the module's line 2.3 opens at 3 s: TPDO1 on change
  gate.at = 3.0;
  gate.node = 20;
  gate.group = 2;
  gate.bit = 3;
  gate.level = false;
  const std::array<FaultSpec, 3> faults{drop, limit, gate};
  DriveSimulator sim(plant, s, buses, faults);
  CountingObserver observer;
  sim.set_observer(&observer);
  std::int64_t wall = 0;
  sim.start(wall);
  const LegVec f = plant.dynamics().static_forces(p.neutral);
  std::array<std::int16_t, 6> torque{};
  for (int i = 0; i < 6; ++i)
    torque[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(std::lround(f[i] / DriveScaling{}.newtons_per_permille()));
  auto cycle = [&](std::uint16_t cw) {
    for (int i = 0; i < 6; ++i) {
      const auto t = static_cast<std::uint16_t>(torque[static_cast<std::size_t>(i)]);
      bus->inject(can::Frame::make(0x201u + static_cast<std::uint32_t>(i), {static_cast<std::uint8_t>(cw), static_cast<std::uint8_t>(cw >> 8),
                                                                            static_cast<std::uint8_t>(t), static_cast<std::uint8_t>(t >> 8)}));
    }
    // The module's outputs: a pattern that changes every 50 cycles.
    bus->inject(can::Frame::make(0x214, {static_cast<std::uint8_t>((wall / 50'000'000) & 0xFF)}));
    bus->inject(co::sync_frame());
    if (cw == co::controlword::kEnableOperation && (wall / 1'000'000) % 20 == 0) bus->inject(co::heartbeat(127, co::NmtState::kOperational));
    wall += 1'000'000;
    sim.poll(wall);
    bus->discard();
  };
  auto write = [&](std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size) {
    bus->inject(co::sdo_download(node, index, sub, v, size));
  };
  for (int i = 1; i <= 6; ++i) {
    const auto n = static_cast<std::uint8_t>(i);
    write(n, co::od::kModesOfOperation, 0, 10, 1);
    write(n, co::od::kConsumerHeartbeat, 1, (127u << 16) | 60u, 4);
    // TPDO3 = 0x60FD, type 254, event timer 100 ms (as the master maps it).
    write(n, 0x1A02, 0, 0, 1);
    write(n, 0x1A02, 1, 0x60FD0020, 4);
    write(n, 0x1A02, 0, 1, 1);
    write(n, 0x1802, 2, 254, 1);
    write(n, 0x1802, 5, 100, 2);
    write(n, 0x1802, 1, 0x380u + n, 4);
  }
  // The module: TPDO1 = both input groups (254, 100 ms), RPDO1 = the output group (type 1).
  write(20, 0x1016, 1, (127u << 16) | 60u, 4);
  write(20, 0x1800, 1, 0x80000194, 4);
  write(20, 0x1A00, 0, 0, 1);
  write(20, 0x1A00, 1, 0x60000108, 4);
  write(20, 0x1A00, 2, 0x60000208, 4);
  write(20, 0x1A00, 0, 2, 1);
  write(20, 0x1800, 2, 254, 1);
  write(20, 0x1800, 5, 100, 2);
  write(20, 0x1800, 1, 0x194, 4);
  write(20, 0x1400, 2, 1, 1);
  bus->inject(co::nmt(co::NmtCommand::kStart, 0));
  sim.poll(wall);
  for (int i = 0; i < 6; ++i) ASSERT_EQ(sim.drive(i).counters().sdo_aborts, 0u) << "leg " << i + 1;
  ASSERT_EQ(sim.io_module(0).counters().sdo_aborts, 0u);
  for (std::uint16_t cw : {co::controlword::kShutdown, co::controlword::kSwitchOn, co::controlword::kEnableOperation}) cycle(cw);
  for (int i = 0; i < 6; ++i) ASSERT_EQ(sim.drive(i).power_state(), co::PowerState::kOperationEnabled);

  const long long before = stewart::test::allocations();
  for (int k = 0; k < 10000; ++k) cycle(co::controlword::kEnableOperation);
  const long long n = stewart::test::allocations() - before;
  std::printf("10000 SYNCs: %lld allocations\n", n);
  EXPECT_EQ(n, 0);
  EXPECT_EQ(sim.counters().cycles, 10003u);
  EXPECT_EQ(sim.drive(2).digital_inputs(), 0x2u);
  EXPECT_EQ(sim.io_module(0).input(2), 0xF7u);
  EXPECT_GE(observer.changes, 100) << "the module's outputs changed every 50 cycles";
  EXPECT_EQ(sim.counters().faults_raised, 3u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(sim.drive(i).power_state(), co::PowerState::kOperationEnabled) << "leg " << i + 1;
}

}  // namespace
}  // namespace stewart::drive_sim
