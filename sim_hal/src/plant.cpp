// RK4 integration of the coupled platform dynamics (see plant.hpp).
#include "stewart/sim/plant.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::sim {

namespace {

Mat3 rotation_of(const Eigen::Vector4d& q) noexcept {
  return Quat(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

Eigen::Vector4d quat_of(const Mat3& R) noexcept {
  const Quat q(R);
  return {q.w(), q.x(), q.y(), q.z()};
}

// q_dot = 1/2 (0, omega) * q, omega in the world frame.
Eigen::Vector4d quat_rate(const Eigen::Vector4d& q, const Vec3& w) noexcept {
  return 0.5 * Eigen::Vector4d(-w.x() * q[1] - w.y() * q[2] - w.z() * q[3],
                               w.x() * q[0] + w.y() * q[3] - w.z() * q[2],
                               -w.x() * q[3] + w.y() * q[0] + w.z() * q[1],
                               w.x() * q[2] - w.y() * q[1] + w.z() * q[0]);
}

}  // namespace

namespace {
MassProps with_payload(MassProps m, const PayloadConfig& p) noexcept {
  m.platform.mass *= p.mass_scale;
  m.platform.inertia *= p.mass_scale;
  m.platform.com += p.com;
  return m;
}
}  // namespace

Plant::Plant(const PlatformDescription& platform, const PlantConfig& config) noexcept
    : dyn_(platform.geometry, with_payload(platform.mass, config.payload)),
      cfg_(config),
      limits_(platform.limits),
      dt_(1.0 / config.rate_hz),
      force_limit_(config.drive.force_limit > 0.0 ? config.drive.force_limit : platform.actuator.force_limit()) {
  reset_at_rest(platform.neutral);
}

void Plant::reset(const Pose& pose, const Vec6& twist, const LegVec& force) noexcept {
  x_.p = pose.position;
  x_.q = quat_of(rotation_from_angles(pose.angles));
  x_.twist = twist;
  x_.force = force.cwiseMax(-force_limit_).cwiseMin(force_limit_);
  command_ = x_.force;
  steps_ = 0;
  hits_ = {};
  update_outputs();
  for (int i = 0; i < kLegs; ++i)
    contact_[static_cast<std::size_t>(i)] = length_[i] < limits_.hard_min || length_[i] > limits_.hard_max;
}

void Plant::reset_at_rest(const Pose& pose) noexcept {
  reset(pose, Vec6::Zero(), dyn_.static_forces(pose));
}

void Plant::set_force_command(const LegVec& force) noexcept {
  for (int i = 0; i < kLegs; ++i) {
    const double f = force[i];
    command_[i] = std::isfinite(f) ? std::clamp(f, -force_limit_, force_limit_) : 0.0;
  }
}

LegVec Plant::passive_force(const LegVec& l, const LegVec& ld) const noexcept {
  LegVec f;
  const auto& es = cfg_.end_stop;
  const auto& fr = cfg_.friction;
  for (int i = 0; i < kLegs; ++i) {
    double fi = -fr.viscous[i] * ld[i];
    if (fr.coulomb[i] != 0.0) fi -= fr.coulomb[i] * std::tanh(ld[i] / fr.coulomb_smoothing);
    if (l[i] < limits_.hard_min) fi += es.stiffness * (limits_.hard_min - l[i]) - es.damping * ld[i];
    if (l[i] > limits_.hard_max) fi -= es.stiffness * (l[i] - limits_.hard_max) + es.damping * ld[i];
    f[i] = fi;
  }
  return f;
}

Plant::Deriv Plant::derivative(const State& s) const noexcept {
  ForwardTerms t;
  dyn_.forward_terms(RigidState{s.p, rotation_of(s.q), s.twist}, t);
  return derivative(s, t);
}

[[gnu::flatten]] Plant::Deriv Plant::derivative(const State& s, const ForwardTerms& t) const noexcept {
  const LegVec tau = s.force + passive_force(t.length, t.rate);
  Vec6 rhs = -t.h;
  rhs.noalias() += t.J.transpose() * tau;
  Deriv d;
  d.p = s.twist.head<3>();
  d.q = quat_rate(s.q, s.twist.tail<3>());
  d.twist = solve_spd(t.M, rhs);
  if (cfg_.drive.force_lag > 0.0)
    d.force = (command_ - s.force) / cfg_.drive.force_lag;
  else
    d.force.setZero();
  return d;
}

void Plant::step() noexcept {
  if (cfg_.drive.force_lag <= 0.0) x_.force = command_;
  auto add = [](const State& s, const Deriv& d, double h) {
    return State{s.p + h * d.p, s.q + h * d.q, s.twist + h * d.twist, s.force + h * d.force};
  };
  const double h = dt_;
  const Deriv k1 = derivative(x_, terms_);  // terms_ is at x_ (update_outputs)
  const Deriv k2 = derivative(add(x_, k1, 0.5 * h));
  const Deriv k3 = derivative(add(x_, k2, 0.5 * h));
  const Deriv k4 = derivative(add(x_, k3, h));
  x_.p += h / 6.0 * (k1.p + 2.0 * k2.p + 2.0 * k3.p + k4.p);
  x_.q += h / 6.0 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
  x_.q.normalize();
  x_.twist += h / 6.0 * (k1.twist + 2.0 * k2.twist + 2.0 * k3.twist + k4.twist);
  x_.force += h / 6.0 * (k1.force + 2.0 * k2.force + 2.0 * k3.force + k4.force);
  ++steps_;
  update_outputs();
}

void Plant::advance_to_step(std::int64_t n) noexcept {
  while (steps_ < n) step();
}

void Plant::advance(double seconds) noexcept {
  advance_to_step(steps_ + static_cast<std::int64_t>(std::llround(seconds / dt_)));
}

void Plant::update_outputs() noexcept {
  dyn_.forward_terms(RigidState{x_.p, rotation_of(x_.q), x_.twist}, terms_);
  length_ = terms_.length;
  velocity_ = terms_.rate;
  force_ = x_.force;
  for (int i = 0; i < kLegs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const bool c = length_[i] < limits_.hard_min || length_[i] > limits_.hard_max;
    if (c && !contact_[k]) ++hits_[k];
    contact_[k] = c;
  }
}

Pose Plant::pose() const noexcept {
  const Mat3 R = rotation_of(x_.q);
  return Pose{x_.p, angles_from_rotation(R)};
}

RigidState Plant::rigid_state() const noexcept { return RigidState{x_.p, rotation_of(x_.q), x_.twist}; }

double Plant::kinetic_energy() const noexcept { return dyn_.kinetic_energy(rigid_state()); }

double Plant::potential_energy() const noexcept {
  double V = dyn_.potential_energy(rigid_state());
  const double k = cfg_.end_stop.stiffness;
  for (int i = 0; i < kLegs; ++i) {
    if (length_[i] < limits_.hard_min) V += 0.5 * k * (limits_.hard_min - length_[i]) * (limits_.hard_min - length_[i]);
    if (length_[i] > limits_.hard_max) V += 0.5 * k * (length_[i] - limits_.hard_max) * (length_[i] - limits_.hard_max);
  }
  return V;
}

std::uint32_t Plant::total_end_stop_hits() const noexcept {
  std::uint32_t n = 0;
  for (auto h : hits_) n += h;
  return n;
}

}  // namespace stewart::sim
