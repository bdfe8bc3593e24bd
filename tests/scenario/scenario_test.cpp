// Closed loop on the full plant, the paper's scenario (Section 4): every law
// is stable with its gains, on the ideal and the realistic plant, and the
// paper-faithful errors are in the paper's range.
#include <gtest/gtest.h>

#include "stewart/scenario/scenario.hpp"
#include "stewart/trajectory/paper.hpp"

namespace stewart::scenario {
namespace {

const PlatformDescription kRef = reference_platform();

RunResult run_paper(const std::string& controller, PlantVariant plant, double duration = 10.0) {
  const trajectory::PaperTrajectory traj;
  RunSpec spec;
  spec.controller = controller;
  spec.gains = control::default_gains(controller);
  spec.plant = plant_config(plant, kRef);
  spec.duration = duration;
  spec.record = true;
  return run(kRef, traj, spec);
}

// Stable: no divergence, no fault, no end stop, and the error at the end (5 s
// after the last corner) has settled well below the corner transients.
void expect_stable(const RunResult& r, double settled_below) {
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_FALSE(r.diverged);
  EXPECT_EQ(r.fault_cycles, 0u);
  EXPECT_EQ(r.end_stop_hits, 0u);
  ASSERT_FALSE(r.rows.empty());
  MaxErrors tail;
  for (const Row& row : r.rows) accumulate(tail, row, 9.0);
  EXPECT_LT(tail.dq_max(), settled_below);
  EXPECT_LT(r.max_after_1s.dq_max(), 0.02);  // never more than 2 cm off after the start
}

class PaperScenario : public ::testing::TestWithParam<PlantVariant> {};

TEST_P(PaperScenario, PidWithTheDemoGainsIsStable) {
  const RunResult r = run_paper("pid", GetParam());
  expect_stable(r, 0.5e-3);
}

TEST_P(PaperScenario, ProposedWithTableOneGainsIsStable) {
  // The paper's gains hold the gravity load with a steady error of a few mm
  // (K̂r s), so "settled" here means steady, not zero.
  const RunResult r = run_paper("proposed-paper", GetParam());
  expect_stable(r, 8e-3);
  // Steady: the last second moves by less than 0.5 mm.
  double lo = 1.0, hi = -1.0;
  for (const Row& row : r.rows)
    if (row.t >= 9.0) {
      lo = std::min(lo, row.dq[0]);
      hi = std::max(hi, row.dq[0]);
    }
  EXPECT_LT(hi - lo, 0.5e-3);
}

TEST_P(PaperScenario, AsBaselineIsStableAndLearnsTheMasses) {
  const RunResult r = run_paper("as", GetParam());
  expect_stable(r, 0.5e-3);
  const Vec3 truth(1216.9, 51.81, 92.11);
  const Vec3 start(1000.0, 40.0, 80.0);
  // On the ideal plant its estimate of the platform mass moves from 1000 kg
  // toward 1216.9 kg. On the realistic one (delayed, lagged) the estimates
  // wander: the prediction error sees the force lag and the delay as model
  // error; stewart-paper's fig9 shows it, and we do not assert it.
  if (GetParam() != PlantVariant::kIdeal) return;
  const double final_platform = r.rows.back().view.theta_hat[0];
  EXPECT_LT(std::abs(final_platform - truth[0]), std::abs(start[0] - truth[0]));
}

TEST_P(PaperScenario, SunFixedGainLawIsStable) {
  const RunResult r = run_paper("sun", GetParam());
  expect_stable(r, 1e-2);
}

TEST_P(PaperScenario, FirmwareDefaultIsStableAndBeatsThePaperGains) {
  const RunResult def = run_paper("proposed", GetParam());
  const RunResult paper = run_paper("proposed-paper", GetParam());
  expect_stable(def, 0.5e-3);
  EXPECT_LT(def.max_after_1s.dq_max(), paper.max_after_1s.dq_max());
  EXPECT_LT(def.max_after_1s.eps_max(), paper.max_after_1s.eps_max());
}

INSTANTIATE_TEST_SUITE_P(Plants, PaperScenario, ::testing::Values(PlantVariant::kIdeal, PlantVariant::kRealistic),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST(PaperScenario, ProposedWithTableOneGainsIsInThePapersRange) {
  // Table 2 prints 4.3 - 6.1 mm for |dq| and 1.9 - 4.9 mm for |eps|. Our
  // plant is not SimMechanics, so we ask for the same order of magnitude
  // (within a factor of 2), not the same digits.
  const RunResult r = run_paper("proposed-paper", PlantVariant::kIdeal);
  EXPECT_GT(r.max_after_1s.dq_max(), 0.5 * 0.0061);
  EXPECT_LT(r.max_after_1s.dq_max(), 2.0 * 0.0061);
  EXPECT_GT(r.max_after_1s.eps_max(), 0.5 * 0.0049);
  EXPECT_LT(r.max_after_1s.eps_max(), 2.0 * 0.0049);
}

TEST(PaperScenario, ErrorsAreMeasuredAgainstTheTruthNotTheSensors) {
  // With 1 cm of sensor noise the law tracks noise; the measured errors must
  // show it (if they were computed from the sensors they would not be larger).
  const trajectory::PaperTrajectory traj;
  RunSpec spec;
  spec.controller = "pid";
  spec.gains = control::default_gains("pid");
  spec.plant = plant_config(PlantVariant::kIdeal, kRef);
  spec.duration = 3.0;
  const RunResult clean = run(kRef, traj, spec);
  spec.plant.sensor.position_noise = 2e-3;
  const RunResult noisy = run(kRef, traj, spec);
  EXPECT_GT(noisy.max_after_1s.dq_max(), clean.max_after_1s.dq_max());
}

TEST(PaperScenario, UnknownControllerIsAnErrorNotARun) {
  const trajectory::PaperTrajectory traj;
  RunSpec spec;
  spec.controller = "no-such-law";
  const RunResult r = run(kRef, traj, spec);
  EXPECT_FALSE(r.error.empty());
  EXPECT_TRUE(r.rows.empty());
}

}  // namespace
}  // namespace stewart::scenario
