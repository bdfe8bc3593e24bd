// The runtime on the simulated plant: the scripted run, and each watchdog
// tripping on its own fault and ending where it should.
#include <cmath>

#include <algorithm>

#include <gtest/gtest.h>

#include "stewart/runtime/stallable_clock.hpp"

#include "fixture.hpp"

namespace stewart::runtime::test {
namespace {

const trajectory::PaperTrajectory kPaper;

bool visited_in_order(const std::vector<State>& seen, std::initializer_list<State> want) {
  auto it = seen.begin();
  for (State s : want) {
    it = std::find(it, seen.end(), s);
    if (it == seen.end()) return false;
  }
  return true;
}

TEST(Runtime, ScriptedRunEngagesTracksThePaperTrajectoryAndParks) {
  TrajectorySource src(kPaper);
  SimRig rig(sim_config(), &src);
  ASSERT_TRUE(rig.runtime->error().empty()) << rig.runtime->error();
  rig.runtime->set_scripted(true);
  const LoopStats& st = rig.run(60000);
  EXPECT_TRUE(rig.runtime->script_done());
  EXPECT_EQ(rig.runtime->state(), State::kParked);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kNone) << to_string(rig.runtime->fault().fault);
  EXPECT_TRUE(visited_in_order(rig.recorder.states, {State::kEngaging, State::kEngaged, State::kParking, State::kParked}));
  EXPECT_EQ(st.overruns, 0u);
  // Tracking: the limited reference rounds the paper's corners, and the law follows it closely.
  EXPECT_LT(rig.runtime->max_abs_dq_engaged(), 3e-3);
  // Parked where it should be, on the brakes.
  EXPECT_LT((rig.plant.pose().position - rig.config.platform.park.position).norm(), 5e-3);
  EXPECT_EQ(rig.plant.total_end_stop_hits(), 0u);
}

// Runs the scripted paper run and injects a fault `at` seconds into ENGAGED.
struct FaultRun {
  std::unique_ptr<SimRig> rig;
  std::unique_ptr<TrajectorySource> src;
  LegVec lengths_at_fault = LegVec::Zero();
  double t_fault = -1.0;
};

FaultRun run_with_fault(std::function<void(SimRig&)> inject, double at = 3.0, std::uint64_t cycles = 20000,
                        daemon::DaemonConfig cfg = sim_config()) {
  FaultRun fr;
  fr.src = std::make_unique<TrajectorySource>(kPaper);
  fr.rig = std::make_unique<SimRig>(cfg, fr.src.get());
  fr.rig->runtime->set_scripted(true);
  SimRig& rig = *fr.rig;
  double engaged_at = -1.0;
  bool done = false;
  rig.recorder.hook = [&](const Runtime&, const LogRecord& rec) {
    if (rec.state == State::kEngaged && engaged_at < 0) engaged_at = rec.t;
    if (!done && engaged_at >= 0 && rec.t >= engaged_at + at) {
      done = true;
      fr.t_fault = rec.t;
      fr.lengths_at_fault = rig.plant.leg_length();
      inject(rig);
    }
  };
  rig.run(cycles);
  rig.recorder.hook = nullptr;
  return fr;
}

TEST(Watchdog, DriveFaultOnOneLegHoldsThePlatform) {
  FaultRun fr = run_with_fault([](SimRig& r) { r.drives->inject_drive_fault(2, 0x2310); });
  const Runtime& rt = *fr.rig->runtime;
  EXPECT_EQ(rt.fault().fault, Fault::kDriveFault);
  EXPECT_EQ(rt.fault().leg, 2);
  EXPECT_EQ(rt.fault().code, 0x2310u);
  EXPECT_EQ(rt.state(), State::kFaultHold);
  // The drives hold on their own: the platform has not dropped.
  EXPECT_LT((fr.rig->plant.leg_length() - fr.lengths_at_fault).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_EQ(fr.rig->plant.total_end_stop_hits(), 0u);
}

// A scripted run that ends in FAULT_HOLD ends only once the drives' own stop
// has finished: a fault at full speed (the paper trajectory's fastest
// stretch, ~0.5 m/s per leg) leaves the loop running until no leg moves.
TEST(Watchdog, FaultHoldEndsTheRunOnlyOnceThePlatformIsAtRest) {
  FaultRun fr = run_with_fault([](SimRig& r) { r.drives->inject_drive_fault(2, 0x2310); }, 8.5, 60000);
  SimRig& rig = *fr.rig;
  ASSERT_EQ(rig.runtime->state(), State::kFaultHold);
  EXPECT_TRUE(rig.runtime->at_rest());
  const double end = rig.time();
  EXPECT_GE(end - fr.t_fault, Runtime::kRestTime);
  EXPECT_LT(end - fr.t_fault, Runtime::kHoldLinger) << "the drives' stop never settled";
  EXPECT_LT(rig.plant.leg_velocity().cwiseAbs().maxCoeff(), Runtime::kRestVelocity);
}

TEST(Watchdog, StaleFeedbackIsAFault) {
  FaultRun fr = run_with_fault([](SimRig& r) { r.drives->freeze_feedback(4, true); });
  EXPECT_EQ(fr.rig->runtime->fault().fault, Fault::kFeedbackStale);
  EXPECT_EQ(fr.rig->runtime->fault().leg, 4);
  EXPECT_EQ(fr.rig->runtime->state(), State::kFaultHold);
}

TEST(Watchdog, NonFiniteFeedbackIsAFault) {
  FaultRun fr = run_with_fault([](SimRig& r) { r.drives->report_nan(0, true); });
  EXPECT_EQ(fr.rig->runtime->fault().fault, Fault::kFeedbackNonFinite);
  EXPECT_EQ(fr.rig->runtime->state(), State::kFaultHold);
}

TEST(Watchdog, PositionGlitchIsAFault) {
  FaultRun fr = run_with_fault([](SimRig& r) { r.drives->glitch_position(5, 0.02); });
  EXPECT_EQ(fr.rig->runtime->fault().fault, Fault::kFeedbackJump);
  EXPECT_EQ(fr.rig->runtime->fault().leg, 5);
}

TEST(SafeStop, OperatorStopFromFullSpeedTrackingStopsSynchronouslyAndParks) {
  // 1.5 s into the trajectory X moves at 0.2 m/s and alpha turns.
  FaultRun fr = run_with_fault([](SimRig& r) { r.runtime->post(OperatorCommand::kStop); }, 1.5, 30000);
  const Runtime& rt = *fr.rig->runtime;
  EXPECT_EQ(rt.fault().fault, Fault::kOperatorStop);
  EXPECT_EQ(rt.state(), State::kParked);
  EXPECT_TRUE(visited_in_order(fr.rig->recorder.states, {State::kEngaged, State::kSafeStop, State::kParked}));
  EXPECT_LT((fr.rig->plant.pose().position - fr.rig->config.platform.park.position).norm(), 5e-3);
  const double worst = rt.worst_stop_sync_error();
  std::printf("worst synchronisation error during the safe stop: %.3f mm\n", worst * 1e3);
  EXPECT_LT(worst, 2e-3);
  EXPECT_GT(worst, 0.0);
}


TEST(Watchdog, OneLongOverrunTripsTheLoopWatchdogAndTheRuntimeStopsSafely) {
  TrajectorySource src(kPaper);
  SimRig rig(sim_config(), &src);
  rig.runtime->set_scripted(true);
  StallableClock clock(*rig.clock);
  Loop loop(*rig.runtime, clock, rig.config, &rig.recorder);
  bool stalled = false;
  rig.recorder.hook = [&](const Runtime&, const LogRecord& rec) {
    if (!stalled && rec.state == State::kEngaged && rec.t > 8.0) {
      stalled = true;
      clock.stall(20'000'000);  // 20 ms: 20 periods, more than overrun_max_periods
    }
  };
  std::atomic<bool> stop{false};
  const LoopStats& st = loop.run(stop, 40000);
  rig.recorder.hook = nullptr;
  EXPECT_GE(st.overruns, 1u);
  EXPECT_GE(st.worst_overrun_ns, 19'000'000);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kLoopOverrun);
  EXPECT_EQ(rig.runtime->state(), State::kParked);
  EXPECT_TRUE(visited_in_order(rig.recorder.states, {State::kEngaged, State::kSafeStop, State::kParked}));
}

// Late cycles the loop rides through (fewer in a row than
// overrun_consecutive): the loop skips the deadlines it missed, the plant
// moves on in that time, and the reference keeps to the clock (the limiter
// stepped through the skipped periods, the reference history one entry per
// period), so tracking and the forces go on as if nothing happened: 0.03 mm
// and 1 N per cycle here. Before, the reference fell a period behind per
// deadline skipped: 1.16 mm of |dq| and force steps of 429 N per cycle in
// this rig (the fault matrix's sim row, with its feedback delay: the forces
// from 3.8 kN to 0 and then 4.9 kN within 12 ms).
TEST(Loop, LateCyclesAreRiddenThroughWithoutATransient) {
  TrajectorySource src(kPaper);
  SimRig rig(sim_config(), &src);
  rig.runtime->set_scripted(true);
  StallableClock clock(*rig.clock);
  Loop loop(*rig.runtime, clock, rig.config, &rig.recorder);
  int late = 0;
  double worst_dq_after = 0.0, worst_step = 0.0;
  LogRecord prev;
  bool have_prev = false;
  rig.recorder.hook = [&](const Runtime&, const LogRecord& rec) {
    // 13.6 s: ENGAGED at the paper run's fastest (~0.38 m/s per leg).
    if (rec.state == State::kEngaged && rec.t > 13.6 && late < 3) {
      ++late;
      clock.stall(1'500'000);  // each cycle 1.5 ms late: one deadline skipped
    }
    if (late > 0 && rec.t < 13.7) {
      for (int i = 0; i < kLegs; ++i) {
        worst_dq_after = std::max(worst_dq_after, std::abs(rec.dq[static_cast<std::size_t>(i)]));
        if (have_prev)
          worst_step = std::max(worst_step, std::abs(rec.tau[static_cast<std::size_t>(i)] - prev.tau[static_cast<std::size_t>(i)]));
      }
    }
    prev = rec;
    have_prev = true;
  };
  std::atomic<bool> stop{false};
  const LoopStats& st = loop.run(stop, 60000);
  rig.recorder.hook = nullptr;
  EXPECT_EQ(late, 3);
  EXPECT_GE(st.overruns, 3u);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kNone) << to_string(rig.runtime->fault().fault);
  std::printf("three late cycles at full speed: worst |dq| %.3f mm, worst force step %.0f N per cycle\n", worst_dq_after * 1e3,
              worst_step);
  EXPECT_LT(worst_dq_after, 0.1e-3) << "the reference kept to the clock";
  EXPECT_LT(worst_step, 50.0) << "no force transient";
}

