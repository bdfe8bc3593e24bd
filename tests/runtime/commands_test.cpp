// Operator commands are never lost and a stop always wins: commands posted in
// the same cycle are all taken, most restrictive first, whichever thread
// posted them and in whatever order (the runtime's own park at the end of a
// script, SIGINT's park from the loop, a host's stop).
#include <atomic>
#include <chrono>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "fixture.hpp"

namespace stewart::runtime::test {
namespace {

// One cycle more of the rig's loop.
void step(SimRig& rig, std::uint64_t n = 1) { rig.run(rig.loop->stats().cycles + n); }

// A rig one cycle after boot: PARKED, nothing latched.
std::unique_ptr<SimRig> parked_rig() {
  auto rig = std::make_unique<SimRig>(sim_config(), nullptr);
  step(*rig);
  EXPECT_EQ(rig->runtime->state(), State::kParked);
  return rig;
}

TEST(Commands, AStopPostedBeforeAParkInTheSameCycleWins) {
  auto rig = parked_rig();
  rig->runtime->post(OperatorCommand::kEngage);
  step(*rig, 50);
  ASSERT_EQ(rig->runtime->state(), State::kEngaging);
  rig->runtime->post(OperatorCommand::kStop);
  rig->runtime->post(OperatorCommand::kPark);  // the old single slot kept only this one
  step(*rig);
  EXPECT_EQ(rig->runtime->fault().fault, Fault::kOperatorStop);
  EXPECT_EQ(rig->runtime->state(), State::kSafeStop);
}

TEST(Commands, AStopPostedAfterAParkInTheSameCycleWins) {
  auto rig = parked_rig();
  rig->runtime->post(OperatorCommand::kEngage);
  step(*rig, 50);
  ASSERT_EQ(rig->runtime->state(), State::kEngaging);
  rig->runtime->post(OperatorCommand::kPark);
  rig->runtime->post(OperatorCommand::kStop);
  step(*rig);
  EXPECT_EQ(rig->runtime->fault().fault, Fault::kOperatorStop);
  EXPECT_EQ(rig->runtime->state(), State::kSafeStop);
}

TEST(Commands, AnEngageBesideAParkOrAStopIsDroppedAndCounted) {
  auto rig = parked_rig();
  rig->runtime->post(OperatorCommand::kEngage);
  rig->runtime->post(OperatorCommand::kPark);
  step(*rig, 20);
  EXPECT_EQ(rig->runtime->state(), State::kParked);
  EXPECT_EQ(rig->runtime->counters().commands, 2u);
  EXPECT_EQ(rig->runtime->counters().commands_superseded, 1u);
}

TEST(Commands, AResetBesideAStopDoesNotClearIt) {
  auto rig = parked_rig();
  rig->runtime->post(OperatorCommand::kReset);
  rig->runtime->post(OperatorCommand::kStop);
  step(*rig, 20);
  EXPECT_EQ(rig->runtime->fault().fault, Fault::kOperatorStop);
  // A reset on its own, later, clears it (the cause of an operator stop is gone at once).
  rig->runtime->post(OperatorCommand::kReset);
  step(*rig, 5);
  EXPECT_EQ(rig->runtime->fault().fault, Fault::kNone);
}

TEST(Commands, CommandsOfDifferentKindsPostedBetweenTwoCyclesAreAllTaken) {
  auto rig = parked_rig();
  rig->runtime->post(OperatorCommand::kStop);
  rig->runtime->post(OperatorCommand::kPark);
  rig->runtime->post(OperatorCommand::kReset);
  rig->runtime->post(OperatorCommand::kEngage);
  step(*rig);
  EXPECT_EQ(rig->runtime->counters().commands, 4u);
  EXPECT_EQ(rig->runtime->counters().commands_superseded, 2u);  // the reset and the engage
  EXPECT_EQ(rig->runtime->fault().fault, Fault::kOperatorStop);
}

// Threads race the loop: one posts park and engage as fast as it can (the
// loop's own SIGINT park, a host streaming commands), another posts one stop
// at a random moment. Once the stop's post() has returned, the next cycle
// must latch it, in every trial. With one last-writer-wins slot most trials
// lose the stop to a later park.
TEST(Commands, AStopRacingParksFromOtherThreadsIsNeverLost) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> delay_us(0, 400);
  constexpr int kTrials = 200;
  int latched = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    auto rig = parked_rig();
    std::atomic<bool> done{false};
    std::atomic<bool> stop_posted{false};
    std::thread parker([&] {
      while (!done.load(std::memory_order_acquire)) {
        rig->runtime->post(OperatorCommand::kPark);
        rig->runtime->post(OperatorCommand::kEngage);
      }
    });
    const int wait = delay_us(rng);
    std::thread stopper([&] {
      std::this_thread::sleep_for(std::chrono::microseconds(wait));
      rig->runtime->post(OperatorCommand::kStop);
      stop_posted.store(true, std::memory_order_release);
    });
    // Cycle until the stop has been posted, then once more. The cap is
    // generous: the stopper sleeps at most 0.4 ms, a cycle takes ~10 us.
    for (int k = 0; k < 2'000'000 && !stop_posted.load(std::memory_order_acquire); ++k) step(*rig);
    step(*rig);
    const Fault f = rig->runtime->fault().fault;
    done.store(true, std::memory_order_release);
    parker.join();
    stopper.join();
    EXPECT_EQ(f, Fault::kOperatorStop) << "trial " << trial << ": the stop was lost";
    if (f == Fault::kOperatorStop) ++latched;
  }
  EXPECT_EQ(latched, kTrials);
}

}  // namespace
}  // namespace stewart::runtime::test
