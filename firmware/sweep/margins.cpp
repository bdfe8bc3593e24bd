// stewart-margins: the stability margins of the default law's derived gains
// over loop rates, feedback delays and velocity sources, computed on the
// linearised sampled-data loop of all six legs with their full leg-space mass
// matrix (stewart/control/loop_analysis.hpp), at the poses and payloads where
// the margins are least. Prints the table, writes DIR/margins.csv and the
// figure DIR/margins.png (gain and phase margin against the delay). With
// --check it exits 1 when a margin is below the configured target.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "stewart/common/programs.hpp"
#include "stewart/control/tuning.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/sweep/cell_config.hpp"
#include "stewart/sweep/report.hpp"

using namespace stewart;

namespace {

struct Row {
  double rate = 0.0;
  int delay = 0;
  bool estimated = false;
  control::TuningResult tuning;
  control::Margins mimo;      // worst over the poses and payloads below
  control::Margins previous;  // the hand-tuned gains this derivation replaced, same loop
  std::string error;
};

// Parses "250,500" into numbers; false (and a message) on anything else.
template <typename T>
bool parse_list(const std::string& text, std::vector<T>& out, std::string& why) {
  out.clear();
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
      out.push_back(static_cast<T>(v));
    } catch (const std::exception&) {
      why = "'" + item + "' is not a number";
      return false;
    }
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return !out.empty();
}

