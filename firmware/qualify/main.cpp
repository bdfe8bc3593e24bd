// stewart-qualify: the objective tests of the motion base on the simulated
// plant (stewart/qualify/qualify.hpp), with a report an operator can file.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "stewart/common/programs.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/qualify/qualify.hpp"
#if STEWART_WITH_CAN
#include "stewart/daemon/can_backend.hpp"
#endif

namespace {

#if STEWART_WITH_CAN
// One session's CAN backend: the master booted with its six drives, and the
// loop's clock (lockstep on simulated buses, CLOCK_MONOTONIC on real ones).
class CanBench final : public stewart::qualify::BenchBackend {
 public:
  explicit CanBench(std::unique_ptr<stewartd::CanBackend> b) : b_(std::move(b)) {}
  stewart::hal::Actuators& actuators() noexcept override { return b_->actuators(); }
  stewart::hal::Clock& clock() noexcept override { return b_->clock(); }

 private:
  std::unique_ptr<stewartd::CanBackend> b_;
};
#endif

}  // namespace

int main(int argc, char** argv) {
  using namespace stewart;
  CLI::App app{"stewart-qualify: frequency response per DOF, transport delay, turn-around, leg balance and repeatability of "
               "the motion base, through the host path, with a report (DIR/report.md). On the simulated plant ([backend] type = "
               "\"sim\"), or on the CAN drives ([backend] type = \"can\"): each test then boots the drives, engages to neutral, "
               "runs its signal there (every signal is checked before anything is enabled: within 30 mm and 2 deg of neutral and "
               "inside [limits]) and parks, with the configuration's limits and watchdogs; on buses that are not simulated (not "
               "udp: or vcan) it moves the real platform and needs --allow-motion.\n"
               "Exit codes: 0 done (goals met or not: see the report), 1 a run faulted, 2 bad usage or configuration."};
  bool allow_motion = false;
  std::string config_path = stewart::default_config_file(), out;
  qualify::QualifyOptions opt;
  app.add_option("--config", config_path, std::string("stewartd configuration ([backend] sim or can)") + stewart::default_config_help());
  app.add_flag("--allow-motion", allow_motion,
               "On CAN buses that are not simulated: the operator confirms that the platform may move (clear of people and "
               "obstacles, the emergency stop at hand)");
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
  const daemon::DaemonConfig& cfg = *loaded.value;
  qualify::BenchBackendFactory factory;
  if (cfg.backend == "can") {
#if STEWART_WITH_CAN
    const bool simulated = stewartd::simulated_buses(cfg);
    if (!simulated && !allow_motion) {
      std::fprintf(stderr, "stewart-qualify: %s: [can] buses are real CAN links: the qualification moves the platform; run it "
                           "again with --allow-motion once it is clear to move (nothing was enabled)\n", config_path.c_str());
      return 2;
    }
    factory = [simulated](const daemon::DaemonConfig& c, std::string& error) -> std::unique_ptr<qualify::BenchBackend> {
      stewartd::CanBackendResult b = stewartd::make_can_backend(c, simulated ? "max" : "1");
      if (!b.backend) {
        error = b.error;
        return nullptr;
      }
      return std::make_unique<CanBench>(std::move(b.backend));
    };
#else
    std::fprintf(stderr, "stewart-qualify: %s: [backend] type = \"can\", but this build has no CAN backend (STEWART_WITH_CAN)\n",
                 config_path.c_str());
    return 2;
#endif
  } else if (cfg.backend != "sim") {
    std::fprintf(stderr, "stewart-qualify: %s: [backend] type = \"%s\": accepted: \"sim\", \"can\"\n", config_path.c_str(),
                 cfg.backend.c_str());
    return 2;
  }
  const qualify::QualifyResult r = qualify::qualify(cfg, opt, factory ? &factory : nullptr);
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
  {
    const auto& f = r.friction_fed_n;
    std::printf("friction fed forward at the end of the frequency response %.0f %.0f %.0f %.0f %.0f %.0f N "
                "(friction_adaptation %g /s)\n",
                f[0], f[1], f[2], f[3], f[4], f[5], loaded.value->controller.friction_adaptation);
  }
  const std::string missing = qualify::write_report(r, *loaded.value, opt, out);
  if (!missing.empty()) std::printf("%s\n", missing.c_str());
  std::printf("report: %s/report.md\n", out.c_str());
  for (const auto& f : r.faults) std::fprintf(stderr, "stewart-qualify: FAULT %s\n", f.c_str());
  return r.faults.empty() ? 0 : 1;
}
