// The alpha-beta velocity observer (see velocity_observer.hpp).
#include "stewart/estimation/velocity_observer.hpp"

#include <cmath>
#include <numbers>

namespace stewart::estimation {

double default_bandwidth_hz(double period) noexcept { return 1.0 / (4.0 * period); }

ObserverGains design_observer(double period, double bandwidth_hz) noexcept {
  ObserverGains g;
  g.period = std::isfinite(period) && period > 0.0 ? period : 1e-3;
  g.bandwidth_hz = std::isfinite(bandwidth_hz) && bandwidth_hz > 0.0 ? bandwidth_hz : default_bandwidth_hz(g.period);
  g.r = std::exp(-2.0 * std::numbers::pi * g.bandwidth_hz * g.period);
  g.alpha = 1.0 - g.r * g.r;
  g.beta = (1.0 - g.r) * (1.0 - g.r);
  return g;
}

std::complex<double> velocity_transfer(const ObserverGains& g, std::complex<double> z) noexcept {
  const std::complex<double> den = z * z - (2.0 - g.alpha - g.beta) * z + (1.0 - g.alpha);
  return g.beta / g.period * z * (z - 1.0) / den;
}

std::complex<double> velocity_response(const ObserverGains& g, double f_hz) noexcept {
  return velocity_transfer(g, std::polar(1.0, 2.0 * std::numbers::pi * f_hz * g.period));
}

double white_noise_gain(const ObserverGains& g) noexcept {
  return std::sqrt(2.0 * g.beta * g.beta / (g.alpha * (4.0 - 2.0 * g.alpha - g.beta)));
}

double acceleration_lag(const ObserverGains& g) noexcept { return g.period * (g.alpha / g.beta - 0.5); }

void VelocityObserver::reset() noexcept {
  q_ = v_ = last_q_ = 0.0;
  stamp_ = 0;
  started_ = false;
}

void VelocityObserver::reset(double q, std::int64_t stamp_ns, double v0) noexcept {
  if (!std::isfinite(q)) {
    reset();
    return;
  }
  start(q, stamp_ns, std::isfinite(v0) ? v0 : 0.0);
}

void VelocityObserver::start(double q, std::int64_t stamp_ns, double v0) noexcept {
  q_ = q;
  last_q_ = q;
  v_ = v0;
  stamp_ = stamp_ns;
  started_ = true;
}

double VelocityObserver::update(double q, std::int64_t stamp_ns) noexcept {
  if (!std::isfinite(q)) return v_;
  if (!started_) {
    start(q, stamp_ns, 0.0);
    return v_;
  }
  if (stamp_ns <= stamp_) return v_;
  const auto gap_ns = static_cast<double>(stamp_ns - stamp_);
  const double h = gap_ns * 1e-9;
  // In ns, with a margin of 1e-9: exactly 4 T stays in the recurrence
  // whatever the rounding of T.
  if (gap_ns > kRestartAfterPeriods * g_.period * 1e9 * (1.0 + 1e-9)) {
    ++restarts_;
    start(q, stamp_ns, (q - last_q_) / h);
    return v_;
  }
  const double qp = q_ + v_ * h;
  const double e = q - qp;
  const double qn = qp + g_.alpha * e;
  const double vn = v_ + (g_.beta / h) * e;
  if (!std::isfinite(qn) || !std::isfinite(vn)) {
    // Only absurd inputs get here (|q| near the double range): start again
    // rather than hand on a non-finite velocity.
    ++restarts_;
    start(q, stamp_ns, 0.0);
    return v_;
  }
  q_ = qn;
  v_ = vn;
  last_q_ = q;
  stamp_ = stamp_ns;
  return v_;
}

}  // namespace stewart::estimation
