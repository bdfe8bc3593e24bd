// Closed-loop scenario runner (see scenario.hpp).
#include "stewart/scenario/scenario.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <Eigen/LU>

#include "stewart/model/dynamics.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/control/step.hpp"
#include "stewart/sim/sim_actuators.hpp"

namespace stewart::scenario {

const char* to_string(PlantVariant v) noexcept {
  return v == PlantVariant::kIdeal ? "ideal" : "realistic";
}

sim::PlantConfig plant_config(PlantVariant v, const PlatformDescription& platform) {
  sim::PlantConfig c;
  if (v == PlantVariant::kIdeal) {
    c.drive.force_lag = 0.0;
    c.drive.force_limit = 1e12;
    c.sensor.position_quantum = 0.0;
    c.sensor.latency_cycles = 0;
  } else {
    c.drive.force_lag = 0.5e-3;
    c.drive.force_limit = platform.actuator.force_limit();
    c.sensor.position_quantum = 1.0 / platform.actuator.counts_per_metre;
    c.sensor.latency_cycles = 1;
  }
  return c;
}

void GainExtremes::add(const control::ControllerView& v) noexcept {
  kr_min = kr_min.cwiseMin(v.kr_hat);
  kr_max = kr_max.cwiseMax(v.kr_hat);
  dm_max = dm_max.cwiseMax(v.dm_hat);
  dc_max = dc_max.cwiseMax(v.dc_hat);
  dg_max = dg_max.cwiseMax(v.dg_hat);
  bias_min = bias_min.cwiseMin(v.bias_hat);
  bias_max = bias_max.cwiseMax(v.bias_hat);
}

void accumulate(MaxErrors& m, const Row& r, double from) noexcept {
  if (r.t < from - 1e-12) return;
  m.pose = m.pose.cwiseMax((r.pose - r.pose_ref).cwiseAbs());
  m.dq = m.dq.cwiseMax(r.dq.cwiseAbs());
  m.eps = m.eps.cwiseMax(r.eps.cwiseAbs());
}

RunResult run(const PlatformDescription& platform, const trajectory::Trajectory& traj, const RunSpec& spec) {
  RunResult res;
  const Dynamics model(platform.geometry, platform.mass);
  control::MakeResult made = control::make_controller(spec.controller, spec.gains, &model);
  if (!made) {
    res.error = made.error;
    return res;
  }
  control::Controller& ctl = *made.controller;
  control::ControlStep step(ctl, platform.geometry, nullptr, spec.model_feedforward ? &model : nullptr);

  sim::Plant plant(platform, spec.plant);
  const trajectory::PoseSample s0 = traj.sample(0.0);
  const Pose start = spec.start_at_reference ? s0.pose : platform.neutral;
  plant.reset_at_rest(start);
  sim::SimActuators drives(plant, 1.0 / spec.control_rate);  // the loop's period: latency and the velocity observer count in it
  sim::SimClock clock(plant);
  if (const hal::RequestResult r = drives.request_enable(); !r.ok()) {
    res.error = "simulated drives: " + hal::describe(r);
    return res;
  }
  ctl.reset();
  step.preload(plant.actuator_force(), start);

  const double dt = 1.0 / spec.control_rate;
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / spec.control_rate));
  const auto cycles = static_cast<std::int64_t>(std::llround(spec.duration * spec.control_rate));
  if (spec.record) res.rows.reserve(static_cast<std::size_t>(cycles + 1));

  hal::Feedback fb;
  hal::Command cmd;
  Pose fk_guess = start;
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::int64_t k = 0; k <= cycles; ++k) {
    const double t = static_cast<double>(k) * dt;
    drives.read(fb);
    control::LegMeasurement meas;
    for (int i = 0; i < kLegs; ++i) {
      meas.q[i] = fb.leg[static_cast<std::size_t>(i)].position;
      meas.qd[i] = fb.leg[static_cast<std::size_t>(i)].velocity;
    }
    const trajectory::PoseSample ref = traj.sample(t);
    const LegMotion want = trajectory::desired_leg_motion(platform.geometry, ref);
    const control::LegReference lref{want.q, want.qd, want.qdd};

    // The runtime's control step (control/step.hpp), without the friction
    // the paper's law has not: the model-based baseline's platform state from
    // FK of the measured lengths (warm-started) and the measured leg rates.
    if (ctl.requires_platform_context()) {
      const FkResult fk = forward_kinematics(platform.geometry, meas.q, fk_guess);
      if (fk.ok()) fk_guess = fk.pose;
    }
    const control::ControlOutput out = step.run(meas, lref, fk_guess, {ref.pose, ref.rate, ref.acc}, {}, dt);
    if (control::is_fault(out.status)) ++res.fault_cycles;
    if (out.status == control::ControlStatus::kSaturated) ++res.saturated_cycles;
    if (static_cast<int>(out.status) > static_cast<int>(res.worst_status)) res.worst_status = out.status;
    for (int i = 0; i < kLegs; ++i) cmd.force[static_cast<std::size_t>(i)] = out.force[i];
    drives.write(cmd);
    drives.end_cycle();

    Row row;
    row.t = t;
    row.pose = plant.pose().as_vec();
    row.pose_ref = ref.pose.as_vec();
    row.q = plant.leg_length();
    row.q_ref = want.q;
    row.qdot = plant.leg_velocity();
    row.dq = want.q - row.q;
    for (int i = 0; i < kLegs; ++i) row.eps[i] = row.dq[i] - row.dq[(i + 1) % kLegs];
    row.tau = out.force;
    row.view = ctl.view();
    accumulate(res.max_after_1s, row);
    res.max_force = std::max(res.max_force, out.force.cwiseAbs().maxCoeff());
    res.gains.add(row.view);
    if (spec.record) res.rows.push_back(row);

    if (!row.q.allFinite() || row.q.minCoeff() < platform.limits.hard_min - 0.05 ||
        row.q.maxCoeff() > platform.limits.hard_max + 0.05) {
      res.diverged = true;
      break;
    }
    clock.sleep_until((k + 1) * period_ns);
  }
  res.end_stop_hits = plant.total_end_stop_hits();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

