// One control step for all six legs, per law.
#include <benchmark/benchmark.h>

#include <cmath>

#include "stewart/control/factory.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/model/platform.hpp"

namespace {

void BM_Step(benchmark::State& state, const char* name) {
  using namespace stewart::control;
  const auto pd = stewart::reference_platform();
  const stewart::Dynamics dyn(pd.geometry, pd.mass);
  MakeResult made = make_controller(name, &dyn);
  if (!made) {
    state.SkipWithError(made.error.c_str());
    return;
  }
  Controller& ctl = *made.controller;
  LegMeasurement m;
  LegReference ref;
  PlatformContext ctx;
  stewart::Pose pose;
  pose.position = stewart::Vec3(0.1, 0.1, 3.0);
  ref.q = stewart::leg_lengths(pd.geometry, pose);
  ctx.position = pose.position;
  int k = 0;
  for (auto _ : state) {
    // Vary the inputs so nothing is folded away.
    const double d = 1e-4 * static_cast<double>(k++ % 64);
    m.q = ref.q.array() - d;
    m.qd.setConstant(d);
    const ControlOutput out = ctl.step(m, ref, ctx, 1e-3);
    benchmark::DoNotOptimize(out);
  }
}

BENCHMARK_CAPTURE(BM_Step, proposed, "proposed");
BENCHMARK_CAPTURE(BM_Step, proposed_paper, "proposed-paper");
BENCHMARK_CAPTURE(BM_Step, sun, "sun");
BENCHMARK_CAPTURE(BM_Step, pid, "pid");
BENCHMARK_CAPTURE(BM_Step, as, "as");

}  // namespace

BENCHMARK_MAIN();
