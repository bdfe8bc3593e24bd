// The objective tests (see qualify.hpp): their signals, runs and figures.
#include "stewart/qualify/qualify.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

namespace stewart::qualify {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;
constexpr double kRepeatNoise = 1e-6;  // [m] sensor noise of the repeatability runs, at least

// Stepped sines: one DOF at a time, each frequency tapered in and out.
struct Segment {
  int dof = 0;
  double f = 0.0, amplitude = 0.0, start = 0.0, taper = 0.0;
  int cycles = 0;
  double fit_from() const { return start + taper; }
  double fit_to() const { return start + taper + cycles / f; }
  double end() const { return fit_to() + taper; }
};

class SteppedSines final : public HostSignal {
 public:
  explicit SteppedSines(std::vector<Segment> s) : seg_(std::move(s)) {}
  double duration() const override { return seg_.empty() ? 0.0 : seg_.back().end(); }
  void at(double t, Vec6& off, Vec6& rate) const override {
    for (const Segment& s : seg_) {
      if (t < s.start || t > s.end()) continue;
      const double w = 2.0 * kPi * s.f, tau = t - s.start;
      double env = 1.0, denv = 0.0;
      if (t < s.fit_from()) {
        env = 0.5 * (1.0 - std::cos(kPi * tau / s.taper));
        denv = 0.5 * kPi / s.taper * std::sin(kPi * tau / s.taper);
      } else if (t > s.fit_to()) {
        const double u = t - s.fit_to();
        env = 0.5 * (1.0 + std::cos(kPi * u / s.taper));
        denv = -0.5 * kPi / s.taper * std::sin(kPi * u / s.taper);
      }
      off(s.dof) = s.amplitude * env * std::sin(w * tau);
      rate(s.dof) = s.amplitude * (denv * std::sin(w * tau) + env * w * std::cos(w * tau));
      return;
    }
  }
  const std::vector<Segment>& segments() const { return seg_; }

 private:
  std::vector<Segment> seg_;
};

// A sum of sines on several DOFs (amplitude, frequency per DOF), tapered.
class MultiSine final : public HostSignal {
 public:
  MultiSine(Vec6 amplitude, Vec6 freq, double seconds, double taper = 0.5)
      : a_(amplitude), f_(freq), seconds_(seconds), taper_(taper) {}
  double duration() const override { return seconds_; }
  void at(double t, Vec6& off, Vec6& rate) const override {
    double env = 1.0, denv = 0.0;
    if (t < taper_) {
      env = 0.5 * (1.0 - std::cos(kPi * t / taper_));
      denv = 0.5 * kPi / taper_ * std::sin(kPi * t / taper_);
    } else if (t > seconds_ - taper_) {
      const double u = seconds_ - t;
      env = 0.5 * (1.0 - std::cos(kPi * u / taper_));
      denv = -0.5 * kPi / taper_ * std::sin(kPi * u / taper_);
    }
    for (int i = 0; i < 6; ++i) {
      const double w = 2.0 * kPi * f_(i);
      off(i) = a_(i) * env * std::sin(w * t);
      rate(i) = a_(i) * (denv * std::sin(w * t) + env * w * std::cos(w * t));
    }
  }
  double acceleration(int i, double t) const {  // the untapered part's
    const double w = 2.0 * kPi * f_(i);
    return -a_(i) * w * w * std::sin(w * t);
  }