// A setpoint stream that stops after `until` seconds.
class DyingStream final : public ReferenceSource {
 public:
  explicit DyingStream(double until) : until_(until) {}
  bool sample(double t, PoseSample& out) noexcept override {
    if (t > until_) return false;
    out = PoseSample{Pose{Vec3(0.05 * std::sin(t), 0.0, 2.0), Vec3::Zero()}, Vec6::Zero(), Vec6::Zero()};
    out.rate[0] = 0.05 * std::cos(t);
    return true;
  }
  bool finished(double) const noexcept override { return false; }

 private:
  double until_;
};

TEST(Watchdog, LostReferenceStreamHoldsThenParks) {
  DyingStream stream(2.0);
  daemon::DaemonConfig cfg = sim_config();
  SimRig rig(cfg, &stream);
  rig.runtime->post(OperatorCommand::kEngage);
  double held_pose_x = 0.0;
  bool checked_hold = false;
  double engaged_at = -1.0;
  rig.recorder.hook = [&](const Runtime&, const LogRecord& rec) {
    if (rec.state == State::kEngaged && engaged_at < 0) engaged_at = rec.t;
    // Between the stream's end and the park timeout the reference holds still.
    if (engaged_at >= 0 && rec.state == State::kEngaged && rec.t > engaged_at + 2.5 && !checked_hold) {
      held_pose_x = rec.pose_ref[0];
      checked_hold = true;
    }
    if (checked_hold && rec.state == State::kEngaged) {
      EXPECT_NEAR(rec.pose_ref[0], held_pose_x, 1e-6);
    }
  };
  rig.run(12000);
  rig.recorder.hook = nullptr;
  EXPECT_TRUE(checked_hold);
  EXPECT_TRUE(visited_in_order(rig.recorder.states, {State::kEngaged, State::kParking, State::kParked}));
  EXPECT_EQ(rig.runtime->state(), State::kParked);
}

