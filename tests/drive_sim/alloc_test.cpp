// The per-SYNC path of the drive simulator allocates nothing: six enabled
// drives, 10 000 SYNCs with their RPDOs, the TPDOs and heartbeats out, the
// plant advanced (operator new and malloc counted, tests/support/alloc_counter.hpp).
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
  const std::array<FaultSpec, 1> faults{drop};
  DriveSimulator sim(plant, s, buses, faults);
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
    bus->inject(co::sync_frame());
    if (cw == co::controlword::kEnableOperation && (wall / 1'000'000) % 20 == 0) bus->inject(co::heartbeat(127, co::NmtState::kOperational));
    wall += 1'000'000;
    sim.poll(wall);
    bus->discard();
  };
  bus->inject(co::nmt(co::NmtCommand::kStart, 0));
  for (int i = 1; i <= 6; ++i) {
    bus->inject(co::sdo_download(static_cast<std::uint8_t>(i), co::od::kModesOfOperation, 0, 10, 1));
    bus->inject(co::sdo_download(static_cast<std::uint8_t>(i), co::od::kConsumerHeartbeat, 1, (127u << 16) | 60u, 4));
  }
  sim.poll(wall);
  for (std::uint16_t cw : {co::controlword::kShutdown, co::controlword::kSwitchOn, co::controlword::kEnableOperation}) cycle(cw);
  for (int i = 0; i < 6; ++i) ASSERT_EQ(sim.drive(i).power_state(), co::PowerState::kOperationEnabled);

  const long long before = stewart::test::allocations();
  for (int k = 0; k < 10000; ++k) cycle(co::controlword::kEnableOperation);
  const long long n = stewart::test::allocations() - before;
  std::printf("10000 SYNCs: %lld allocations\n", n);
  EXPECT_EQ(n, 0);
  EXPECT_EQ(sim.counters().cycles, 10003u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(sim.drive(i).power_state(), co::PowerState::kOperationEnabled) << "leg " << i + 1;
}

}  // namespace
}  // namespace stewart::drive_sim
