// The objective tests of a motion base (14 CFR Part 60 Appendix A's
// frequency response, leg balance, turn-around, repeatability; the
// transport delay of ICAO 9625 / the Level C/D budget), run on the
// simulated plant through the host path (bench.hpp), with their figures.
//
// Definitions (the report states them too):
// - Frequency response per DOF: stepped sines about neutral at small
//   amplitude (1 mm, 0.1 deg, scaled down with frequency to half the
//   [limits] velocity, acceleration and jerk, so the limiter never limits),
//   each fitted by least squares (sine, cosine, offset, drift) over whole
//   cycles after a taper-in; gain and phase of the measured pose against
//   the limiter's output (path "limiter": the controller and the plant) and
//   against the host's input (path "host": interpolation included).
// - Transport delay: the time shift that best aligns the measured pose with
//   a commanded host ramp (least squares over the ramps), and the time from
//   a host step to the first 0.1 mm of motion; per protocol (with or without
//   velocities) and [host] latency setting, beside its budget
//   (interpolation delay + loop period + drive lag).
// - Turn-around: a DOF reversing at low speed (heave 0.1 Hz, 10 mm) with
//   Coulomb friction in the legs: the largest deviation of the measured
//   acceleration (central differences over 10 ms) from the commanded one.
//   The same run identifies each leg's friction (QualifyResult::friction_n).
// - Leg balance: during pure heave (0.5 Hz, 20 mm) the spread of the six
//   legs' forces (largest minus smallest), against their mean.
// - Repeatability: the same manoeuvre three times from park (at least 1 um
//   of sensor noise, seeded apart): the largest difference of the measured
//   pose and acceleration between runs.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "stewart/daemon/daemon_config.hpp"
#include "stewart/qualify/bench.hpp"

namespace stewart::qualify {

inline constexpr const char* kDofNames[6] = {"X", "Y", "Z", "alpha", "beta", "gamma"};

struct BodePoint {
  std::string path;  // "limiter" or "host"
  int dof = 0;
  double freq_hz = 0.0, amplitude = 0.0, gain_db = 0.0, phase_deg = 0.0, fit_residual = 0.0;
};

struct DofSummary {
  double bandwidth_hz = 0.0;  // -3 dB (interpolated); the highest frequency tested when never below
  bool bandwidth_above = false;
  double phase_1hz_deg = 0.0;
};

struct DelayResult {
  std::string host;     // "stewart" (poses with velocities) or "moog, string" (poses only)
  std::string latency;  // "smooth", "low" or "auto"
  double budget_ms = 0.0, interpolation_ms = 0.0, loop_ms = 0.0, drive_ms = 0.0;
  double ramp_delay_ms = 0.0;  // least-squares shift
  double step_ms = 0.0;        // to the first 0.1 mm
  double jitter_mm_s2 = 0.0;   // rms of the limiter output's acceleration beyond the host's (the cost of extrapolating)
  std::string fault;
};

struct QualifyOptions {
  bool quick = false;       // a few frequencies (the test suite's run)
  double friction_n = 300.0;  // Coulomb friction per leg for these tests [N]
};

struct QualifyResult {
  std::vector<BodePoint> bode;
  std::array<DofSummary, 6> dof{};
  std::vector<DelayResult> delay;
  double turnaround_g = 0.0;
  // Each leg's friction identified in the turn-around run (half the
  // difference of its mean force moving up and moving down at the same
  // poses, above half the peak rate), at that run's mean speed: the value
  // for [controller] friction_compensation on a real base, where the
  // friction is not known (the report recommends 90 % of the smallest leg's,
  // to under-compensate rather than over).
  bool friction_identified = false;
  std::array<double, 6> friction_n{};
  double friction_speed_mm_s = 0.0;
  // What the runtime fed forward at the end of the frequency response
  // ([controller] friction_compensation, moved by its online identification
  // when friction_adaptation > 0).
  std::array<double, 6> friction_fed_n{};
  double leg_force_spread_n = 0.0, leg_force_mean_n = 0.0;
  double repeat_pose_mm = 0.0, repeat_acc_g = 0.0;
  std::vector<std::string> faults;  // every run's fault, with which run
  double sim_seconds = 0.0;
};

// The configuration the tests run on: `cfg` with the friction applied.
daemon::DaemonConfig qualification_config(const daemon::DaemonConfig& cfg, const QualifyOptions& opt);

// backend: nullptr runs every session on the simulated plant in this
// process; otherwise on what it makes (stewart-qualify: the CAN backend),
// where the friction and the sensor noise of the tests are the drives' own.
QualifyResult qualify(const daemon::DaemonConfig& cfg, const QualifyOptions& opt, const BenchBackendFactory* backend = nullptr);

// Gain and phase of y against u at f over [t0, t1): least squares fits of
// a sine, cosine, offset and drift to each. residual: rms of y's misfit / |y|.
struct SineFit {
  double gain = 0.0, phase_rad = 0.0, residual = 0.0, amplitude_u = 0.0;
};
SineFit fit_response(const std::vector<double>& t, const std::vector<double>& u, const std::vector<double>& y, double f);

// Writes DIR/bode.csv, DIR/delay.csv, DIR/report.md and (with gnuplot)
// DIR/bode-<dof>.png; returns what it could not do ("" when all).
std::string write_report(const QualifyResult& r, const daemon::DaemonConfig& cfg, const QualifyOptions& opt, const std::string& dir);

}  // namespace stewart::qualify
