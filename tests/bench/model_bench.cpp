// Benchmarks of the model and the plant: IK of six legs, warm-started FK
// along a 1 kHz trajectory, one millisecond of simulated plant (10 RK4 steps
// at 10 kHz, reported with its real-time factor), and the dynamics pieces
// (M and h; one RK4 stage's forward_terms + solve_spd; inverse dynamics).
#include <cmath>

#include <benchmark/benchmark.h>

#include "stewart/model/dynamics.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/sim/plant.hpp"
#include "stewart/sim/sim_actuators.hpp"

namespace {

using namespace stewart;

const PlatformDescription kRef = reference_platform();

Pose path(double t) {
  return Pose{Vec3(0.2 * std::sin(2 * t), 0.1 * std::cos(3 * t), 2.6 + 0.2 * std::sin(t)),
              Vec3(0.1 * std::sin(t), -0.05 * std::sin(2 * t), 0.08 * std::cos(t))};
}

void BM_InverseKinematics6Legs(benchmark::State& state) {
  Pose p = path(0.3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(p);
    LegVec l = leg_lengths(kRef.geometry, p);
    benchmark::DoNotOptimize(l);
  }
}
BENCHMARK(BM_InverseKinematics6Legs);

void BM_ForwardKinematicsWarm1kHz(benchmark::State& state) {
  // Leg lengths along a 1 kHz trajectory; each FK starts from the previous pose.
  constexpr int kN = 4096;
  static std::array<LegVec, kN> lengths;
  for (int k = 0; k < kN; ++k) lengths[static_cast<std::size_t>(k)] = leg_lengths(kRef.geometry, path(k * 1e-3));
  Pose prev = path(0.0);
  std::size_t k = 0;
  for (auto _ : state) {
    const FkResult r = forward_kinematics(kRef.geometry, lengths[k], prev);
    prev = r.pose;
    benchmark::DoNotOptimize(prev);
    if (++k == kN) {
      k = 0;
      prev = path(0.0);
    }
  }
}
BENCHMARK(BM_ForwardKinematicsWarm1kHz);

void BM_MassMatrixAndBias(benchmark::State& state) {
  const Dynamics dyn(kRef.geometry, kRef.mass);
  Vec6 tw;
  tw << 0.1, 0.2, -0.1, 0.05, 0.02, -0.03;
  RigidState s = rigid_state(path(0.4), tw);
  Mat6 M;
  Vec6 h;
  LegGeometry legs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s);
    dyn.mass_matrix_and_bias(s, M, h, legs);
    benchmark::DoNotOptimize(M);
    benchmark::DoNotOptimize(h);
  }
}
BENCHMARK(BM_MassMatrixAndBias);

void BM_ForwardTermsAndSolve(benchmark::State& state) {
  // What one RK4 stage of the plant costs in the dynamics: forward_terms and solve_spd.
  const Dynamics dyn(kRef.geometry, kRef.mass);
  Vec6 tw;
  tw << 0.1, 0.2, -0.1, 0.05, 0.02, -0.03;
  RigidState s = rigid_state(path(0.4), tw);
  const LegVec tau = dyn.static_forces(path(0.4));
  ForwardTerms t;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s);
    dyn.forward_terms(s, t);
    Vec6 rhs = -t.h;
    rhs.noalias() += t.J.transpose() * tau;
    Vec6 acc = solve_spd(t.M, rhs);
    benchmark::DoNotOptimize(acc);
  }
}
BENCHMARK(BM_ForwardTermsAndSolve);

void BM_InverseDynamics(benchmark::State& state) {
  const Dynamics dyn(kRef.geometry, kRef.mass);
  Vec6 tw, twd;
  tw << 0.1, 0.2, -0.1, 0.05, 0.02, -0.03;
  twd << 1, -1, 2, 0.5, 0.1, -0.2;
  RigidState s = rigid_state(path(0.4), tw);
  for (auto _ : state) {
    benchmark::DoNotOptimize(s);
    LegVec tau = dyn.inverse_dynamics(s, twd);
    benchmark::DoNotOptimize(tau);
  }
}
BENCHMARK(BM_InverseDynamics);

void BM_PlantOneMillisecond(benchmark::State& state) {
  // 10 RK4 steps at 10 kHz under a leg-space PD, as in closed loop.
  sim::Plant plant(kRef, sim::PlantConfig{});
  const Pose start = path(0.0);
  plant.reset_at_rest(start);
  const LegVec hold = plant.dynamics().static_forces(start);
  const LegVec l0 = plant.leg_length();
  for (auto _ : state) {
    LegVec cmd = hold + 2e5 * (l0 - plant.leg_length()) - 2e4 * plant.leg_velocity();
    plant.set_force_command(cmd);
    for (int n = 0; n < 10; ++n) plant.step();
  }
  // Simulated seconds per wall second: the real-time factor.
  state.counters["realtime_factor"] =
      benchmark::Counter(1e-3 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantOneMillisecond);

// The sim backend's drives alone, one control cycle: read (sensor model,
// latency line) and write (the drive model applying the command), the plant
// held still so that only the backend is timed. Enabled: the drives follow
// the force command; parked: the holding brakes act in read() too.
void sim_backend_cycle(benchmark::State& state, bool enabled) {
  sim::PlantConfig pc;
  pc.sensor.latency_cycles = 1;
  sim::Plant plant(kRef, pc);
  plant.reset_at_rest(path(0.0));
  sim::SimActuators act(plant, 1e-3);
  if (enabled) (void)act.request_enable();
  hal::Feedback fb;
  hal::Command cmd;
  const LegVec hold = plant.dynamics().static_forces(path(0.0));
  int k = 0;
  for (auto _ : state) {
    act.read(fb);
    for (int i = 0; i < kLegs; ++i) cmd.force[static_cast<std::size_t>(i)] = hold[i] + 10.0 * (k & 7);
    act.write(cmd);
    benchmark::DoNotOptimize(fb);
    ++k;
  }
}
void BM_SimBackendCycleEnabled(benchmark::State& state) { sim_backend_cycle(state, true); }
void BM_SimBackendCycleParked(benchmark::State& state) { sim_backend_cycle(state, false); }
BENCHMARK(BM_SimBackendCycleEnabled);
BENCHMARK(BM_SimBackendCycleParked);

}  // namespace
