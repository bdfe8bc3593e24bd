// The cyclic path allocates nothing: after activation, 100 000 cycles of the
// runtime on the sim backend (read, checks, FK, reference, limits, IK,
// controller, write, plant) make 0 heap allocations and 0 minor page faults.
#include <sys/resource.h>

#include <gtest/gtest.h>

#include "fixture.hpp"
#include "stewart/trajectory/sinusoid.hpp"
#include "support/alloc_counter.hpp"

namespace stewart::runtime::test {
namespace {

long minor_faults() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_minflt;
}

TEST(Allocation, HundredThousandCyclesAllocateNothing) {
  trajectory::SinusoidOptions so;
  so.amplitude_scale = 0.3;
  so.duration = 1000.0;
  const trajectory::DemoSinusoid traj(so);
  TrajectorySource src(traj);
  SimRig rig(sim_config(), &src);
  rig.runtime->post(OperatorCommand::kEngage);
  rig.run(8000);  // warm-up: engage, approach, tracking
  ASSERT_EQ(rig.runtime->state(), State::kEngaged);
  const long long allocs = stewart::test::allocations();
  const long faults = minor_faults();
  rig.run(rig.loop->stats().cycles + 100000);
  const long long new_allocs = stewart::test::allocations() - allocs;
  const long new_faults = minor_faults() - faults;
  EXPECT_EQ(rig.runtime->state(), State::kEngaged);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kNone);
  EXPECT_EQ(new_allocs, 0);
  EXPECT_EQ(new_faults, 0);
  std::printf("100000 cycles: %lld allocations, %ld minor page faults\n", new_allocs, new_faults);
}

}  // namespace
}  // namespace stewart::runtime::test
