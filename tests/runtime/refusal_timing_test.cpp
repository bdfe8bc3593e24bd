// Commands the runtime refuses say why (commands.hpp): each refusal is
// counted and recorded with its reason, leg and code, for the log, the status
// line and the telemetry; nothing about a refusal latches a fault of its own.
// And the loop's timing reaches every record: the work of each cycle on
// CLOCK_MONOTONIC and the overruns so far, also under simulated time.
#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "fixture.hpp"
#include "stewart/runtime/monotonic.hpp"

namespace stewart::runtime::test {
namespace {

// Runs the rig until pred() or max cycles; true when pred() held.

// One cycle with `c` posted before it; the rig's clock then advances a period.
void cycle_with(SimRig& rig, OperatorCommand c) {
  rig.runtime->post(c);
  rig.runtime->cycle(rig.clock->now_ns());
  rig.clock->sleep_until(rig.clock->now_ns() + 1'000'000);
}
void idle(SimRig& rig, int n) {
  for (int k = 0; k < n; ++k) {
    rig.runtime->cycle(rig.clock->now_ns());
    rig.clock->sleep_until(rig.clock->now_ns() + 1'000'000);
  }
}

TEST(Refusals, EngageWithAFaultLatchedSaysSoAndLatchesNothingMore) {
  SimRig rig(sim_config(), nullptr);
  idle(rig, 3);
  cycle_with(rig, OperatorCommand::kStop);  // parked: latches operator-stop, nothing moves
  ASSERT_EQ(rig.runtime->fault().fault, Fault::kOperatorStop);
  const std::uint64_t faults = rig.runtime->counters().faults;
  cycle_with(rig, OperatorCommand::kEngage);
  EXPECT_EQ(rig.runtime->state(), State::kParked);
  EXPECT_EQ(rig.runtime->counters().refusals, 1u);
  EXPECT_EQ(rig.runtime->counters().faults, faults) << "a refusal is not a fault";
  const Runtime::Refused& r = rig.runtime->last_refusal();
  EXPECT_EQ(r.command, OperatorCommand::kEngage);
  EXPECT_EQ(r.reason, CommandRefusal::kFaultLatched);
  const LogRecord& rec = rig.runtime->record();
  EXPECT_EQ(rec.refusals, 1u);
  EXPECT_EQ(rec.refusal, static_cast<std::uint8_t>(CommandRefusal::kFaultLatched));
  EXPECT_EQ(rec.refused_command, static_cast<std::uint8_t>(OperatorCommand::kEngage));
  EXPECT_EQ(describe_refusal(r.command, r.reason, r.leg, r.code), "engage refused: a fault is latched: reset it once its cause is gone");
}

TEST(Refusals, ResetWithoutAFaultAndEngageWhileEngagingAreCounted) {
  SimRig rig(sim_config(), nullptr);
  idle(rig, 3);
  cycle_with(rig, OperatorCommand::kReset);
  EXPECT_EQ(rig.runtime->last_refusal().reason, CommandRefusal::kNoFault);
  cycle_with(rig, OperatorCommand::kEngage);
  ASSERT_EQ(rig.runtime->state(), State::kEngaging);
  cycle_with(rig, OperatorCommand::kEngage);
  EXPECT_EQ(rig.runtime->last_refusal().reason, CommandRefusal::kNotParked);
  EXPECT_EQ(rig.runtime->last_refusal().code, static_cast<std::uint32_t>(State::kEngaging));
  EXPECT_EQ(rig.runtime->counters().refusals, 2u);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kNone);
}

TEST(Refusals, AResetBesideAStopAndAResetDuringASafeStop) {
  SimRig rig(sim_config(), nullptr);
  idle(rig, 3);
  cycle_with(rig, OperatorCommand::kEngage);
  idle(rig, 50);
  ASSERT_EQ(rig.runtime->state(), State::kEngaging);
  rig.runtime->post(OperatorCommand::kReset);
  cycle_with(rig, OperatorCommand::kStop);  // both in one cycle: the stop wins
  EXPECT_EQ(rig.runtime->state(), State::kSafeStop);
  EXPECT_EQ(rig.runtime->last_refusal().command, OperatorCommand::kReset);
  EXPECT_EQ(rig.runtime->last_refusal().reason, CommandRefusal::kSuperseded);
  cycle_with(rig, OperatorCommand::kReset);  // the safe stop runs to park first
  EXPECT_EQ(rig.runtime->last_refusal().reason, CommandRefusal::kStopRunning);
  EXPECT_EQ(rig.runtime->counters().refusals, 2u);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kOperatorStop);
}

