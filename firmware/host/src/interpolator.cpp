// Setpoint interpolation (see interpolator.hpp).
#include "stewart/host/interpolator.hpp"

namespace stewart::host {

namespace {
// A late packet moves the clock offset up by 1/kOffsetRise of its lateness:
// slow enough to ignore jitter, fast enough to follow clock drift.
constexpr std::int64_t kOffsetRise = 64;

Vec6 vec(const std::array<double, 6>& a) {
  Vec6 v;
  for (int i = 0; i < 6; ++i) v(i) = a[static_cast<std::size_t>(i)];
  return v;
}
}  // namespace

void Interpolator::push(const Setpoint& s) noexcept {
  if (!s.has_pose) return;
  const std::int64_t off = s.arrival_ns - s.host_time_ns;
  if (s.new_stream || n_ == 0) {
    n_ = 0;
    first_ = 0;
    have_prev_ = false;
    offset_ns_ = off;
    if (opt_.auto_latency) {
      low_ = s.has_velocity;
      delay_ns_ = low_ ? 0 : opt_.delay_ns;
    }
  } else if (s.host_time_ns <= newest().host_time_ns) {
    return;  // out of order (the filter already refuses these)
  } else if (off < offset_ns_) {
    offset_ns_ = off;
  } else {
    offset_ns_ += (off - offset_ns_) / kOffsetRise;
  }
  if (n_ == kCapacity) {
    first_ = (first_ + 1) % kCapacity;
    --n_;
  }
  buf_[(first_ + n_) % kCapacity] = s;
  ++n_;
}

bool Interpolator::sample(std::int64_t now_ns, trajectory::PoseSample& out) noexcept {
  if (!streaming(now_ns)) return false;
  const std::int64_t play = now_ns - offset_ns_ - delay_ns_;
  // Setpoints entirely behind the playback time are no longer needed.
  while (n_ >= 2 && at(1).host_time_ns <= play) {
    prev_ = at(0);
    have_prev_ = true;
    first_ = (first_ + 1) % kCapacity;
    --n_;
  }
  const Setpoint& a = at(0);
  out.acc.setZero();
  if (play < a.host_time_ns) {
    // Before the first setpoint (start of a stream): hold it.
    out.pose = Pose::from_vec(vec(a.pose));
    out.rate.setZero();
    return true;
  }
  if (n_ >= 2) {
    const Setpoint& b = at(1);
    const double h = static_cast<double>(b.host_time_ns - a.host_time_ns) * 1e-9;
    const double s = static_cast<double>(play - a.host_time_ns) * 1e-9 / h;
    const Vec6 p0 = vec(a.pose), p1 = vec(b.pose);
    if (a.has_velocity && b.has_velocity) {
      const Vec6 m0 = vec(a.velocity) * h, m1 = vec(b.velocity) * h;
      const double s2 = s * s, s3 = s2 * s;
      const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
      const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
      const double a00 = 12 * s - 6, a10 = 6 * s - 4, a01 = -12 * s + 6, a11 = 6 * s - 2;
      out.pose = Pose::from_vec(h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1);
      out.rate = (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / h;
      out.acc = (a00 * p0 + a10 * m0 + a01 * p1 + a11 * m1) / (h * h);
    } else {
      out.pose = Pose::from_vec(p0 + s * (p1 - p0));
      out.rate = (p1 - p0) / h;
    }
    return true;
  }
  // Past the newest setpoint: extrapolate, limited, then hold.
  const Setpoint& z = a;
  Vec6 v = Vec6::Zero();
  if (z.has_velocity) {
    v = vec(z.velocity);
  } else if (have_prev_ && z.host_time_ns > prev_.host_time_ns) {
    v = (vec(z.pose) - vec(prev_.pose)) / (static_cast<double>(z.host_time_ns - prev_.host_time_ns) * 1e-9);
  }
  double e = static_cast<double>(play - z.host_time_ns) * 1e-9;
  const double e_max = static_cast<double>(opt_.max_extrapolation_ns) * 1e-9;
  ++extrapolated_;
  Vec6 base = vec(z.pose);
  if (low_ && have_prev_ && z.host_time_ns > prev_.host_time_ns) {
    // At full velocity for 1.5 host periods, then the decay below.
    const double hold = 1.5 * static_cast<double>(z.host_time_ns - prev_.host_time_ns) * 1e-9;
    if (e <= hold) {
      out.pose = Pose::from_vec(base + v * e);
      out.rate = v;
      return true;
    }
    base += v * hold;
    e -= hold;
  }
  // The velocity decays linearly to zero over e_max: the reference keeps
  // its direction but comes to rest smoothly, e_max/2 past the newest pose
  // at most (a late packet at a corner of the host's path overshoots half as far).
  if (e_max > 0.0 && e < e_max) {
    out.pose = Pose::from_vec(base + v * (e - e * e / (2.0 * e_max)));
    out.rate = v * (1.0 - e / e_max);
    out.acc = -v / e_max;
  } else {
    ++held_;
    out.pose = Pose::from_vec(base + v * (0.5 * e_max));
    out.rate.setZero();
  }
  return true;
}

}  // namespace stewart::host
