#include "stewart/cueing/washout.hpp"

#include <algorithm>
#include <cmath>

#include <unsupported/Eigen/MatrixFunctions>

namespace stewart::cueing {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The controllable canonical form of 1 / (s^n + d_{n-1} s^{n-1} + ... + d0)
// (n = 2 or 3), held for `dt`: exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, 1]].
HeldFilter hold(const Eigen::Vector3d& d, int order, double dt) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 1) = 1.0;
  if (order == 3) {
    m(1, 2) = 1.0;
    m(2, 0) = -d[0];
    m(2, 1) = -d[1];
    m(2, 2) = -d[2];
    m(2, 3) = 1.0;
  } else {
    m(1, 0) = -d[0];
    m(1, 1) = -d[1];
    m(1, 3) = 1.0;
  }
  const Eigen::Matrix4d e = (m * dt).exp();
  HeldFilter f;
  f.ad = e.topLeftCorner<3, 3>();
  f.bd = e.topRightCorner<3, 1>();
  return f;
}

void advance(HeldFilter& f, double u) noexcept { f.x = f.ad * f.x + f.bd * u; }

// Toward `target` no faster than rate_max and no harder than acc_max, and
// slowing in time to stop on it (v^2 <= 2 a |e|).
void rate_limited(double target, double rate_max, double acc_max, double dt, double& angle, double& rate) noexcept {
  const double e = target - angle;
  const double want = std::copysign(std::min({rate_max, std::sqrt(2.0 * acc_max * std::abs(e)), std::abs(e) / dt}), e);
  rate += std::clamp(want - rate, -acc_max * dt, acc_max * dt);
  angle += rate * dt;
}

}  // namespace

Washout::Washout(const WashoutConfig& cfg, double period) : cfg_(cfg), dt_(period) {
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double wn = cfg.translation_omega[i], z = cfg.translation_zeta[i], wb = cfg.translation_break[i];
    // (s^2 + 2 z wn s + wn^2)(s + wb)
    translation_denominator_[k] = Eigen::Vector3d(wn * wn * wb, wn * wn + 2.0 * z * wn * wb, 2.0 * z * wn + wb);
    translation_[k] = hold(translation_denominator_[k], 3, period);
    const double wr = cfg.rotation_omega[i], zr = cfg.rotation_zeta[i];
    rotation_denominator_[k] = Eigen::Vector3d(wr * wr, 2.0 * zr * wr, 0.0);
    rotation_hp_[k] = hold(rotation_denominator_[k], 2, period);
  }
  for (auto& f : tilt_lp_)
    f = hold(Eigen::Vector3d(cfg.tilt_omega * cfg.tilt_omega, 2.0 * cfg.tilt_zeta * cfg.tilt_omega, 0.0), 2, period);
}

void Washout::reset() noexcept {
  for (auto& f : translation_) f.x.setZero();
  for (auto& f : tilt_lp_) f.x.setZero();
  for (auto& f : rotation_hp_) f.x.setZero();
  tilt_.setZero();
  tilt_rate_.setZero();
  rot_angle_.setZero();
  rot_rate_.setZero();
  angle_rate_prev_.setZero();
  out_ = CuePose{};
}

const CuePose& Washout::step(const CueInput& in) noexcept {
  const double g = cfg_.gravity;
  const Vec3 up(0.0, 0.0, g);
  const Vec3 f_scaled = cfg_.force_scale * (in.specific_force - up);  // less gravity, scaled
  const Vec3 angles = out_.offset.tail<3>();
  const Mat3 r = rotation_from_angles(angles);

  // Translational channel: what the platform must do in the world frame to
  // present the scaled specific force at its attitude.
  const Vec3 a = r * (f_scaled + up) - up;
  Vec3 x, v, acc;
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    HeldFilter& f = translation_[k];
    advance(f, a[i]);
    const Eigen::Vector3d& d = translation_denominator_[k];
    x[i] = f.x[1];
    v[i] = f.x[2];
    acc[i] = -d[0] * f.x[0] - d[1] * f.x[1] - d[2] * f.x[2] + a[i];
  }

  // Tilt coordination: the low-frequency specific force through gravity.
  const double rate_max = cfg_.tilt_rate_max * kDeg, acc_max = cfg_.tilt_acceleration_max * kDeg;
  Vec3 lp = Vec3::Zero();
  for (int i = 0; i < 2; ++i) {
    HeldFilter& f = tilt_lp_[static_cast<std::size_t>(i)];
    advance(f, f_scaled[i]);
    lp[i] = cfg_.tilt_omega * cfg_.tilt_omega * f.x[0];
  }
  const double beta_target = -std::asin(std::clamp(lp[0] / g, -0.99, 0.99));
  const double alpha_target = std::asin(std::clamp(lp[1] / g, -0.99, 0.99));
  rate_limited(alpha_target, rate_max, acc_max, dt_, tilt_[0], tilt_rate_[0]);
  rate_limited(beta_target, rate_max, acc_max, dt_, tilt_[1], tilt_rate_[1]);

  // Rotational channel: the high-passed body rates as pose-angle rates at
  // the platform's attitude (omega_world = R omega_body = E angle_rates).
  // The high-passed rate at the start of the step (the new input, the old
  // state) and at its end; the trapezoid between them integrates it (back
  // to 0 for a sustained rate) to second order.
  Vec3 hp_start, hp;
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    HeldFilter& f = rotation_hp_[k];
    const double u = cfg_.rotation_scale * in.angular_rate[i];
    const Eigen::Vector3d& d = rotation_denominator_[k];
    hp_start[i] = u - d[1] * f.x[1] - d[0] * f.x[0];
    advance(f, u);
    hp[i] = u - d[1] * f.x[1] - d[0] * f.x[0];
  }
  const Mat3 to_angle_rates = euler_rate_matrix(angles).inverse() * r;
  rot_rate_ = to_angle_rates * hp;
  rot_angle_ += 0.5 * (to_angle_rates * hp_start + rot_rate_) * dt_;

  const Vec3 angle_rate = tilt_rate_ + rot_rate_;
  out_.offset << x, tilt_ + rot_angle_;
  out_.rate << v, angle_rate;
  out_.acc << acc, (angle_rate - angle_rate_prev_) / dt_;
  angle_rate_prev_ = angle_rate;
  return out_;
}

double scale_into_envelope(const Geometry& g, const Envelope& e, CuePose& pose) noexcept {
  const Vec6 base = (Vec6() << e.neutral.position, e.neutral.angles).finished();
  auto inside = [&](double lambda) {
    const Vec6 p = base + lambda * pose.offset;
    for (int i = 0; i < 6; ++i)
      if (!(p[i] >= e.pose_min[i] && p[i] <= e.pose_max[i])) return false;
    Pose q;
    q.position = p.head<3>();
    q.angles = p.tail<3>();
    const LegVec l = leg_lengths(g, q);
    return l.minCoeff() >= e.leg_min && l.maxCoeff() <= e.leg_max;
  };
  double lambda = 1.0;
  if (!inside(1.0)) {
    if (!inside(0.0)) {
      lambda = 0.0;
    } else {
      double lo = 0.0, hi = 1.0;
      for (int k = 0; k < 40; ++k) {
        const double mid = 0.5 * (lo + hi);
        (inside(mid) ? lo : hi) = mid;
      }
      lambda = lo;
    }
    pose.offset *= lambda;
    pose.rate *= lambda;
    pose.acc *= lambda;
  }
  return lambda;
}

}  // namespace stewart::cueing
