// The cyclic path allocates nothing: after activation, 100 000 cycles of the
// runtime on the sim backend (read, checks, FK, reference, limits, IK,
// controller, write, plant) make 0 heap allocations and 0 minor page faults;
// and a run through every state and phase (engage, approach, track, park, a
// safe stop, a fault hold, resets) makes none either.
#include <sys/resource.h>

#include <algorithm>
#include <utility>
#include <vector>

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

// Every state and phase, and every transition an operator or a fault makes,
// from the first cycle on: 0 allocations in all of them.
TEST(Allocation, EveryStateAndTransitionAllocatesNothing) {
  trajectory::SinusoidOptions so;
  so.amplitude_scale = 0.3;
  so.duration = 1000.0;
  const trajectory::DemoSinusoid traj(so);
  TrajectorySource src(traj);
  SimRig rig(sim_config(), &src);
  std::vector<std::pair<State, Phase>> seen;
  seen.reserve(256);
  rig.recorder.states.reserve(256);  // the fixture's own record of the states: not the runtime's allocations
  rig.recorder.hook = [&seen](const Runtime& rt, const LogRecord&) {
    const std::pair<State, Phase> now{rt.state(), rt.phase()};
    if ((seen.empty() || seen.back() != now) && seen.size() < seen.capacity()) seen.push_back(now);
  };
  const auto run_for = [&rig](double seconds) { rig.run(rig.loop->stats().cycles + static_cast<std::uint64_t>(seconds * 1000.0)); };
  const auto run_until = [&rig](State s, double max_seconds) {
    for (int i = 0; i < static_cast<int>(max_seconds * 100.0) && rig.runtime->state() != s; ++i)
      rig.run(rig.loop->stats().cycles + 10);
    return rig.runtime->state() == s;
  };
  const long long before = stewart::test::allocations();
  rig.runtime->post(OperatorCommand::kEngage);  // BOOT -> PARKED -> ENGAGING (waiting, rising) -> ENGAGED
  const bool engaged = run_until(State::kEngaged, 20.0);
  for (int i = 0; i < 2000 && !rig.runtime->tracking(); ++i) run_for(0.01);  // approaching, then tracking
  run_for(1.0);
  const bool tracking = rig.runtime->tracking();
  rig.runtime->post(OperatorCommand::kPark);    // PARKING: decelerating, settling, descending -> PARKED
  const bool parked = run_until(State::kParked, 30.0);
  rig.runtime->post(OperatorCommand::kEngage);
  const bool engaged_again = run_until(State::kEngaged, 20.0);
  run_for(1.0);
  rig.runtime->post(OperatorCommand::kStop);    // SAFE_STOP: decelerating, settling, descending -> PARKED (latched)
  const bool stopped = run_until(State::kParked, 40.0);
  rig.runtime->post(OperatorCommand::kReset);
  run_for(0.1);
  const bool cleared = rig.runtime->fault().fault == Fault::kNone;
  rig.runtime->post(OperatorCommand::kEngage);
  const bool engaged_third = run_until(State::kEngaged, 20.0);
  rig.drives->inject_drive_fault(2, 0x2310);    // a drive fault: FAULT_HOLD
  const bool held = run_until(State::kFaultHold, 1.0);
  run_for(0.5);
  rig.runtime->post(OperatorCommand::kReset);   // FAULT_HOLD -> PARKED
  const bool reset = run_until(State::kParked, 1.0);
  const long long allocs = stewart::test::allocations() - before;

  EXPECT_TRUE(engaged && tracking && parked && engaged_again && stopped && cleared && engaged_third && held && reset)
      << engaged << tracking << parked << engaged_again << stopped << cleared << engaged_third << held << reset;
  EXPECT_EQ(allocs, 0);
  const auto visited = [&seen](State s, Phase p) { return std::find(seen.begin(), seen.end(), std::pair{s, p}) != seen.end(); };
  for (const auto& [s, p] : {std::pair{State::kParked, Phase::kNone}, {State::kEngaging, Phase::kWaitingForDrives},
                             {State::kEngaging, Phase::kRising}, {State::kEngaged, Phase::kApproaching},
                             {State::kEngaged, Phase::kTracking}, {State::kParking, Phase::kDecelerating},
                             {State::kParking, Phase::kDescending}, {State::kSafeStop, Phase::kDecelerating},
                             {State::kSafeStop, Phase::kSettling}, {State::kSafeStop, Phase::kDescending},
                             {State::kFaultHold, Phase::kNone}})
    EXPECT_TRUE(visited(s, p)) << to_string(s) << "/" << to_string(p);
  std::printf("%zu state/phase changes over %llu cycles: %lld allocations\n", seen.size(),
              static_cast<unsigned long long>(rig.loop->stats().cycles), allocs);
}

}  // namespace
}  // namespace stewart::runtime::test
