// Synchronised moves and stops, and the reference limiter (see motion.hpp).
#include <algorithm>
#include <cmath>

#include "stewart/runtime/motion.hpp"

namespace stewart::runtime {

namespace {
// Quintic s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5: peak s' = 1.875, peak s'' = 5.7735.
constexpr double kPeakVel = 1.875;
constexpr double kPeakAcc = 5.773502691896258;
}  // namespace

MovePath::MovePath(const Pose& from, const Pose& to, double v_max, double a_max) noexcept
    : from_(from.as_vec()), delta_(to.as_vec() - from.as_vec()) {
  const double d = delta_.cwiseAbs().maxCoeff();
  if (d > 0.0 && v_max > 0.0 && a_max > 0.0) duration_ = std::max(kPeakVel * d / v_max, std::sqrt(kPeakAcc * d / a_max));
}

PoseSample MovePath::sample(double t) const noexcept {
  PoseSample s;
  if (duration_ <= 0.0 || t >= duration_) {
    s.pose = Pose::from_vec(from_ + delta_);
    return s;
  }
  const double tau = std::max(0.0, t) / duration_;
  const double t2 = tau * tau, t3 = t2 * tau;
  const double pos = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
  const double vel = 30.0 * t2 * (1.0 - 2.0 * tau + t2) / duration_;
  const double acc = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2) / (duration_ * duration_);
  s.pose = Pose::from_vec(from_ + pos * delta_);
  s.rate = vel * delta_;
  s.acc = acc * delta_;
  return s;
}

StopPath::StopPath(const PoseSample& start, double decel) noexcept : p0_(start.pose.as_vec()), v0_(start.rate) {
  const double vmax = v0_.cwiseAbs().maxCoeff();
  duration_ = (decel > 0.0 && vmax > 0.0) ? vmax / decel : 0.0;
}

PoseSample StopPath::sample(double t) const noexcept {
  // v(t) = v0 (1 - t/T): one straight path in pose space, all axes at rest at T.
  PoseSample s;
  const double T = duration_;
  const double tt = std::clamp(t, 0.0, T);
  if (T <= 0.0) {
    s.pose = Pose::from_vec(p0_);
    return s;
  }
  s.pose = Pose::from_vec(p0_ + v0_ * (tt - 0.5 * tt * tt / T));
  if (t < T) {
    s.rate = v0_ * (1.0 - tt / T);
    s.acc = -v0_ / T;
  }
  return s;
}

ReferenceLimiter::ReferenceLimiter(const PlatformDescription& platform, const LimitsConfig& limits, double dt) noexcept
    : geometry_(platform.geometry), legs_(platform.limits), lim_(limits), dt_(dt) {
  reset(platform.neutral);
}

void ReferenceLimiter::reset(const Pose& pose) noexcept {
  x_ = pose.as_vec();
  v_.setZero();
  a_.setZero();
  out_ = PoseSample{pose, Vec6::Zero(), Vec6::Zero()};
}

bool ReferenceLimiter::admissible(const Pose& pose) const noexcept {
  const Vec6 x = pose.as_vec();
  if ((x.array() < lim_.pose_min.array()).any() || (x.array() > lim_.pose_max.array()).any()) return false;
  const LegVec l = leg_lengths(geometry_, pose);
  return l.allFinite() && l.minCoeff() >= legs_.soft_min && l.maxCoeff() <= legs_.soft_max;
}

PoseSample ReferenceLimiter::step(const PoseSample& raw, int periods) noexcept {
  const int n = periods < 1 ? 1 : periods > kMaxCatchUp ? kMaxCatchUp : periods;
  for (int j = n - 1; j >= 1; --j) {
    const double back = j * dt_;
    PoseSample s;
    s.pose = Pose::from_vec(raw.pose.as_vec() - raw.rate * back + 0.5 * raw.acc * back * back);
    s.rate = raw.rate - raw.acc * back;
    s.acc = raw.acc;
    step(s);
  }
  return step(raw);
}

PoseSample ReferenceLimiter::step(const PoseSample& raw_in) noexcept {
  Vec6 r = raw_in.pose.as_vec(), rd = raw_in.rate, rdd = raw_in.acc;
  if (!r.allFinite() || !rd.allFinite() || !rdd.allFinite()) {
    r = x_;  // a non-finite reference holds where we are
    rd.setZero();
    rdd.setZero();
  }
  // 1. Pose box.
  bool clamped = false;
  for (int k = 0; k < 6; ++k) {
    if (r[k] < lim_.pose_min[k] || r[k] > lim_.pose_max[k]) {
      r[k] = std::clamp(r[k], lim_.pose_min[k], lim_.pose_max[k]);
      rd[k] = rdd[k] = 0.0;
      clamped = true;
    }
  }
  if (clamped) ++events_.pose_clamped;

  // 2. Tracking filter with velocity, acceleration and jerk limits. When the
  // raw reference respects the limits and the filter is on it, the
  // commanded acceleration is the raw one and the filter follows exactly.
  bool limited = false;
  Vec6 x = x_, v = v_, a = a_;
  for (int k = 0; k < 6; ++k) {
    // Errors against the state predicted at this sample's time, so that a
    // reference the filter is already on is followed without lag.
    const double xp = x[k] + v[k] * dt_ + 0.5 * a[k] * dt_ * dt_;
    const double vp = v[k] + a[k] * dt_;
    double a_des = rdd[k] + 2.0 * omega_ * (rd[k] - vp) + omega_ * omega_ * (r[k] - xp);
    const double vmax = lim_.velocity[k], amax = lim_.acceleration[k], jmax = lim_.jerk[k];
    if (std::abs(a_des) > amax) {
      a_des = std::clamp(a_des, -amax, amax);
      limited = true;
    }
    double j = (a_des - a[k]) / dt_;
    if (std::abs(j) > jmax) {
      j = std::clamp(j, -jmax, jmax);
      limited = true;
    }
    double a_new = a[k] + j * dt_;
    double v_new = v[k] + 0.5 * (a[k] + a_new) * dt_;
    double x_new = x[k] + v[k] * dt_ + 0.5 * a[k] * dt_ * dt_ + j * dt_ * dt_ * dt_ / 6.0;
    if (std::abs(v_new) > vmax) {
      // The velocity limit wins over the jerk limit.
      v_new = std::clamp(v_new, -vmax, vmax);
      a_new = 0.0;
      x_new = x[k] + 0.5 * (v[k] + v_new) * dt_;
      limited = true;
    }
    x[k] = x_new;
    v[k] = v_new;
    a[k] = a_new;
  }
  if (limited) ++events_.rate_limited;

  // 3. Leg-length soft limits: a candidate outside them is projected back
  // along the segment from the last admissible reference (bisection), and
  // the motion stops there.
  const Pose cand = Pose::from_vec(x);
  if (!admissible(cand)) {
    ++events_.legs_projected;
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (admissible(Pose::from_vec(x_ + mid * (x - x_))))
        lo = mid;
      else
        hi = mid;
    }
    x = x_ + lo * (x - x_);
    v.setZero();
    a.setZero();
  }
  x_ = x;
  v_ = v;
  a_ = a;
  out_.pose = Pose::from_vec(x_);
  out_.rate = v_;
  out_.acc = a_;
  return out_;
}

}  // namespace stewart::runtime