std::string write_log(const std::string& path, const RunResult& r) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return path + ": cannot open for writing";
  std::fputs("t,X,Y,Z,alpha,beta,gamma,Xd,Yd,Zd,alphad,betad,gammad", f);
  const char* groups[] = {"q", "qd", "qdot", "dq", "eps", "tau", "Kr", "DM", "DC", "DG", "KG"};
  for (const char* g : groups)
    for (int i = 1; i <= kLegs; ++i) std::fprintf(f, ",%s%d", g, i);
  std::fputs(",theta_platform,theta_upper,theta_lower\n", f);
  for (const Row& row : r.rows) {
    std::fprintf(f, "%.4f", row.t);
    for (int k = 0; k < 6; ++k) std::fprintf(f, ",%.9g", row.pose[k]);
    for (int k = 0; k < 6; ++k) std::fprintf(f, ",%.9g", row.pose_ref[k]);
    const LegVec* legs[] = {&row.q,           &row.q_ref,       &row.qdot,        &row.dq,
                            &row.eps,         &row.tau,         &row.view.kr_hat, &row.view.dm_hat,
                            &row.view.dc_hat, &row.view.dg_hat, &row.view.bias_hat};
    for (const LegVec* v : legs)
      for (int i = 0; i < kLegs; ++i) std::fprintf(f, ",%.9g", (*v)[i]);
    for (int k = 0; k < 3; ++k) std::fprintf(f, ",%.9g", row.view.theta_hat[k]);
    std::fputc('\n', f);
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) return path + ": write failed";
  return {};
}

}  // namespace stewart::scenario
