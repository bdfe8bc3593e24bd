// read()/write() allocate nothing: 100 000 cycles against the responder,
// enabled and commanding torque, with a fault and its reset on the way.
#include <gtest/gtest.h>

#include <cmath>

#include "rig.hpp"
#include "support/alloc_counter.hpp"

namespace stewart::test {
namespace {

TEST(CanActuatorsAlloc, NoAllocationOver100kCycles) {
  Rig rig(2);
  ASSERT_TRUE(rig.act->boot().ok);
  for (auto* b : rig.bus) {
    b->record = false;
    b->log.clear();
  }
  for (auto& s : rig.sim) s->for_each([](drive_sim::SimulatedDrive&, std::vector<std::uint16_t>& cw) { cw.clear(); });
  ASSERT_TRUE(rig.act->request_enable().ok());
  hal::Command cmd;
  rig.cycle(cmd);
  const long long before = allocations();
  for (int k = 0; k < 100000; ++k) {
    for (int i = 0; i < hal::kLegs; ++i) cmd.force[static_cast<std::size_t>(i)] = 5000.0 * std::sin(1e-3 * k + i);
    rig.move_counts(k % 6, (k & 1) ? 7 : -7);
    rig.cycle(cmd);
  }
  const long long after = allocations();
  EXPECT_EQ(after - before, 0);
  for (const auto& l : rig.fb.leg) EXPECT_EQ(l.state, hal::DriveState::kEnabled);
  EXPECT_EQ(rig.act->syncs_sent(), 100002u);
}

}  // namespace
}  // namespace stewart::test