 private:
  Vec6 a_, f_;
  double seconds_, taper_;
};

// Heave up by `height` and back, each a smoothstep over `rise`, with holds:
// the ramp the transport delay is measured on; then a step of `step` held.
class RampsAndStep final : public HostSignal {
 public:
  static constexpr double kRise = 0.4, kHold = 0.6, kHeight = 0.02, kStep = 0.002;
  double step_at() const { return 2 * kRise + 3 * kHold; }
  double ramps_end() const { return 2 * kRise + 2 * kHold; }
  double duration() const override { return step_at() + 1.0; }
  void at(double t, Vec6& off, Vec6& rate) const override {
    auto smooth = [](double x, double& d) {
      if (x <= 0.0 || x >= 1.0) {
        d = 0.0;
        return x <= 0.0 ? 0.0 : 1.0;
      }
      d = 30.0 * x * x * (1 - x) * (1 - x);
      return x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
    };
    double d1 = 0.0, d2 = 0.0;
    const double up = smooth(t / kRise, d1);
    const double down = smooth((t - kRise - kHold) / kRise, d2);
    off(2) = kHeight * (up - down);
    rate(2) = kHeight * (d1 - d2) / kRise;
    if (t >= step_at()) {
      off(2) = kStep;  // a step: no velocity
      rate(2) = 0.0;
    }
  }
};

double wrap_pi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

// Central-difference acceleration over +-h of series x sampled at dt.
double acc_at(const std::vector<BenchSample>& s, std::size_t k, std::size_t h, int dof, double dt) {
  const double x0 = s[k - h].pose(dof), x1 = s[k].pose(dof), x2 = s[k + h].pose(dof);
  const double hh = static_cast<double>(h) * dt;
  return (x2 - 2 * x1 + x0) / (hh * hh);
}

}  // namespace

SineFit fit_response(const std::vector<double>& t, const std::vector<double>& u, const std::vector<double>& y, double f) {
  SineFit r;
  const auto n = static_cast<Eigen::Index>(t.size());
  if (n < 8) return r;
  const double w = 2.0 * kPi * f;
  Eigen::MatrixXd a(n, 4);
  Eigen::VectorXd vu(n), vy(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double tk = t[static_cast<std::size_t>(k)];
    a(k, 0) = std::sin(w * tk);
    a(k, 1) = std::cos(w * tk);
    a(k, 2) = 1.0;
    a(k, 3) = tk - t.front();
    vu(k) = u[static_cast<std::size_t>(k)];
    vy(k) = y[static_cast<std::size_t>(k)];
  }
  const auto qr = a.colPivHouseholderQr();
  const Eigen::Vector4d cu = qr.solve(vu), cy = qr.solve(vy);
  const double au = std::hypot(cu(0), cu(1)), ay = std::hypot(cy(0), cy(1));
  if (au <= 0.0 || ay <= 0.0) return r;
  r.amplitude_u = au;
  r.gain = ay / au;
  r.phase_rad = wrap_pi(std::atan2(cy(1), cy(0)) - std::atan2(cu(1), cu(0)));
  r.residual = std::sqrt((vy - a * cy).squaredNorm() / static_cast<double>(n)) / ay;
  return r;
}

daemon::DaemonConfig qualification_config(const daemon::DaemonConfig& cfg, const QualifyOptions& opt) {
  daemon::DaemonConfig c = cfg;
  for (int i = 0; i < kLegs; ++i) c.sim.friction.coulomb[i] = std::max(c.sim.friction.coulomb[i], opt.friction_n);
  return c;
}

