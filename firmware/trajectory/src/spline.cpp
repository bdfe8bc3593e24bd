// Cubic spline through sampled poses, in the second-derivative ("moments")
// form: on [t_i, t_i+1] with h = t_i+1 - t_i, a = (t_i+1 - t) / h, b = 1 - a,
//   y = a y_i + b y_i+1 + ((a^3 - a) M_i + (b^3 - b) M_i+1) h^2 / 6.
// The moments M solve a tridiagonal, diagonally dominant system (Thomas
// algorithm, no pivoting needed). Not-a-knot's end rows have three entries;
// they are folded into the neighbouring interior rows so the system stays
// tridiagonal and dominant.
#include "stewart/trajectory/spline.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::trajectory {

const char* to_string(SplineEnd e) noexcept {
  switch (e) {
    case SplineEnd::kNotAKnot: return "not-a-knot";
    case SplineEnd::kNatural: return "natural";
    case SplineEnd::kClampedRest: return "clamped-rest";
  }
  return "?";
}

namespace {

// Solves a_i x_i-1 + b_i x_i + c_i x_i+1 = d_i, i = 0..n-1 (a_0, c_n-1 unused),
// for all six coordinates at once. Overwrites c and d.
void thomas(const std::vector<double>& a, const std::vector<double>& b, std::vector<double>& c,
            std::vector<Vec6>& d) {
  const std::size_t n = b.size();
  std::vector<double> bp(b);
  for (std::size_t i = 1; i < n; ++i) {
    const double m = a[i] / bp[i - 1];
    bp[i] -= m * c[i - 1];
    d[i] -= m * d[i - 1];
  }
  d[n - 1] /= bp[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) {
    d[i] = (d[i] - c[i] * d[i + 1]) / bp[i];
  }
}

}  // namespace

std::optional<SplineTrajectory> SplineTrajectory::build(std::span<const double> times,
                                                        std::span<const Vec6> poses,
                                                        SplineEnd end) {
  const std::size_t n = times.size();
  if (n < 2 || poses.size() != n) return std::nullopt;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(times[i]) || !poses[i].allFinite()) return std::nullopt;
    if (i > 0 && !(times[i] > times[i - 1])) return std::nullopt;
  }

  SplineTrajectory s;
  s.end_ = end;
  s.times_.assign(times.begin(), times.end());
  s.values_.assign(poses.begin(), poses.end());
  s.moments_.assign(n, Vec6::Zero());

  const auto& t = s.times_;
  const auto& y = s.values_;
  auto& M = s.moments_;
  std::vector<double> h(n - 1);
  std::vector<Vec6> slope(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = t[i + 1] - t[i];
    slope[i] = (y[i + 1] - y[i]) / h[i];
  }

  if (end == SplineEnd::kNotAKnot && n <= 3) {
    // 2 samples: the line (M = 0). 3 samples: the parabola through them.
    if (n == 3) {
      const Vec6 m = 2.0 * (slope[1] - slope[0]) / (h[0] + h[1]);
      M[0] = M[1] = M[2] = m;
    }
    return s;
  }
  if (end == SplineEnd::kNatural && n == 2) return s;

  if (end == SplineEnd::kClampedRest) {
    // All n moments unknown; end rows from s'(t_0) = s'(t_n-1) = 0.
    std::vector<double> a(n, 0.0), b(n, 0.0), c(n, 0.0);
    std::vector<Vec6> d(n, Vec6::Zero());
    b[0] = 2.0 * h[0];
    c[0] = h[0];
    d[0] = 6.0 * slope[0];
    for (std::size_t i = 1; i + 1 < n; ++i) {
      a[i] = h[i - 1];
      b[i] = 2.0 * (h[i - 1] + h[i]);
      c[i] = h[i];
      d[i] = 6.0 * (slope[i] - slope[i - 1]);
    }
    a[n - 1] = h[n - 2];
    b[n - 1] = 2.0 * h[n - 2];
    d[n - 1] = -6.0 * slope[n - 2];
    thomas(a, b, c, d);
    M = std::move(d);
    return s;
  }

  // Natural and not-a-knot: unknowns M_1 .. M_n-2 (m = n - 2 of them).
  const std::size_t m = n - 2;
  std::vector<double> a(m, 0.0), b(m, 0.0), c(m, 0.0);
  std::vector<Vec6> d(m, Vec6::Zero());
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t i = k + 1;
    a[k] = h[i - 1];
    b[k] = 2.0 * (h[i - 1] + h[i]);
    c[k] = h[i];
    d[k] = 6.0 * (slope[i] - slope[i - 1]);
  }
  if (end == SplineEnd::kNotAKnot) {
    // Continuous third derivative at t_1: M_0 = ((h0 + h1) M_1 - h0 M_2) / h1,
    // substituted into the first interior row (and mirrored at the far end).
    const double h0 = h[0], h1 = h[1];
    b[0] = (h0 + h1) * (h0 + 2.0 * h1) / h1;
    c[0] = (h1 * h1 - h0 * h0) / h1;
    // n >= 4 here, so the two folded rows are distinct (m >= 2).
    const double hl = h[n - 2], hk = h[n - 3];  // last and second-to-last intervals
    a[m - 1] = (hk * hk - hl * hl) / hk;
    b[m - 1] = (hl + hk) * (hl + 2.0 * hk) / hk;
  }
  thomas(a, b, c, d);
  for (std::size_t k = 0; k < m; ++k) M[k + 1] = d[k];
  if (end == SplineEnd::kNotAKnot) {
    M[0] = ((h[0] + h[1]) * M[1] - h[0] * M[2]) / h[1];
    const double hl = h[n - 2], hk = h[n - 3];
    M[n - 1] = ((hl + hk) * M[n - 2] - hl * M[n - 3]) / hk;
  }
  return s;
}

PoseSample SplineTrajectory::sample(double t) const noexcept {
  PoseSample out;
  if (!(t > times_.front())) {  // also catches NaN: hold the first pose
    out.pose = Pose::from_vec(values_.front());
    return out;
  }
  if (t >= times_.back()) {
    out.pose = Pose::from_vec(values_.back());
    return out;
  }
  // First sample strictly after t; t lies in [times_[i], times_[i+1]).
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const auto i = static_cast<std::size_t>(it - times_.begin()) - 1;
  const double h = times_[i + 1] - times_[i];
  const double b = (t - times_[i]) / h;
  const double a = 1.0 - b;
  const Vec6& y0 = values_[i];
  const Vec6& y1 = values_[i + 1];
  const Vec6& m0 = moments_[i];
  const Vec6& m1 = moments_[i + 1];
  out.pose = Pose::from_vec(a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h / 6.0));
  out.rate = (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * (h / 6.0);
  out.acc = a * m0 + b * m1;
  return out;
}

}  // namespace stewart::trajectory
