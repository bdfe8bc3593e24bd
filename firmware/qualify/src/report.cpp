// The qualification's files (see qualify.hpp): CSV, Markdown, gnuplot figures.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "stewart/common/programs.hpp"
#include "stewart/qualify/qualify.hpp"

namespace stewart::qualify {

namespace {

namespace fs = std::filesystem;

std::string num(double v, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

}  // namespace

std::string write_report(const QualifyResult& r, const daemon::DaemonConfig& cfg, const QualifyOptions& opt, const std::string& dir) {
  fs::create_directories(dir);
  {
    std::ofstream f(fs::path(dir) / "bode.csv");
    f << "path,dof,freq_hz,amplitude,gain_db,phase_deg,fit_residual\n";
    for (const BodePoint& p : r.bode)
      f << p.path << ',' << kDofNames[p.dof] << ',' << p.freq_hz << ',' << p.amplitude << ',' << num(p.gain_db, 4) << ','
        << num(p.phase_deg, 3) << ',' << num(p.fit_residual, 5) << '\n';
  }
  {
    std::ofstream f(fs::path(dir) / "delay.csv");
    f << "host,latency,ramp_delay_ms,step_to_0.1mm_ms,budget_ms,interpolation_ms,loop_ms,drive_ms,jitter_mm_s2\n";
    for (const DelayResult& d : r.delay)
      f << '"' << d.host << "\"," << d.latency << ',' << num(d.ramp_delay_ms, 1) << ',' << num(d.step_ms, 1) << ',' << num(d.budget_ms, 1) << ','
        << num(d.interpolation_ms, 1) << ',' << num(d.loop_ms, 1) << ',' << num(d.drive_ms, 1) << ',' << num(d.jitter_mm_s2, 1)
        << '\n';
  }
  std::string missing;
  const bool plots = on_path("gnuplot");
  if (plots) {
    for (int dof = 0; dof < 6; ++dof) {
      const fs::path data = fs::path(dir) / (std::string("bode-") + kDofNames[dof] + ".dat");
      {
        std::ofstream d(data);
        for (const char* path : {"limiter", "host"}) {
          d << "# " << path << "\n";
          for (const BodePoint& p : r.bode)
            if (p.dof == dof && p.path == path) d << p.freq_hz << ' ' << p.gain_db << ' ' << p.phase_deg << '\n';
          d << "\n\n";
        }
      }
      const fs::path gp = fs::path(dir) / (std::string("bode-") + kDofNames[dof] + ".gp");
      {
        std::ofstream g(gp);
        g << "set terminal pngcairo size 800,700\nset output '" << (fs::path(dir) / (std::string("bode-") + kDofNames[dof] + ".png")).string()
          << "'\nset multiplot layout 2,1 title 'Frequency response, " << kDofNames[dof]
          << ": measured pose against the limiter output and the host input'\nset logscale x\nset grid\n"
          << "set ylabel 'gain [dB]'\nset yrange [-12:3]\nplot '" << data.string()
          << "' index 0 using 1:2 with linespoints title 'from the limiter', '' index 1 using 1:2 with linespoints title 'from the host'\n"
          << "set ylabel 'phase [deg]'\nset xlabel 'frequency [Hz]'\nset yrange [*:10]\nplot '" << data.string()
          << "' index 0 using 1:3 with linespoints title 'from the limiter', '' index 1 using 1:3 with linespoints title 'from the host'\n"
          << "unset multiplot\n";
      }
      if (std::system(("gnuplot '" + gp.string() + "' 2>&1").c_str()) != 0) missing += "gnuplot failed on " + gp.string() + "; ";
    }
  } else {
    missing = "figures skipped: gnuplot is not installed (apt-get install gnuplot-nox)";
  }

  std::ofstream m(fs::path(dir) / "report.md");
  const bool can = cfg.backend == "can";
  std::string buses;
#if STEWART_WITH_CAN
  for (const std::string& b : cfg.can.buses) buses += (buses.empty() ? "" : ", ") + b;
#endif
  m << "# Motion-base qualification: " << cfg.platform.name << " platform, " << (can ? "CAN drives (" + buses + ")" : "simulated plant")
    << "\n\n"
    << "stewart-qualify" << (opt.quick ? " --quick" : "") << ", configuration " << cfg.source << "; loop " << num(cfg.loop.rate_hz, 0)
    << " Hz, controller " << cfg.controller.name << ", "
    << (can ? "the drives' own friction and sensors (--friction and the repeatability runs' encoder noise apply to the simulated plant "
              "only)"
            : "Coulomb friction " + num(opt.friction_n, 0) + " N per leg")
    << ", a host at 60 Hz sending poses with velocities. " << num(r.sim_seconds, 0) << " s of " << (can ? "" : "simulated ")
    << "motion.\n\n";
  m << "## Definitions\n\n"
    << "- **Frequency response**: stepped sines about neutral, one DOF at a time, 1 mm or 0.1 deg, scaled down with frequency to\n"
    << "  half the [limits] velocity, acceleration and jerk so the limiter never limits; each fitted by least squares (sine,\n"
    << "  cosine, offset, drift) over whole cycles after a taper-in. Gain and phase of the measured pose (forward kinematics of\n"
    << "  the measured legs) against the limiter's output (*limiter*: controller and plant) and against the host's input\n"
    << "  (*host*: the interpolation too).\n"
    << "- **Transport delay**: the time shift that best aligns the measured heave with a commanded host ramp (least squares),\n"
    << "  and the time from a 2 mm host step to the first 0.1 mm of motion (the limiter's jerk limit shapes the step), per\n"
    << "  `[host] latency`; the budget is the interpolation delay + one loop period + the drive's force lag.\n"
    << "- **Turn-around**: heave 0.1 Hz, 10 mm (6.3 mm/s at most) reversing against the legs' friction: the largest deviation\n"
    << "  of the measured acceleration (central differences over 10 ms) from the commanded.\n"
    << "- **Leg balance**: pure heave 0.5 Hz, 20 mm: the largest spread of the six legs' forces (largest minus smallest).\n"
    << "- **Repeatability**: a six-DOF manoeuvre (0.5-1.1 Hz, 20-30 mm / mrad) three times from park, with at least 1 um of\n"
    << "  position noise seeded differently each time: the largest difference of the measured position and acceleration\n"
    << "  between runs.\n\n";
  m << "## Frequency response\n\n| DOF | -3 dB bandwidth | phase at 1 Hz (limiter) | phase at 1 Hz (host) | goal |\n|---|---|---|---|---|\n";
  for (int dof = 0; dof < 6; ++dof) {
    const DofSummary& d = r.dof[static_cast<std::size_t>(dof)];
    double host_phase = 0.0;
    for (const BodePoint& p : r.bode)
      if (p.dof == dof && p.path == "host" && std::abs(p.freq_hz - 1.0) < 1e-9) host_phase = p.phase_deg;
    const bool ok = (dof != 2 || d.bandwidth_hz >= 8.0) && std::abs(d.phase_1hz_deg) <= 10.0;
    m << "| " << kDofNames[dof] << " | " << (d.bandwidth_above ? "> " : "") << num(d.bandwidth_hz, 1) << " Hz | "
      << num(d.phase_1hz_deg, 2) << " deg | " << num(host_phase, 1) << " deg | " << (ok ? "met" : "NOT MET") << " |\n";
  }
  m << "\nGoals: heave bandwidth >= 8 Hz, phase lag at 1 Hz <= 10 deg in every DOF (from the limiter). Every point: `bode.csv`.\n\n";
  if (plots)
    for (int dof = 0; dof < 6; ++dof) m << "![" << kDofNames[dof] << "](bode-" << kDofNames[dof] << ".png)\n";
  m << "\n## Transport delay\n\n| host | [host] latency | ramp delay | host step to 0.1 mm | budget (interpolation + loop + drive) | jitter (reference acceleration rms beyond the host's) | goal <= 25 ms |\n|---|---|---|---|---|---|---|\n";
  for (const DelayResult& d : r.delay)
    m << "| " << d.host << (d.host == "stewart" ? " (velocities)" : " (poses only)") << " | " << d.latency << " | " << num(d.ramp_delay_ms, 1) << " ms | " << num(d.step_ms, 1) << " ms | " << num(d.budget_ms, 1)
      << " ms (" << num(d.interpolation_ms, 1) << " + " << num(d.loop_ms, 1) << " + " << num(d.drive_ms, 1) << ") | "
      << num(d.jitter_mm_s2, 0) << " mm/s^2 | " << (d.ramp_delay_ms <= 25.0 ? "met" : "not met") << " |\n";
  m << "\n## Turn-around, leg balance, repeatability\n\n"
    << "- Turn-around: largest acceleration deviation " << num(r.turnaround_g, 4) << " g (goal <= 0.05 g: "
    << (r.turnaround_g <= 0.05 ? "met" : "NOT MET") << ").\n";
  if (r.friction_identified) {
    const double least = *std::min_element(r.friction_n.begin(), r.friction_n.end());
    m << "- Friction identified in the same run (half the difference of each leg's mean force moving up and down through the "
         "same poses, at " << num(r.friction_speed_mm_s, 1) << " mm/s):";
    for (std::size_t i = 0; i < 6; ++i) m << (i ? ", " : " ") << num(r.friction_n[i], 0) << " N";
    m << ". Configured `[controller] friction_compensation` = " << num(cfg.controller.friction_compensation, 0)
      << " N; to feed it forward, 90 % of the smallest leg's (friction drifts with temperature and wear: under- rather than "
         "over-compensated): `friction_compensation = "
      << num(std::max(0.0, 0.9 * least), 0) << ".0` as the starting value.\n";
  }
  m << "- Friction fed forward at the end of the frequency response:";
  for (std::size_t i = 0; i < 6; ++i) m << (i ? ", " : " ") << num(r.friction_fed_n[i], 0) << " N";
  m << (cfg.controller.friction_adaptation > 0.0
            ? " (identified online while tracking, `friction_adaptation` = " + num(cfg.controller.friction_adaptation, 1) +
                  " /s: 90 % of half the difference of each leg's force beyond the rigid-body model moving up and down).\n"
            : " (fixed: `friction_adaptation` = 0).\n");
  m
    << "- Leg balance: force spread up to " << num(r.leg_force_spread_n, 1) << " N over a mean leg force of "
    << num(r.leg_force_mean_n, 0) << " N (" << num(100.0 * r.leg_force_spread_n / std::max(1.0, std::abs(r.leg_force_mean_n)), 1)
    << " %).\n"
    << "- Repeatability: position within " << num(r.repeat_pose_mm, 4) << " mm, acceleration within " << num(r.repeat_acc_g, 4)
    << " g between runs (Part 60: +-0.05 g).\n\n## Watchdogs\n\n";
  if (r.faults.empty())
    m << "The oscillation, following-error and every other watchdog stayed armed; none tripped.\n";
  else
    for (const std::string& f : r.faults) m << "- FAULT " << f << "\n";
  return missing;
}

}  // namespace stewart::qualify
