// stewart-qualify: the objective tests of the motion base on the simulated
// plant (stewart/qualify/qualify.hpp), with a report an operator can file.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "stewart/common/programs.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/qualify/qualify.hpp"

int main(int argc, char** argv) {
  using namespace stewart;
  CLI::App app{"stewart-qualify: frequency response per DOF, transport delay, turn-around, leg balance and repeatability of "
               "the motion base on the simulated plant, through the host path, with a report (DIR/report.md).\n"
               "Exit codes: 0 done (goals met or not: see the report), 1 a run faulted, 2 bad usage or configuration."};
  std::string config_path = stewart::default_config_file(), out;
  qualify::QualifyOptions opt;
  app.add_option("--config", config_path, std::string("stewartd configuration (its [backend] must be sim)") + stewart::default_config_help());
  app.add_option("--out", out, "Directory for bode.csv, delay.csv, report.md and the figures")->required();
  app.add_flag("--quick", opt.quick, "A few frequencies (0.5, 1, 4, 8, 12 Hz) instead of 0.1 .. 20 Hz");
  app.add_option("--friction", opt.friction_n, "Coulomb friction per leg for the tests [N] (at least; the config's if larger)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  const auto loaded = daemon::load_daemon_config(config_path);
  if (!loaded.ok()) {
    for (const auto& e : loaded.errors) std::fprintf(stderr, "%s\n", e.c_str());
    return 2;
  }
  if (loaded.value->backend != "sim") {
    std::fprintf(stderr, "stewart-qualify: %s: [backend] type = \"%s\": only the simulated plant is qualified here (on the CAN "
                         "backend: not yet)\n", config_path.c_str(), loaded.value->backend.c_str());
    return 2;
  }
  const qualify::QualifyResult r = qualify::qualify(*loaded.value, opt);
  for (int dof = 0; dof < 6; ++dof) {
    const auto& d = r.dof[static_cast<std::size_t>(dof)];
    std::printf("%-5s -3 dB bandwidth %s%.1f Hz, phase at 1 Hz %.2f deg (from the limiter)\n", qualify::kDofNames[dof],
                d.bandwidth_above ? "> " : "", d.bandwidth_hz, d.phase_1hz_deg);
  }
  for (const auto& d : r.delay)
    std::printf("transport delay, %-12s latency %-6s: ramp %.1f ms, step to 0.1 mm %.1f ms (budget %.1f ms), jitter %.0f mm/s^2\n",
                d.host.c_str(), d.latency.c_str(), d.ramp_delay_ms, d.step_ms, d.budget_ms, d.jitter_mm_s2);
  std::printf("turn-around %.4f g; leg force spread %.0f N (mean %.0f N); repeatability %.4f mm, %.4f g\n", r.turnaround_g,
              r.leg_force_spread_n, r.leg_force_mean_n, r.repeat_pose_mm, r.repeat_acc_g);
  if (r.friction_identified)
    std::printf("friction per leg %.0f %.0f %.0f %.0f %.0f %.0f N at %.1f mm/s (friction_compensation configured: %.0f N)\n",
                r.friction_n[0], r.friction_n[1], r.friction_n[2], r.friction_n[3], r.friction_n[4], r.friction_n[5],
                r.friction_speed_mm_s, loaded.value->controller.friction_compensation);
  const std::string missing = qualify::write_report(r, *loaded.value, opt, out);
  if (!missing.empty()) std::printf("%s\n", missing.c_str());
  std::printf("report: %s/report.md\n", out.c_str());
  for (const auto& f : r.faults) std::fprintf(stderr, "stewart-qualify: FAULT %s\n", f.c_str());
  return r.faults.empty() ? 0 : 1;
}
