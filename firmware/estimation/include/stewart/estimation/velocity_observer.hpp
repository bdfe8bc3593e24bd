// Velocity from sampled positions (quantised encoder counts, noise): the
// alpha-beta tracking filter, i.e. the steady-state Kalman filter of a
// white-acceleration model, critically damped. Used by the CAN master when the
// drives send positions only ([can] velocity_pdo = false) and by the simulated
// drives with [sim.sensor] velocity = "estimated", so both backends hand the
// controller the same kind of velocity.
//
// Design, for the nominal sample period T and the bandwidth f_o [Hz]:
//   r = exp(-2 pi f_o T)   (the filter's double pole at z = r)
//   alpha = 1 - r^2,  beta = (1 - r)^2
// Per sample q_k taken h seconds after the previous one (h from the samples'
// time stamps; h = T normally):
//   qp = q^ + v^ h;  e = q_k - qp;  q^ = qp + alpha e;  v^ = v^ + (beta / h) e
// The output is v^ after the update. The controller's stability margins are
// derived from exactly this recurrence: do not change it without saying so.
//
// With h = T constant, from the samples to v^:
//   H(z) = (beta / T) z (z - 1) / (z^2 - (2 - alpha - beta) z + (1 - alpha))
//        = (beta / T) z (z - 1) / (z - r)^2
// white position noise sigma gives velocity noise of RMS
//   sigma_v = sigma / T * sqrt(2 beta^2 / (alpha (4 - 2 alpha - beta)))
// (the sum of the squared impulse response; 0.323 sigma/T at f_o = T^-1/8,
// against 2.55 sigma/T for the slope of the parabola through three samples),
// and a constant acceleration a leaves the steady error v^ - v = -a T (alpha/beta - 1/2)
// (2.18 T at f_o = T^-1/8): the price of the noise rejection is that lag.
//
// Noexcept, no allocation, no exceptions: safe on the cyclic path.
#pragma once

#include <complex>
#include <cstdint>

namespace stewart::estimation {

// The gains of one design (see the top of this file).
struct ObserverGains {
  double period = 1e-3;         // T [s]: the nominal sample period
  double bandwidth_hz = 125.0;  // f_o [Hz]
  double r = 0.0;               // the double pole, exp(-2 pi f_o T)
  double alpha = 0.0;           // 1 - r^2
  double beta = 0.0;            // (1 - r)^2
};

// The default bandwidth, used when the configured one is 0: the loop rate / 4
// (250 Hz at 1 kHz), i.e. 1 / (4 period). Its lag costs the default law about
// a third of the crossover it has with measured velocity, rate / 8 would cost
// half (docs/control-tuning.md); its noise is 0.75 sigma / T.
double default_bandwidth_hz(double period) noexcept;

// The critically damped design for `period` [s] and `bandwidth_hz`; a
// bandwidth <= 0 (or not finite) means default_bandwidth_hz(period). A period
// <= 0 or not finite is taken as 1 ms (callers validate their configuration;
// this only keeps the filter defined).
ObserverGains design_observer(double period, double bandwidth_hz = 0.0) noexcept;

// H(z) = V^(z) / Q(z) [1/s] for a constant sample period T = g.period, from
// g.alpha and g.beta as given (so a changed design is still described).
std::complex<double> velocity_transfer(const ObserverGains& g, std::complex<double> z) noexcept;

// H on the unit circle at f_hz: velocity_transfer(g, exp(j 2 pi f_hz T)).
// A true derivative is j 2 pi f: H / (j 2 pi f) is the gain and phase the
// tests measure against.
std::complex<double> velocity_response(const ObserverGains& g, double f_hz) noexcept;

// sigma_v T / sigma for white position noise: sqrt(2 beta^2 / (alpha (4 - 2 alpha - beta))).
double white_noise_gain(const ObserverGains& g) noexcept;

// The steady lag under a constant acceleration a: v^ - v = -a * acceleration_lag(g),
// acceleration_lag = T (alpha / beta - 1/2) [s].
double acceleration_lag(const ObserverGains& g) noexcept;

class VelocityObserver {
 public:
  // A sample more than this many nominal periods after the previous one
  // restarts the filter (see update()).
  static constexpr double kRestartAfterPeriods = 4.0;

  VelocityObserver() noexcept : VelocityObserver(design_observer(1e-3, 0.0)) {}
  explicit VelocityObserver(const ObserverGains& g) noexcept : g_(g) {}
  VelocityObserver(double period, double bandwidth_hz) noexcept : VelocityObserver(design_observer(period, bandwidth_hz)) {}

  // New gains; the state is kept (the next sample goes through the new ones).
  void set_gains(const ObserverGains& g) noexcept { g_ = g; }
  const ObserverGains& gains() const noexcept { return g_; }

  // Forget every sample: the next one starts the filter again.
  void reset() noexcept;
  // Start from this sample, with velocity v0 (e.g. a drive's own reading).
  void reset(double q, std::int64_t stamp_ns, double v0 = 0.0) noexcept;

  // The sample q taken at stamp_ns; returns v^ after it. The first sample
  // (after construction or reset()) sets q^ = q, v^ = 0. A sample whose stamp
  // is not after the previous one (h <= 0: the same sample again, or one out
  // of order) and a non-finite q change nothing.
  //
  // After a gap of h > kRestartAfterPeriods * T (samples lost, a frozen or
  // silent sensor) the filter restarts at the sample with the mean velocity
  // over the gap, (q - q_previous) / h. Why restart: the prediction would
  // carry v^ across the whole gap and the error it leaves rings through the
  // next samples (a leg that stopped during a 1 s freeze would be
  // extrapolated by v^ * 1 s). Why the mean and not 0: for a leg that kept
  // moving through a short gap the mean is within a * h / 2 of its velocity,
  // where 0 would be a step of the whole velocity into the controller's
  // damping; after a long gap the mean is small, as the leg's velocity
  // usually is by then. Gaps up to 4 T (three samples lost in a row, which
  // the runtime rides through) go through the recurrence with their real h.
  double update(double q, std::int64_t stamp_ns) noexcept;

  double velocity() const noexcept { return v_; }  // v^ [unit of q per s]; 0 before the first sample
  double position() const noexcept { return q_; }  // q^ after the last update
  bool started() const noexcept { return started_; }
  std::int64_t stamp_ns() const noexcept { return stamp_; }  // of the last sample taken in
  std::uint64_t restarts() const noexcept { return restarts_; }  // restarts after a gap, since construction

 private:
  void start(double q, std::int64_t stamp_ns, double v0) noexcept;

  ObserverGains g_;
  double q_ = 0.0;       // q^
  double v_ = 0.0;       // v^
  double last_q_ = 0.0;  // the last sample as taken in (for the restart after a gap)
  std::int64_t stamp_ = 0;
  bool started_ = false;
  std::uint64_t restarts_ = 0;
};

}  // namespace stewart::estimation