TEST(Refusals, AResetWhoseCauseRemainsIsRefusedWhenItsWindowCloses) {
  SimRig rig(sim_config(), nullptr);
  idle(rig, 3);
  rig.drives->report_nan(4, true);  // leg 5 reads NaN, for good
  idle(rig, 2);
  ASSERT_EQ(rig.runtime->fault().fault, Fault::kFeedbackNonFinite);
  cycle_with(rig, OperatorCommand::kReset);
  EXPECT_EQ(rig.runtime->counters().refusals, 0u) << "asked: the drives reset; the cause is judged over the window";
  idle(rig, 250);  // past the 200 ms reset window
  EXPECT_EQ(rig.runtime->last_refusal().reason, CommandRefusal::kCauseRemains);
  EXPECT_EQ(rig.runtime->last_refusal().code, static_cast<std::uint32_t>(Fault::kFeedbackNonFinite));
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kFeedbackNonFinite) << "still latched";
}

TEST(Refusals, APersistentDriveFaultRefusesTheResetWithItsLegAndCode) {
  SimRig rig(sim_config(), nullptr);
  idle(rig, 3);
  rig.drives->inject_drive_fault(1, 0x7500, /*persistent=*/true);
  idle(rig, 2);
  ASSERT_EQ(rig.runtime->fault().fault, Fault::kDriveFault);
  cycle_with(rig, OperatorCommand::kReset);
  const Runtime::Refused& r = rig.runtime->last_refusal();
  EXPECT_EQ(r.reason, CommandRefusal::kFaultPersists);
  EXPECT_EQ(r.leg, 1);
  EXPECT_EQ(r.code >> 16, static_cast<std::uint32_t>(hal::Refusal::kFaultPersists));
  EXPECT_EQ(r.code & 0xFFFFu, 0x7500u);
  EXPECT_EQ(describe_refusal(r.command, r.reason, r.leg, r.code),
            "reset refused: a drive's fault persists: leg 2: still in fault (code 0x7500)");
}

// A scripted run whose engage is refused ends at once, without moving.
TEST(Refusals, AScriptedRunThatCannotEngageEndsRefused) {
  TrajectorySource src(trajectory::PaperTrajectory{});
  SimRig rig(sim_config(), &src);
  rig.runtime->set_scripted(true);
  rig.runtime->post(OperatorCommand::kStop);  // latched in the first cycle, before the scripted engage is taken
  rig.run(2000);
  EXPECT_TRUE(rig.runtime->script_done());
  EXPECT_TRUE(rig.runtime->script_refused());
  EXPECT_EQ(rig.runtime->state(), State::kParked);
  EXPECT_EQ(rig.runtime->last_refusal().reason, CommandRefusal::kSuperseded) << "the scripted engage beside the stop";
  EXPECT_LT(rig.runtime->counters().cycles, 10u);
}

// ------------------------------------------------------------------ timing

// The loop on the wall clock (CLOCK_MONOTONIC, absolute deadlines), its
// drives taking 1.5 ms of each 1 ms period: every cycle overruns.
class MonotonicClock final : public hal::Clock {
 public:
  std::int64_t now_ns() noexcept override { return monotonic_ns(); }
  void sleep_until(std::int64_t d) noexcept override { sleep_until_monotonic_ns(d); }
};

TEST(LoopTiming, EveryRecordCarriesItsCycleWorkAndTheOverrunsSoFar) {
  daemon::DaemonConfig cfg = sim_config();
  cfg.watchdog.overrun_consecutive = 1000000;  // this test loads the loop on purpose
  cfg.watchdog.overrun_max_periods = 1e6;
  sim::Plant plant(cfg.platform, cfg.sim);
  plant.reset_at_rest(cfg.platform.park);
  sim::SimActuators drives(plant);
  Runtime rt(cfg, drives, nullptr);
  // The load: each cycle's observer spins 1.5 ms of wall time (outside the
  // work the loop measures, inside its period). 200 cycles of 1 ms: ~0.3 s
  // of wall time, whatever the machine's load (a slower one only adds
  // overruns).
  struct Load final : CycleObserver {
    std::vector<double> cycle_us;
    std::vector<std::uint32_t> overruns;
    void on_cycle(const Runtime&, const LogRecord& rec) noexcept override {
      cycle_us.push_back(rec.cycle_us);
      overruns.push_back(rec.overruns);
      const std::int64_t until = monotonic_ns() + 1'500'000;
      while (monotonic_ns() < until) {
      }
    }
  } load;
  load.cycle_us.reserve(300);
  load.overruns.reserve(300);
  MonotonicClock clock;
  Loop loop(rt, clock, cfg, &load);
  std::atomic<bool> never{false};
  const LoopStats& st = loop.run(never, 200);
  ASSERT_EQ(load.cycle_us.size(), 200u);
  EXPECT_GE(st.overruns, 150u) << "1.5 ms of each 1 ms period: (nearly) every cycle overruns";
  for (std::size_t k = 0; k < load.cycle_us.size(); ++k) ASSERT_GT(load.cycle_us[k], 0.0) << "cycle " << k;
  EXPECT_LE(st.overruns - load.overruns.back(), 1u)
      << "the record says the overruns the loop had counted when it was made (the last cycle's own comes after it)";
  EXPECT_GE(load.overruns.back(), 140u);
  EXPECT_NEAR(st.worst_cycle_us, *std::max_element(load.cycle_us.begin(), load.cycle_us.end()), 1e-9);
}

}  // namespace
}  // namespace stewart::runtime::test