QualifyResult qualify(const daemon::DaemonConfig& base, const QualifyOptions& opt, const BenchBackendFactory* backend) {
  QualifyResult out;
  const daemon::DaemonConfig cfg = qualification_config(base, opt);
  const double dt = 1.0 / cfg.loop.rate_hz;
  auto note_fault = [&](const BenchResult& b, const std::string& run) {
    if (!b.fault.empty()) out.faults.push_back(run + ": " + b.fault);
    else if (!b.engaged || !b.parked) out.faults.push_back(run + ": did not " + (b.engaged ? "park" : "engage"));
    if (!b.samples.empty()) out.sim_seconds += b.samples.back().t;
  };

  // 1. Frequency response: every DOF in one session.
  const std::vector<double> freqs = opt.quick ? std::vector<double>{0.5, 1.0, 4.0, 8.0, 12.0}
                                              : std::vector<double>{0.1, 0.2, 0.5, 1, 2, 3, 5, 8, 10, 12, 16, 20};
  std::vector<Segment> segs;
  double at = 0.0;
  for (int dof = 0; dof < 6; ++dof) {
    for (const double f : freqs) {
      const double w = 2.0 * kPi * f;
      const double a0 = dof < 3 ? 1e-3 : 0.1 * kPi / 180.0;
      const double a = std::min({a0, 0.5 * cfg.limits.velocity(dof) / w, 0.5 * cfg.limits.acceleration(dof) / (w * w),
                                 0.5 * cfg.limits.jerk(dof) / (w * w * w)});
      Segment s;
      s.dof = dof;
      s.f = f;
      s.amplitude = a;
      s.start = at;
      s.taper = std::min(1.0 / f, 0.5);
      s.cycles = std::max(2, static_cast<int>(std::ceil(2.0 * f)));
      segs.push_back(s);
      at = s.end() + 0.2;
    }
  }
  const SteppedSines sines(segs);
  const BenchResult fr = run_host_session(cfg, sines, {}, backend);
  note_fault(fr, "frequency response");
  for (int i = 0; i < kLegs; ++i) out.friction_fed_n[static_cast<std::size_t>(i)] = fr.friction_estimate[i];
  for (const Segment& s : sines.segments()) {
    std::vector<double> t, ref, host, y;
    for (const BenchSample& b : fr.samples) {
      if (b.t < s.fit_from() || b.t >= s.fit_to()) continue;
      t.push_back(b.t);
      ref.push_back(b.pose_ref(s.dof));
      host.push_back(b.host(s.dof));
      y.push_back(b.pose(s.dof));
    }
    for (const char* path : {"limiter", "host"}) {
      const SineFit fit = fit_response(t, std::string(path) == "limiter" ? ref : host, y, s.f);
      BodePoint p;
      p.path = path;
      p.dof = s.dof;
      p.freq_hz = s.f;
      p.amplitude = s.amplitude;
      p.gain_db = fit.gain > 0.0 ? 20.0 * std::log10(fit.gain) : -200.0;
      p.phase_deg = fit.phase_rad * 180.0 / kPi;
      p.fit_residual = fit.residual;
      out.bode.push_back(p);
    }
  }
  // Phase unwrapped along frequency, per path and DOF (the host path's delay
  // passes -180 deg within the band).
  for (int dof = 0; dof < 6; ++dof) {
    for (const char* path : {"limiter", "host"}) {
      double prev = 0.0;
      for (BodePoint& p : out.bode) {
        if (p.dof != dof || p.path != path) continue;
        while (p.phase_deg - prev > 180.0) p.phase_deg -= 360.0;
        while (p.phase_deg - prev < -180.0) p.phase_deg += 360.0;
        prev = p.phase_deg;
      }
    }
  }
  for (int dof = 0; dof < 6; ++dof) {
    DofSummary& d = out.dof[static_cast<std::size_t>(dof)];
    const BodePoint* prev = nullptr;
    d.bandwidth_above = true;
    for (const BodePoint& p : out.bode) {
      if (p.path != "limiter" || p.dof != dof) continue;
      if (std::abs(p.freq_hz - 1.0) < 1e-9) d.phase_1hz_deg = p.phase_deg;
      if (d.bandwidth_above && p.gain_db < -3.0) {
        d.bandwidth_above = false;
        if (prev == nullptr) {
          d.bandwidth_hz = p.freq_hz;
        } else {  // between the two, in log frequency
          const double x = (-3.0 - prev->gain_db) / (p.gain_db - prev->gain_db);
          d.bandwidth_hz = std::exp(std::log(prev->freq_hz) + x * (std::log(p.freq_hz) - std::log(prev->freq_hz)));
        }
      }
      if (d.bandwidth_above) d.bandwidth_hz = p.freq_hz;
      prev = &p;
    }
  }

  // 2. Transport delay, per protocol (with or without velocities) and latency setting.
  for (const bool velocity : {true, false}) for (const char* latency : {"smooth", "low", "auto"}) {
    daemon::DaemonConfig c = cfg;
    c.host.latency = latency;
    const RampsAndStep sig;
    BenchOptions bo;
    bo.send_velocity = velocity;
    const BenchResult b = run_host_session(c, sig, bo, backend);
    DelayResult d;
    d.host = velocity ? "stewart" : "moog, string";
    d.latency = latency;
    note_fault(b, "transport delay (" + d.host + ", " + latency + ")");
    d.fault = b.fault;
    const bool low = c.host.latency == "low" || (c.host.latency == "auto" && velocity);
    d.interpolation_ms = low ? 0.0 : c.host.interpolation_delay * 1e3;
    d.loop_ms = dt * 1e3;
    d.drive_ms = c.sim.drive.force_lag * 1e3;
    d.budget_ms = d.interpolation_ms + d.loop_ms + d.drive_ms;
    const double z0 = cfg.platform.neutral.position.z();
    // The shift tau (0..200 ms, 0.1 ms steps) minimising sum (y(t) - h(t - tau))^2 over the ramps.
    double best = 1e300;
    for (int k = 0; k <= 2000; ++k) {
      const double tau = k * 1e-4;
      double e = 0.0;
      for (const BenchSample& s : b.samples) {
        if (s.t < 0.0 || s.t > sig.ramps_end()) continue;
        Vec6 off = Vec6::Zero(), rate = Vec6::Zero();
        if (s.t - tau >= 0.0) sig.at(s.t - tau, off, rate);
        const double r = s.pose(2) - z0 - off(2);
        e += r * r;
      }
      if (e < best) {
        best = e;
        d.ramp_delay_ms = tau * 1e3;
      }
    }
    d.step_ms = -1.0;
    for (const BenchSample& s : b.samples) {
      if (s.t < sig.step_at()) continue;
      if (std::abs(s.pose(2) - z0) > 1e-4) {
        d.step_ms = (s.t - sig.step_at()) * 1e3;
        break;
      }
    }
    // Jitter: the limiter output's acceleration beyond the host's, during
    // the ramps (second differences of the reference, against the
    // smoothstep's own acceleration).
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 1; k + 1 < b.samples.size(); ++k) {
      const double t = b.samples[k].t;
      if (t < 0.05 || t > sig.ramps_end()) continue;
      const double a_ref = (b.samples[k + 1].pose_ref(2) - 2 * b.samples[k].pose_ref(2) + b.samples[k - 1].pose_ref(2)) / (dt * dt);
      Vec6 o1 = Vec6::Zero(), r1 = Vec6::Zero(), o2 = Vec6::Zero(), r2 = Vec6::Zero();
      const double lag = d.ramp_delay_ms * 1e-3;
      sig.at(std::max(0.0, t - lag - 0.5 * dt), o1, r1);
      sig.at(std::max(0.0, t - lag + 0.5 * dt), o2, r2);
      const double a_host = (r2(2) - r1(2)) / dt;
      sum += (a_ref - a_host) * (a_ref - a_host);
      ++n;
    }
    d.jitter_mm_s2 = n ? 1e3 * std::sqrt(sum / static_cast<double>(n)) : 0.0;
    out.delay.push_back(d);
  }

  // 3. Turn-around: heave 0.1 Hz, 10 mm (peak 6.3 mm/s), friction in the legs.
  {
    Vec6 a = Vec6::Zero(), f = Vec6::Zero();
    a(2) = 0.01;
    f(2) = 0.1;
    const double seconds = opt.quick ? 12.0 : 22.0;
    const MultiSine sig(a, f, seconds, 1.0);
    const BenchResult b = run_host_session(cfg, sig, {}, backend);
    note_fault(b, "turn-around");
    const std::size_t h = static_cast<std::size_t>(std::lround(0.01 / dt));
    // The legs' friction, from the same run: where the heave rate is above
    // half its peak, upward and downward, the legs pass the same poses with
    // the same acceleration (a sine's is -w^2 x), so gravity and inertia
    // cancel in the difference of their mean forces, and what is left is
    // twice the force friction takes at that speed.
    const double v_peak = 2.0 * kPi * f(2) * a(2);
    std::array<double, 6> up{}, down{};
    std::size_t n_up = 0, n_down = 0;
    for (std::size_t k = h; k + h < b.samples.size(); ++k) {
      const double t = b.samples[k].t;
      if (t < 1.5 || t > seconds - 1.5) continue;
      const double a_meas = acc_at(b.samples, k, h, 2, dt);
      out.turnaround_g = std::max(out.turnaround_g, std::abs(a_meas - sig.acceleration(2, t)) / kG);
      Vec6 o = Vec6::Zero(), v = Vec6::Zero();
      sig.at(t, o, v);
      if (std::abs(v(2)) < 0.5 * v_peak) continue;
      std::array<double, 6>& sum = v(2) > 0.0 ? up : down;
      for (std::size_t i = 0; i < 6; ++i) sum[i] += b.samples[k].tau[i];
      ++(v(2) > 0.0 ? n_up : n_down);
    }
    if (n_up > 0 && n_down > 0) {
      // The mean speed there: |cos| > 1/2 over (-pi/3, pi/3), mean sin(pi/3) / (pi/3).
      out.friction_speed_mm_s = 1e3 * v_peak * std::sin(kPi / 3.0) / (kPi / 3.0);
      out.friction_identified = true;
      for (std::size_t i = 0; i < 6; ++i)
        out.friction_n[i] = 0.5 * (up[i] / static_cast<double>(n_up) - down[i] / static_cast<double>(n_down));
    }
  }

  // 4. Leg balance: pure heave 0.5 Hz, 20 mm.
  {
    Vec6 a = Vec6::Zero(), f = Vec6::Zero();
    a(2) = 0.02;
    f(2) = 0.5;
    const MultiSine sig(a, f, 4.5);
    const BenchResult b = run_host_session(cfg, sig, {}, backend);
    note_fault(b, "leg balance");
    double sum = 0.0;
    std::size_t n = 0;
    for (const BenchSample& s : b.samples) {
      if (s.t < 0.5 || s.t > 4.0) continue;
      const auto [lo, hi] = std::minmax_element(s.tau.begin(), s.tau.end());
      out.leg_force_spread_n = std::max(out.leg_force_spread_n, *hi - *lo);
      for (double x : s.tau) sum += x;
      n += 6;
    }
    out.leg_force_mean_n = n ? sum / static_cast<double>(n) : 0.0;
  }

  // 5. Repeatability: the same manoeuvre three times from park.
  {
    Vec6 a, f;
    a << 0.03, 0.02, 0.03, 0.02, 0.03, 0.02;
    f << 0.5, 0.7, 0.9, 0.6, 0.8, 1.1;
    const MultiSine sig(a, f, 5.0);
    std::vector<BenchResult> runs;
    for (int k = 0; k < 3; ++k) {
      daemon::DaemonConfig c = cfg;
      // A real encoder is not noise-free: at least 1 um, seeded apart.
      c.sim.sensor.position_noise = std::max(c.sim.sensor.position_noise, kRepeatNoise);
      c.sim.sensor.seed = static_cast<std::uint64_t>(k + 1);
      runs.push_back(run_host_session(c, sig, {}, backend));
      note_fault(runs.back(), "repeatability run " + std::to_string(k + 1));
    }
    const std::size_t h = static_cast<std::size_t>(std::lround(0.01 / dt));
    for (std::size_t r = 1; r < runs.size(); ++r) {
      const std::size_t n = std::min(runs[0].samples.size(), runs[r].samples.size());
      for (std::size_t k = h; k + h < n; ++k) {
        for (int i = 0; i < 3; ++i) {
          out.repeat_pose_mm = std::max(out.repeat_pose_mm, 1e3 * std::abs(runs[r].samples[k].pose(i) - runs[0].samples[k].pose(i)));
          out.repeat_acc_g = std::max(out.repeat_acc_g, std::abs(acc_at(runs[r].samples, k, h, i, dt) - acc_at(runs[0].samples, k, h, i, dt)) / kG);
        }
      }
    }
  }
  return out;
}

}  // namespace stewart::qualify