TEST(Reset, ClearsALatchedFaultOnlyWhenItsCauseIsGone) {
  FaultRun fr = run_with_fault([](SimRig& r) { r.drives->inject_drive_fault(1, 0x5530, /*persistent=*/true); }, 2.0, 12000);
  SimRig& rig = *fr.rig;
  ASSERT_EQ(rig.runtime->state(), State::kFaultHold);
  rig.runtime->set_scripted(false);  // an operator takes over
  rig.runtime->post(OperatorCommand::kReset);
  rig.run(rig.loop->stats().cycles + 10);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kDriveFault) << "reset must not clear a fault whose cause persists";
  EXPECT_EQ(rig.runtime->state(), State::kFaultHold);
  // The drive recovers (fault no longer persistent): now reset works.
  rig.drives->inject_drive_fault(1, 0x5530, /*persistent=*/false);
  rig.runtime->post(OperatorCommand::kReset);
  rig.run(rig.loop->stats().cycles + 10);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kNone);
  rig.run(rig.loop->stats().cycles + 10);
  EXPECT_EQ(rig.runtime->state(), State::kParked);
  // And the platform can be engaged again.
  rig.runtime->post(OperatorCommand::kEngage);
  rig.run(rig.loop->stats().cycles + 100);
  EXPECT_EQ(rig.runtime->state(), State::kEngaging);
}

