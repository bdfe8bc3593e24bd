// read()/write() allocate nothing: 100 000 cycles against the responder,
// enabled and commanding torque; and with the safety lines (a drive's TPDO3, a CiA 401 module's TPDO1 and
// RPDO1) read_inputs()/write_outputs() allocate nothing either.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "io_module_peer.hpp"
#include "rig.hpp"
#include "support/alloc_counter.hpp"

namespace stewart::test {
namespace {

TEST(CanActuatorsAlloc, NoAllocationOver100kCycles) {
  Rig rig(2);
  // Lines on both buses: a drive's inputs and a module with inputs and outputs on bus 1.
  IoModulePeer mod(*rig.bus[1], rig.clock.now, 20, 2, 1);
  std::array<hal::DigitalSource, 3> in{};
  in[0].kind = hal::DigitalSource::Kind::kDrive;
  in[0].leg = 1;
  in[0].bit = 31;
  in[1].kind = hal::DigitalSource::Kind::kIoModule;
  in[1].bus = 1;
  in[1].node = 20;
  in[1].group = 2;
  in[1].bit = 4;
  in[2] = in[1];
  in[2].group = 1;
  std::array<hal::DigitalSource, 1> out{in[1]};
  out[0].group = 1;
  ASSERT_TRUE(rig.act->configure(in, out).ok);
  ASSERT_TRUE(rig.act->boot().ok);
  for (auto* b : rig.bus) {
    b->record = false;
    b->log.clear();
  }
  for (auto& s : rig.sim) s->for_each([](drive_sim::SimulatedDrive&, std::vector<std::uint16_t>& cw) { cw.clear(); });
  ASSERT_TRUE(rig.act->request_enable().ok());
  hal::Command cmd;
  std::array<hal::InputLevel, 3> lv{};
  std::array<bool, 1> level{};
  rig.cycle(cmd);
  const long long before = allocations();
  int known = 0, changes = 0;
  for (int k = 0; k < 100000; ++k) {
    for (int i = 0; i < hal::kLegs; ++i) cmd.force[static_cast<std::size_t>(i)] = 5000.0 * std::sin(1e-3 * k + i);
    rig.move_counts(k % 6, (k & 1) ? 7 : -7);
    if (k % 250 == 0) {
      mod.set_input(2, 4, (k / 250) % 2 == 0);
      ++changes;
    }
    level[0] = (k / 100) % 2 == 0;
    rig.act->read(rig.fb);
    rig.act->read_inputs(lv);
    rig.act->write_outputs(level);
    rig.act->write(cmd);
    rig.act->end_cycle();
    rig.clock.now += 1'000'000;
    known += lv[0].known && lv[1].known && lv[2].known ? 1 : 0;
  }
  const long long after = allocations();
  EXPECT_EQ(after - before, 0);
  for (const auto& l : rig.fb.leg) EXPECT_EQ(l.state, hal::DriveState::kEnabled);
  EXPECT_EQ(rig.act->syncs_sent(), 100002u);
  EXPECT_GE(known, 99000) << "the lines were read, not only asked for";
  EXPECT_EQ(changes, 400);
  level[0] = true;
  rig.act->write_outputs(level);
  rig.cycle(cmd);
  EXPECT_EQ(mod.output(1), 0x10) << "the output line (group 1 bit 4) went out";
}

}  // namespace
}  // namespace stewart::test
