// stewart-paper: the scenario of the paper's Section 4 reproduced on our
// simulated plant. Runs the proposed controller (Table 1's gains and the
// firmware default), the A-S and PID baselines (and Sun et al.'s fixed-gain
// law) on an ideal and a realistic plant, prints Table 2 beside the paper's,
// writes DIR/table2.csv, one CSV log per run and PNG figures (gnuplot).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "stewart/config/platform_config.hpp"
#include "stewart/scenario/scenario.hpp"
#include "stewart/trajectory/paper.hpp"

namespace fs = std::filesystem;
using namespace stewart;

namespace {

// Table 2 of the paper (max |error| over t >= 1 s), from ../shared/data/paper-table2.csv.
struct PaperRow {
  const char* quantity;
  double proposed, as, pid;
};
constexpr PaperRow kPaperTable2[] = {
    {"X", 0.0030, 0.0064, 0.0074},      {"Y", 0.0028, 0.0062, 0.0076},     {"Z", 0.0056, 0.0170, 0.0095},
    {"alpha", 0.0009, 0.0019, 0.0014},  {"beta", 0.0005, 0.0010, 0.0014}, {"gamma", 0.0001, 0.0002, 0.0001},
    {"dq1", 0.0043, 0.0115, 0.0073},    {"dq2", 0.0048, 0.0121, 0.0072},   {"dq3", 0.0053, 0.0133, 0.0075},
    {"dq4", 0.0049, 0.0124, 0.0077},    {"dq5", 0.0059, 0.0152, 0.0072},   {"dq6", 0.0061, 0.0156, 0.0072},
    {"eps1", 0.0028, 0.0047, 0.0069},   {"eps2", 0.0049, 0.0087, 0.0099},  {"eps3", 0.0028, 0.0048, 0.0054},
    {"eps4", 0.0034, 0.0064, 0.0118},   {"eps5", 0.0019, 0.0034, 0.0049},  {"eps6", 0.0049, 0.0085, 0.0139},
};

double paper_value(const PaperRow& r, const std::string& controller) {
  if (controller == "as") return r.as;
  if (controller == "pid") return r.pid;
  if (controller.rfind("proposed", 0) == 0) return r.proposed;
  return std::nan("");
}

double ours(const scenario::MaxErrors& m, int row) {
  if (row < 6) return m.pose[row];
  if (row < 12) return m.dq[row - 6];
  return m.eps[row - 12];
}

struct Run {
  std::string label;       // as in table2.csv: proposed-paper, proposed-default, proposed-model, as, pid, sun
  std::string controller;  // factory name
  scenario::PlantVariant plant;
  scenario::RunResult result;
  std::string log;
};

int write_figures(const fs::path& dir, const std::vector<Run>& runs, bool verbose) {
  // One gnuplot script; each figure compares the controllers on one plant.
  const fs::path script = dir / "figures.gp";
  std::ofstream gp(script);
  gp << "# Figures like the paper's Figs. 2-9, from the CSV logs beside this file.\n"
        "set datafile separator ','\nset key autotitle columnhead\nset grid\n"
        "set terminal pngcairo size 1200,800 noenhanced font ',10'\n";
  auto log_of = [&](const std::string& label, scenario::PlantVariant p) -> std::string {
    for (const Run& r : runs)
      if (r.label == label && r.plant == p) return r.log;
    return {};
  };
  const scenario::PlantVariant variants[] = {scenario::PlantVariant::kIdeal, scenario::PlantVariant::kRealistic};
  for (auto pv : variants) {
    const std::string pn = scenario::to_string(pv);
    const std::string prop = log_of("proposed-paper", pv), def = log_of("proposed-default", pv);
    const std::string as = log_of("as", pv), pid = log_of("pid", pv);
    if (prop.empty()) continue;
    // Fig. 2/3: workspace tracking (X, Y, Z) and attitude, proposed (paper gains).
    gp << "set output '" << (dir / ("fig2-workspace-" + pn + ".png")).string() << "'\n"
       << "set multiplot layout 3,1 title 'Workspace tracking, proposed (Table 1 gains), " << pn << " plant'\n";
    const char* axes[] = {"X", "Y", "Z"};
    for (int a = 0; a < 3; ++a)
      gp << "set ylabel '" << axes[a] << " [m]'\nplot '" << prop << "' using 't':'" << axes[a] << "d' with lines title 'desired', '' using 't':'"
         << axes[a] << "' with lines title 'actual'\n";
    gp << "unset multiplot\n";
    gp << "set output '" << (dir / ("fig3-attitude-" + pn + ".png")).string() << "'\n"
       << "set multiplot layout 3,1 title 'Attitude tracking, proposed (Table 1 gains), " << pn << " plant'\n";
    const char* angs[] = {"alpha", "beta", "gamma"};
    for (int a = 0; a < 3; ++a)
      gp << "set ylabel '" << angs[a] << " [rad]'\nplot '" << prop << "' using 't':'" << angs[a] << "d' with lines title 'desired', '' using 't':'"
         << angs[a] << "' with lines title 'actual'\n";
    gp << "unset multiplot\n";
    // Fig. 4: joint tracking.
    gp << "set output '" << (dir / ("fig4-joints-" + pn + ".png")).string() << "'\n"
       << "set multiplot layout 2,3 title 'Joint tracking q vs q^d, proposed (Table 1 gains), " << pn << " plant'\n";
    for (int i = 1; i <= 6; ++i)
      gp << "set ylabel 'q" << i << " [m]'\nplot '" << prop << "' using 't':'qd" << i << "' with lines title 'desired', '' using 't':'q" << i
         << "' with lines title 'actual'\n";
    gp << "unset multiplot\n";
    // Fig. 5/6: joint errors and synchronisation errors, all controllers, leg by leg.
    const std::pair<const char*, const char*> errs[] = {{"dq", "fig5-joint-errors-"}, {"eps", "fig6-sync-errors-"}};
    for (const auto& [col, stem] : errs) {
      gp << "set output '" << (dir / (std::string(stem) + pn + ".png")).string() << "'\n"
         << "set multiplot layout 2,3 title '" << (std::string(col) == "dq" ? "Joint errors" : "Synchronisation errors")
         << " [m], " << pn << " plant'\nset yrange [*:*]\n";
      for (int i = 1; i <= 6; ++i) {
        gp << "set ylabel '" << col << i << " [m]'\nplot '" << prop << "' using 't':'" << col << i << "' with lines title 'proposed (paper)'";
        if (!def.empty()) gp << ", '" << def << "' using 't':'" << col << i << "' with lines title 'proposed (default)'";
        if (!as.empty()) gp << ", '" << as << "' using 't':'" << col << i << "' with lines title 'A-S'";
        if (!pid.empty()) gp << ", '" << pid << "' using 't':'" << col << i << "' with lines title 'PID'";
        gp << "\n";
      }
      gp << "unset multiplot\n";
    }
    // Fig. 7: forces.
    gp << "set output '" << (dir / ("fig7-forces-" + pn + ".png")).string() << "'\n"
       << "set multiplot layout 2,3 title 'Leg forces [N], proposed (Table 1 gains), " << pn << " plant'\n";
    for (int i = 1; i <= 6; ++i) gp << "set ylabel 'tau" << i << " [N]'\nplot '" << prop << "' using 't':'tau" << i << "' with lines title 'tau" << i << "'\n";
    gp << "unset multiplot\n";
    // Fig. 8: adaptive gains of the proposed law.
    gp << "set output '" << (dir / ("fig8-adaptive-gains-" + pn + ".png")).string() << "'\n"
       << "set multiplot layout 2,2 title 'Adaptive gains, proposed (Table 1 gains), " << pn << " plant'\n";
    const char* gains[] = {"Kr", "DM", "DC", "DG"};
    for (const char* g : gains) {
      gp << "set ylabel '" << g << "'\nplot";
      for (int i = 1; i <= 6; ++i) gp << (i > 1 ? "," : "") << " '" << prop << "' using 't':'" << g << i << "' with lines title '" << g << i << "'";
      gp << "\n";
    }
    gp << "unset multiplot\n";
    // Fig. 9: A-S mass estimates.
    if (!as.empty()) {
      gp << "set output '" << (dir / ("fig9-as-masses-" + pn + ".png")).string() << "'\n"
         << "set multiplot layout 3,1 title 'A-S mass estimates [kg], " << pn << " plant'\n";
      const std::pair<const char*, double> th[] = {{"theta_platform", 1216.9}, {"theta_upper", 51.81}, {"theta_lower", 92.11}};
      for (const auto& [c, truth] : th)
        gp << "set ylabel '" << c << "'\nplot '" << as << "' using 't':'" << c << "' with lines, " << truth << " with lines dashtype 2 title 'true'\n";
      gp << "unset multiplot\n";
    }
  }
  gp.close();
  const std::string cmd = "gnuplot '" + script.string() + "'" + (verbose ? "" : " 2>/dev/null");
  return std::system(cmd.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stewart-paper: the scenario of Zhao, Li & Gao (2008), Section 4, on the simulated plant.\n"
               "Prints Table 2 (ours beside the paper's) and writes table2.csv, one CSV log per run and PNG figures."};
  std::string out = "out/paper";
  double duration = 10.0;
  std::string blend = "none";
  double window = 0.1;
  bool figures = true;
  bool with_sun = true;
  std::vector<std::string> plants{"ideal", "realistic"};
  std::string config_path;
  app.add_option("--config", config_path,
                 "Platform description (TOML, see firmware/config/platforms/reference.toml); default: the built-in reference platform");
  app.add_option("--out", out, "Output directory (created)")->capture_default_str();
  app.add_option("--duration", duration, "Simulated seconds per run")->capture_default_str()->check(CLI::Range(1.0, 600.0));
  app.add_option("--blend", blend, "Reference corners: none (exact piecewise derivatives), c1 or c2 (smoothed over --window)")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "c1", "c2"}));
  app.add_option("--window", window, "Corner blend window [s]")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--plants", plants, "Plant variants to run")->capture_default_str()->check(CLI::IsMember({"ideal", "realistic"}));
  app.add_flag("!--no-figures", figures, "Skip the gnuplot figures");
  app.add_flag("!--no-sun", with_sun, "Skip Sun et al.'s fixed-gain law");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  PlatformDescription platform = reference_platform();
  if (!config_path.empty()) {
    const config::LoadResult<PlatformDescription> loaded = config::load_platform(config_path);
    if (!loaded.ok()) {
      for (const std::string& e : loaded.errors) std::fprintf(stderr, "%s\n", e.c_str());
      return 2;
    }
    platform = *loaded.value;
  }

  const fs::path dir(out);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "stewart-paper: %s: cannot create directory: %s\n", out.c_str(), ec.message().c_str());
    return 2;
  }

  trajectory::PaperTrajectoryOptions topt;
  topt.blend = blend == "c1" ? trajectory::CornerBlend::kC1 : blend == "c2" ? trajectory::CornerBlend::kC2 : trajectory::CornerBlend::kNone;
  topt.window = window;
  topt.duration = duration;
  const trajectory::PaperTrajectory traj(topt);

  std::vector<std::pair<std::string, std::string>> controllers = {
      {"proposed-paper", "proposed-paper"}, {"proposed-default", "proposed"}, {"proposed-model", "proposed"}, {"as", "as"}, {"pid", "pid"}};
  if (with_sun) controllers.emplace_back("sun", "sun");

  std::vector<Run> runs;
  for (const std::string& pn : plants) {
    const auto pv = pn == "ideal" ? scenario::PlantVariant::kIdeal : scenario::PlantVariant::kRealistic;
    for (const auto& [label, name] : controllers) {
      scenario::RunSpec spec;
      spec.controller = name;
      spec.gains = control::default_gains(name);
      spec.plant = scenario::plant_config(pv, platform);
      spec.duration = duration;
      spec.model_feedforward = label == "proposed-model";
      Run run{label, name, pv, scenario::run(platform, traj, spec), {}};
      if (!run.result.error.empty()) {
        std::fprintf(stderr, "stewart-paper: %s on the %s plant: %s\n", label.c_str(), pn.c_str(), run.result.error.c_str());
        return 1;
      }
      run.log = (dir / ("log-" + label + "-" + pn + ".csv")).string();
      if (const std::string err = scenario::write_log(run.log, run.result); !err.empty()) {
        std::fprintf(stderr, "stewart-paper: %s\n", err.c_str());
        return 1;
      }
      std::fprintf(stderr, "  ran %-17s %-9s plant: max|dq| %.3f mm, max|eps| %.3f mm, max|tau| %.0f N%s%s (%.2f s)\n", label.c_str(),
                   pn.c_str(), 1e3 * run.result.max_after_1s.dq_max(), 1e3 * run.result.max_after_1s.eps_max(), run.result.max_force,
                   run.result.diverged ? ", DIVERGED" : "", run.result.fault_cycles ? ", FAULTS" : "", run.result.wall_seconds);
      run.result.rows.shrink_to_fit();
      runs.push_back(std::move(run));
    }
  }

  // table2.csv: quantity,controller,plant,ours,paper
  const fs::path table = dir / "table2.csv";
  std::FILE* tf = std::fopen(table.c_str(), "w");
  if (tf == nullptr) {
    std::fprintf(stderr, "stewart-paper: %s: cannot open for writing\n", table.c_str());
    return 1;
  }
  std::fputs("quantity,controller,plant,ours,paper\n", tf);
  for (int q = 0; q < 18; ++q)
    for (const Run& r : runs) {
      const double p = paper_value(kPaperTable2[q], r.label);
      std::fprintf(tf, "%s,%s,%s,%.6g,", kPaperTable2[q].quantity, r.label.c_str(), scenario::to_string(r.plant), ours(r.result.max_after_1s, q));
      if (std::isfinite(p)) std::fprintf(tf, "%.4f", p);
      std::fputc('\n', tf);
    }
  std::fclose(tf);

  // Table 2 side by side, one block per plant. Units as the paper prints: m and rad.
  for (const std::string& pn : plants) {
    std::printf("\nTable 2, %s plant: max |error| over t >= 1 s (m, rad); paper's value in brackets\n", pn.c_str());
    std::printf("%-7s", "");
    for (const Run& r : runs)
      if (pn == scenario::to_string(r.plant)) std::printf(" %20s", r.label.c_str());
    std::printf("\n");
    for (int q = 0; q < 18; ++q) {
      std::printf("%-7s", kPaperTable2[q].quantity);
      for (const Run& r : runs) {
        if (pn != scenario::to_string(r.plant)) continue;
        const double p = paper_value(kPaperTable2[q], r.label);
        char cell[64];
        if (std::isfinite(p))
          std::snprintf(cell, sizeof cell, "%.4f [%.4f]", ours(r.result.max_after_1s, q), p);
        else
          std::snprintf(cell, sizeof cell, "%.4f", ours(r.result.max_after_1s, q));
        std::printf(" %20s", cell);
      }
      std::printf("\n");
    }
  }

  int fig_rc = 0;
  if (figures) fig_rc = write_figures(dir, runs, false);
  std::printf("\nTable: %s\nLogs:  %s/log-<controller>-<plant>.csv\n", table.c_str(), dir.c_str());
  if (figures) {
    if (fig_rc == 0)
      std::printf("Figures: %s/fig*.png (script: %s/figures.gp)\n", dir.c_str(), dir.c_str());
    else
      std::printf("Figures: gnuplot failed (exit %d); run `gnuplot %s/figures.gp` to see why\n", fig_rc, dir.c_str());
  }
  return 0;
}