// A drive that needs 1.5 s to reach "operation enabled" (brake release, a
// slow firmware): the default enable_timeout (0.5 s) latches drive-disabled
// on that leg, saying it timed out while enabling and in which state; with
// [watchdog] enable_timeout = 2 the same drive engages and the run tracks.
TEST(Watchdog, ASlowDriveNeedsALongerEnableTimeout) {
  auto run = [](double enable_timeout) {
    daemon::DaemonConfig cfg = sim_config();
    cfg.watchdog.enable_timeout = enable_timeout;
    auto src = std::make_unique<TrajectorySource>(kPaper);
    auto rig = std::make_unique<SimRig>(cfg, src.get());
    rig->drives->delay_enable(3, 1.5);
    rig->runtime->set_scripted(true);
    rig->run(6000);
    return std::make_pair(std::move(rig), std::move(src));
  };
  auto [slow, src1] = run(0.5);
  const FaultRecord& f = slow->runtime->fault();
  EXPECT_EQ(f.fault, Fault::kDriveDisabled);
  EXPECT_EQ(f.leg, 3);
  EXPECT_NE(f.code & kEnableTimedOut, 0u) << "timed out while enabling, not dropped out";
  EXPECT_EQ(static_cast<hal::DriveState>(f.code & 0xFFu), hal::DriveState::kDisabled);
  EXPECT_NEAR(static_cast<double>(f.stamp_ns) * 1e-9, 0.5, 0.01);
  auto [patient, src2] = run(2.0);
  EXPECT_EQ(patient->runtime->fault().fault, Fault::kNone);
  const auto& states = patient->recorder.states;
  EXPECT_NE(std::find(states.begin(), states.end(), State::kEngaged), states.end());
}