// The worst MIMO margins of a configuration's gains: the light end of the
// payload range with the most loop gain the law can reach, the heavy end with
// the least, at neutral, park and the highest pose the tuner considers.
control::Margins worst_mimo(const daemon::DaemonConfig& cfg, const control::TuningInputs& in) {
  const control::ProposedGains& g = cfg.controller.gains.proposed;
  const control::LinearLaw most = control::linear_law(g, control::max_loop_gain(g));
  const control::LinearLaw least = control::linear_law(g, g.kr0);
  std::vector<Pose> poses{cfg.platform.neutral, cfg.platform.park};
  const std::vector<Pose> all = control::tuning_poses(cfg.platform, in.pose_min, in.pose_max);
  const auto highest = std::max_element(all.begin(), all.end(), [](const Pose& a, const Pose& b) {
    return a.position.z() < b.position.z();
  });
  if (highest != all.end()) poses.push_back(*highest);
  control::Margins w = control::Margins::best();
  for (const Pose& pose : poses) {
    for (const auto& [payload, law] : {std::pair{in.payload_min, &most}, std::pair{in.payload_max, &least}}) {
      w = control::Margins::worse_of(w, control::loop_margins(control::leg_mass_matrix(cfg.platform, pose, payload), *law, in.timing));
    }
  }
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "stewart-margins: the stability margins of the default law's gains, derived (as stewartd derives them) for each loop\n"
      "rate, feedback delay and velocity source, on the linearised sampled-data loop of the six legs with their full\n"
      "leg-space mass matrix: zero-order hold, the delay, the drive's torque lag, the velocity observer (docs/control-tuning.md).\n"
      "Margins are simultaneous (a gain or phase change in every leg at once) and taken where they are least: the light end\n"
      "of [controller.tuning]'s payload range with the most loop gain the adaptation can reach, the heavy end with the least,\n"
      "at neutral, park and the highest pose the tuner considers. Writes DIR/margins.csv and DIR/margins.png (gnuplot)."};
  std::string config = stewart::default_config_file();
  std::string out;
  std::string rates = "250,500,1000,2000", delays = "0,1,2,3", velocity = "exact,estimated";
  bool check = false;
  app.add_option("--config", config, std::string("Base configuration (stewartd's TOML)") + stewart::default_config_help());
  app.add_option("--out", out, "Output directory (margins.csv, margins.png)")->required();
  app.add_option("--rates", rates, "Loop rates [Hz], comma-separated")->capture_default_str();
  app.add_option("--delays", delays, "Feedback delays [cycles], comma-separated")->capture_default_str();
  app.add_option("--velocity", velocity, "Velocity sources: exact, estimated (comma-separated)")->capture_default_str();
  app.add_flag("--check", check, "Exit 1 when a margin is below [controller.tuning]'s gain_margin_db / phase_margin_deg");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  std::vector<double> rate_list;
  std::vector<int> delay_list;
  std::string why;
  if (!parse_list(rates, rate_list, why)) {
    std::fprintf(stderr, "stewart-margins: --rates: %s\n", why.c_str());
    return 2;
  }
  if (!parse_list(delays, delay_list, why)) {
    std::fprintf(stderr, "stewart-margins: --delays: %s\n", why.c_str());
    return 2;
  }
  std::vector<bool> sources;
  for (const std::string& s : {std::string("exact"), std::string("estimated")})
    if (("," + velocity + ",").find("," + s + ",") != std::string::npos) sources.push_back(s == "estimated");
  if (sources.empty()) {
    std::fprintf(stderr, "stewart-margins: --velocity: '%s': accepted: exact, estimated (comma-separated)\n", velocity.c_str());
    return 2;
  }
  auto base = sweep::load_base(config);
  if (!base.ok()) {
    for (const auto& e : base.errors) std::fprintf(stderr, "%s\n", e.c_str());
    return 2;
  }

  std::vector<Row> rows;
  for (const bool est : sources) {
    for (const double rate : rate_list) {
      for (const int d : delay_list) {
        Row row;
        row.rate = rate;
        row.delay = d;
        row.estimated = est;
        sweep::Cell cell;
        cell.rate_hz = rate;
        cell.delay_cycles = d;
        cell.velocity = est ? sim::VelocitySource::kEstimated : sim::VelocitySource::kExact;
        const sweep::CellConfig cc = sweep::make_cell_config(*base.value, cell);
        if (!cc.errors.empty()) {
          row.error = cc.errors.front();
        } else {
          const control::TuningInputs in = runtime::tuning_inputs(cc.runtime);
          row.tuning = control::tune_proposed(cc.runtime.platform, in);
          row.mimo = worst_mimo(cc.runtime, in);
          daemon::DaemonConfig old = cc.runtime;
          old.controller.gains.proposed = control::hand_tuned_gains();
          old.controller.gains.proposed.phi = 0.02;  // its boundary layer: the slope k^n / phi is not counted below
          old.controller.gains.proposed.kn_max = 0.0;
          row.previous = worst_mimo(old, in);
        }
        rows.push_back(row);
        std::fprintf(stderr, ".");
      }
    }
  }
  std::fprintf(stderr, "\n");

  const double gm_target = base.value->config.controller.tuning.gain_margin_db;
  const double pm_target = base.value->config.controller.tuning.phase_margin_deg;
  std::filesystem::create_directories(out);
  std::ofstream csv(std::filesystem::path(out) / "margins.csv");
  csv << "rate_hz,delay_cycles,tau_ms,velocity_source,crossover_rad_s,k_min,k_max,lambda,gain_margin_db,lower_gain_margin_db,"
         "phase_margin_deg,met,previous_gain_margin_db,previous_phase_margin_deg\n";
  std::printf("%7s %5s %6s %-9s %9s %9s %9s %7s %7s %7s %7s  %-5s  %s\n", "rate_hz", "delay", "tau_ms", "velocity", "wc_rad_s", "K_min",
              "K_max", "Lambda", "GM_dB", "GMlo_dB", "PM_deg", "check", "previous gains: GM/PM");
  int failed = 0;
  for (const Row& r : rows) {
    const double tau = (r.delay + 1) / r.rate * 1e3;
    if (!r.error.empty()) {
      std::printf("%7.0f %5d %6.2f %-9s %s\n", r.rate, r.delay, tau, r.estimated ? "estimated" : "exact", r.error.c_str());
      ++failed;
      continue;
    }
    const bool ok = r.mimo.stable && r.mimo.gain_margin_db >= gm_target - 0.05 &&
                    r.mimo.lower_gain_margin_db >= gm_target - 0.05 && r.mimo.phase_margin_deg >= pm_target - 0.25;
    if (!ok) ++failed;
    char previous[64];
    if (r.previous.stable)
      std::snprintf(previous, sizeof previous, "%.1f dB / %.1f deg", std::min(r.previous.gain_margin_db, r.previous.lower_gain_margin_db),
                    r.previous.phase_margin_deg);
    else
      std::snprintf(previous, sizeof previous, "unstable");
    std::printf("%7.0f %5d %6.2f %-9s %9.0f %9.3g %9.3g %7.1f %7.1f %7.1f %7.1f  %-5s  %s\n", r.rate, r.delay, tau,
                r.estimated ? "estimated" : "exact", r.tuning.crossover, r.tuning.law_min.k, r.tuning.law_max.k,
                r.tuning.gains.lambda, r.mimo.gain_margin_db, r.mimo.lower_gain_margin_db, r.mimo.phase_margin_deg,
                ok ? "pass" : "FAIL", previous);
    csv << r.rate << ',' << r.delay << ',' << tau << ',' << (r.estimated ? "estimated" : "exact") << ',' << r.tuning.crossover << ','
        << r.tuning.law_min.k << ',' << r.tuning.law_max.k << ',' << r.tuning.gains.lambda << ',' << r.mimo.gain_margin_db << ','
        << r.mimo.lower_gain_margin_db << ',' << r.mimo.phase_margin_deg << ',' << (ok ? 1 : 0) << ','
        << (r.previous.stable ? std::min(r.previous.gain_margin_db, r.previous.lower_gain_margin_db) : 0.0) << ','
        << (r.previous.stable ? r.previous.phase_margin_deg : 0.0) << '\n';
  }
  csv.close();
  std::printf("\ntargets ([controller.tuning]): gain margin >= %g dB both ways, phase margin >= %g deg; %d of %zu rows %s\n",
              gm_target, pm_target, failed, rows.size(), failed == 0 ? "fail: none" : "FAIL");

  // The figure: GM and PM against tau, one line per rate and velocity source.
  const std::filesystem::path gp = std::filesystem::path(out) / "margins.gp";
  {
    std::ofstream f(gp);
    f << "# stewart-margins' figure: gnuplot " << gp.filename().string() << " (data: margins.csv)\n"
      << "set terminal pngcairo size 1500,480 font ',10'\nset output 'margins.png'\nset datafile separator ','\nset key top right\nset grid\nset multiplot layout 1,3\n"
      << "set xlabel 'tau = (d + 1) / rate [ms]'\nset ylabel 'gain margin [dB] (the lesser of up and down)'\n"
      << "set yrange [0:*]\n";
    const auto plot = [&](const char* column) {
      f << "plot ";
      bool first = true;
      for (const bool est : sources) {
        for (const double rate : rate_list) {
          if (!first) f << ", ";
          first = false;
          f << "'margins.csv' every ::1 using ((stringcolumn(4) eq '" << (est ? "estimated" : "exact") << "' && $1 == " << rate
            << ") ? $3 : 1/0):" << column << " with linespoints " << (est ? "dt 2 " : "") << "title '" << rate << " Hz"
            << (est ? ", estimated" : "") << "'";
        }
      }
      f << "\n";
    };
    plot("(($9 < $10) ? $9 : $10)");
    f << "set ylabel 'phase margin [deg]'\n";
    plot("11");
    // The hand-tuned gains this replaced, on the same loop (exact velocity):
    // 0 where the loop is unstable.
    f << "set ylabel 'previous (hand-tuned) gains: gain margin [dB], 0 = unstable'\nset yrange [0:*]\nplot ";
    for (std::size_t i = 0; i < rate_list.size(); ++i)
      f << (i ? ", " : "") << "'margins.csv' every ::1 using ((stringcolumn(4) eq 'exact' && $1 == " << rate_list[i]
        << ") ? $3 : 1/0):13 with linespoints title '" << rate_list[i] << " Hz'";
    f << "\nunset multiplot\n";
  }
  const std::string cmd = "cd '" + out + "' && gnuplot margins.gp 2>/dev/null";
  if (std::system(cmd.c_str()) == 0)
    std::printf("figure: %s/margins.png; table: %s/margins.csv\n", out.c_str(), out.c_str());
  else
    std::printf("figure not written (gnuplot missing or failed: apt-get install gnuplot-nox); table: %s/margins.csv\n", out.c_str());
  return check && failed > 0 ? 1 : 0;
}