// Brakes that close 0.1 s after the drives let go ([sim.drive]
// brake_engage_delay; [can.drive] brake_engage_ms on CAN): a park disables
// the drives and reports PARKED only once the brakes hold, PARKING's braking
// phase until then. The disabled drives hold their legs meanwhile, and an
// engage asked for during it waits for PARKED.
TEST(Runtime, AParkReportsParkedOnlyOnceTheBrakesHold) {
  daemon::DaemonConfig cfg = sim_config();
  cfg.sim.drive.brake_engage_delay = 0.1;
  SimRig rig(cfg, nullptr);
  EXPECT_DOUBLE_EQ(rig.drives->brake_engage_time(), 0.1);
  rig.runtime->post(OperatorCommand::kEngage);
  rig.run(6000);  // the rise from park to neutral takes ~3.75 s
  ASSERT_EQ(rig.runtime->state(), State::kEngaged);
  rig.runtime->post(OperatorCommand::kPark);
  double braking_at = -1.0, parked_at = -1.0, moved = 0.0;
  std::array<double, 6> q0{};
  bool engage_posted = false;
  rig.recorder.hook = [&](const Runtime& rt, const LogRecord& rec) {
    if (rt.phase() == Phase::kBraking && braking_at < 0) {
      braking_at = rec.t;
      q0 = rec.q;
    }
    if (braking_at >= 0 && parked_at < 0) {
      for (int i = 0; i < 6; ++i) moved = std::max(moved, std::abs(rec.q[static_cast<std::size_t>(i)] - q0[static_cast<std::size_t>(i)]));
      if (!engage_posted && rec.t > braking_at + 0.05) {
        engage_posted = true;
        rig.runtime->post(OperatorCommand::kEngage);  // while the brakes close
      }
    }
    if (rec.state == State::kParked && parked_at < 0) parked_at = rec.t;
  };
  rig.run(rig.loop->stats().cycles + 8000);
  rig.recorder.hook = nullptr;
  ASSERT_GE(braking_at, 0.0) << "never braked";
  ASSERT_GE(parked_at, 0.0) << "never parked";
  std::printf("braking %.4f s, legs moved %.4f mm meanwhile\n", parked_at - braking_at, moved * 1e3);
  EXPECT_NEAR(parked_at - braking_at, 0.1, 1.5e-3);
  EXPECT_LT(moved, 1e-4) << "the disabled drives hold their legs until the brakes close";
  EXPECT_TRUE(visited_in_order(rig.recorder.states, {State::kEngaged, State::kParking, State::kParked}));
  // The engage asked for while braking was not taken then: nothing left PARKING early.
  EXPECT_NE(rig.runtime->state(), State::kEngaged);
}

// A scripted run whose fault latches before it engaged (a drive in fault at
// boot; on CAN, drives whose positions make no pose: unhomed incremental
// encoders) never engages: it ends at once with the fault, rather than
// cycling parked for ever with nobody there to reset it.
TEST(Runtime, AScriptedRunThatCannotEngageEnds) {
  TrajectorySource src(kPaper);
  SimRig rig(sim_config(), &src);
  rig.drives->inject_drive_fault(2, 0x2310);
  rig.runtime->set_scripted(true);
  const LoopStats& st = rig.run(100000);
  EXPECT_TRUE(rig.runtime->script_done());
  EXPECT_LT(st.cycles, 10u);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kDriveFault);
  EXPECT_EQ(rig.runtime->state(), State::kParked);
  EXPECT_EQ(rig.recorder.states, std::vector<State>({State::kParked}));
}

TEST(Runtime, EngageIsRefusedWhileAFaultIsLatched) {
  TrajectorySource src(kPaper);
  SimRig rig(sim_config(), &src);
  rig.drives->inject_drive_fault(0, 0x1000);
  rig.runtime->post(OperatorCommand::kEngage);
  rig.run(200);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kDriveFault);
  EXPECT_EQ(rig.runtime->state(), State::kParked);
  EXPECT_EQ(rig.plant.force_command().cwiseAbs().maxCoeff() > 0.0, true);  // brakes hold, nothing drives
}

TEST(Runtime, StopRequestParksFirstThenTheLoopEnds) {
  TrajectorySource src(kPaper);
  SimRig rig(sim_config(), &src);
  rig.runtime->set_scripted(true);
  rig.recorder.hook = [&](const Runtime&, const LogRecord& rec) {
    if (rec.state == State::kEngaged && rec.t > 6.0) rig.stop.store(true);
  };
  const LoopStats& st = rig.run(60000);
  rig.recorder.hook = nullptr;
  EXPECT_LT(st.cycles, 60000u);
  EXPECT_EQ(rig.runtime->state(), State::kParked);
  EXPECT_EQ(rig.runtime->fault().fault, Fault::kNone);
  EXPECT_TRUE(visited_in_order(rig.recorder.states, {State::kEngaged, State::kParking, State::kParked}));
}

TEST(Runtime, BadControllerIsAConfigureError) {
  daemon::DaemonConfig cfg = sim_config();
  cfg.controller.name = "no-such-law";
  TrajectorySource src(kPaper);
  SimRig rig(cfg, &src);
  EXPECT_FALSE(rig.runtime->error().empty());
}

}  // namespace
}  // namespace stewart::runtime::test
