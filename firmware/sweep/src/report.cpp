// The sweep's CSV, table and figure (see report.hpp).
#include "stewart/common/programs.hpp"
#include "stewart/sweep/report.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "stewart/config/reader.hpp"
#include "stewart/sweep/targets.hpp"

namespace stewart::sweep {

namespace fs = std::filesystem;

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// gnuplot on PATH, as the shell would find it.
bool have_gnuplot() { return on_path("gnuplot"); }

// Single quotes for gnuplot strings and the shell alike.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool figure_cell(const Cell& c) {
  return c.controller == kDefaultLaw && std::abs(c.payload_scale - 1.0) < 1e-9 && c.com_m == 0.0 && c.velocity == sim::VelocitySource::kExact &&
         c.noise_um == 0.0;
}

}  // namespace

std::string write_csv(const std::string& path, const std::vector<CellResult>& results) {
  std::ofstream out(path);
  if (!out) return path + ": cannot open for writing";
  out << kCsvHeader << '\n';
  for (const CellResult& r : results) {
    const Cell& c = r.cell;
    out << rate_text(c.rate_hz) << ',' << c.delay_cycles << ',' << payload_text(c.payload_scale) << ',' << config::format_number(c.com_m)
        << ',' << sim::to_string(c.velocity)
        << ',' << noise_name(c.noise_um) << ',' << c.controller << ',' << c.feedforward << ',' << fmt("%.4f", r.m.max_dq_mm) << ','
        << fmt("%.4f", r.m.max_dq_true_mm) << ',' << fmt("%.4f", r.m.max_eps_mm) << ',' << fmt("%.2f", r.m.force_step_rms_n) << ','
        << fmt("%.2f", r.m.force_step_max_n) << ',' << fmt("%.1f", r.m.saturated_ms) << ',' << fmt("%.4f", r.m.payload_ratio) << ',' << fmt("%.2f", r.m.com_error_mm) << ','
        << r.fault << '\n';
  }
  out.close();
  if (!out) return path + ": write failed";
  return {};
}

void print_table(std::FILE* out, const std::vector<CellResult>& results, bool checked) {
  std::vector<std::string> head = {"rate_hz",        "delay_cycles",   "tau_ms",           "payload_scale", "com_m", "velocity_source",
                                   "noise",          "controller",     "feedforward",      "max_dq_mm",        "max_dq_true_mm", "max_eps_mm",
                                   "force_step_rms_n", "force_step_max_n", "saturated_ms", "payload_ratio", "com_error_mm", "fault"};
  if (checked) head.emplace_back("check");
  std::vector<std::vector<std::string>> rows;
  for (const CellResult& r : results) {
    const Cell& c = r.cell;
    std::string dq = fmt("%.3f", r.m.max_dq_mm), rms = fmt("%.1f", r.m.force_step_rms_n);
    std::string verdict = "-";
    if (checked && asserted(c)) {
      const std::vector<Failure> f = check(r);
      verdict = f.empty() ? "pass" : "FAIL";
      for (const Failure& x : f) {
        if (x.metric == "max_dq_mm") dq += " > " + config::format_number(x.bound);
        if (x.metric == "force_step_rms_n") rms += " > " + config::format_number(x.bound);
      }
    }
    std::vector<std::string> row = {rate_text(c.rate_hz),
                                    std::to_string(c.delay_cycles),
                                    config::format_number(c.tau_ms()),
                                    payload_text(c.payload_scale),
                                    config::format_number(c.com_m),
                                    sim::to_string(c.velocity),
                                    noise_name(c.noise_um),
                                    c.controller,
                                    c.feedforward,
                                    dq,
                                    fmt("%.3f", r.m.max_dq_true_mm),
                                    fmt("%.3f", r.m.max_eps_mm),
                                    rms,
                                    fmt("%.1f", r.m.force_step_max_n),
                                    fmt("%.0f", r.m.saturated_ms),
                                    fmt("%.3f", r.m.payload_ratio),
                                    fmt("%.1f", r.m.com_error_mm),
                                    r.fault};
    if (checked) row.push_back(verdict);
    rows.push_back(std::move(row));
  }
  std::vector<std::size_t> width(head.size());
  for (std::size_t i = 0; i < head.size(); ++i) {
    width[i] = head[i].size();
    for (const auto& row : rows) width[i] = std::max(width[i], row[i].size());
  }
  // Text columns left-aligned, figures right-aligned.
  const auto left = [](std::size_t i) { return i == 5 || i == 6 || i == 7 || i == 8 || i == 17 || i == 18; };
  const auto line = [&](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string pad(width[i] - cells[i].size(), ' ');
      s += (i == 0 ? "" : "  ") + (left(i) ? cells[i] + pad : pad + cells[i]);
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    std::fprintf(out, "%s\n", s.c_str());
  };
  line(head);
  for (const auto& row : rows) line(row);
}

std::string figure_description() {
  return "DIR/robustness.png (gnuplot-nox): two panels against tau = (d + 1) / rate [ms], one line per rate and feedforward\n"
         "(model solid, decentralised dotted), for the default law (proposed) at payload 1.0, exact velocity, no noise: max |dq| while tracking (max_dq_mm; dashed: the\n"
         "--check bound) and the force step RMS (force_step_rms_n; dashed: each rate's bound), both on log scales; crosses\n"
         "mark cells that faulted (on the floor: before tracking began). Its data and script stay beside it\n"
         "(robustness.dat, robustness.gp). Without gnuplot the figure is skipped, with a message.";
}

FigureResult write_figure(const std::string& dir, const std::vector<CellResult>& results) {
  FigureResult fr;
  // One line per (feedforward, rate): the model's solid, the decentralised
  // dotted, in each rate's colour.
  std::map<std::pair<std::string, double>, std::vector<const CellResult*>> by_rate;
  std::map<double, int> colour;
  for (const CellResult& r : results)
    if (figure_cell(r.cell) && r.error.empty()) {
      by_rate[{r.cell.feedforward, r.cell.rate_hz}].push_back(&r);
      colour[r.cell.rate_hz] = 0;
    }
  int n_colour = 0;
  for (auto& [rate, k] : colour) k = ++n_colour;
  if (by_rate.empty()) {
    fr.message = "robustness.png not written: no cell of the default law at payload 1.0, exact velocity, no noise";
    return fr;
  }
  if (!have_gnuplot()) {
    fr.message = "robustness.png skipped: gnuplot is not installed (apt-get install gnuplot-nox)";
    return fr;
  }
  const fs::path data = fs::path(dir) / "robustness.dat";
  const fs::path script = fs::path(dir) / "robustness.gp";
  const fs::path png = fs::path(dir) / "robustness.png";
  {
    std::ofstream d(data);
    d << "# stewart-sweep: the default law at payload 1.0, exact velocity, no noise; one block per feedforward and rate\n";
    for (auto& [line, cells] : by_rate) {
      std::sort(cells.begin(), cells.end(), [](const CellResult* a, const CellResult* b) { return a->cell.tau_s() < b->cell.tau_s(); });
      d << "# feedforward " << line.first << " rate_hz " << rate_text(line.second) << "\n# tau_ms max_dq_mm force_step_rms_n faulted\n";
      for (const CellResult* r : cells)
        d << fmt("%.6g", r->cell.tau_ms()) << ' ' << fmt("%.6g", r->m.max_dq_mm) << ' ' << fmt("%.6g", r->m.force_step_rms_n) << ' '
          << (r->fault == "none" ? 0 : 1) << '\n';
      d << "\n\n";
    }
    if (!d) {
      fr.message = "robustness.png not written: " + data.string() + ": write failed";
      return fr;
    }
  }
  // Log scales from a decade below the smallest figure; a cell that faulted
  // before tracking began (max_dq_mm 0) is drawn on that floor.
  double max_tau = 4.0, min_dq = 1.0, min_rms = 300.0;
  for (const auto& [line, cells] : by_rate)
    for (const CellResult* r : cells) {
      max_tau = std::max(max_tau, r->cell.tau_ms());
      if (r->m.max_dq_mm > 0.0) min_dq = std::min(min_dq, r->m.max_dq_mm);
      if (r->m.force_step_rms_n > 0.0) min_rms = std::min(min_rms, r->m.force_step_rms_n);
    }
  const double dq_floor = std::pow(10.0, std::floor(std::log10(min_dq)));
  const double rms_floor = std::pow(10.0, std::floor(std::log10(min_rms)));
  std::ofstream gp(script);
  gp << "# stewart-sweep's figure: gnuplot " << script.filename().string() << " (data: " << data.filename().string() << ")\n"
     << "set terminal pngcairo size 1400,620 noenhanced font ',10'\n"
     << "set output " << quoted(png.string()) << "\n"
     << "set multiplot layout 1,2 title 'stewart-sweep: the default law (proposed), payload 1.0, exact velocity, no noise; model (solid) and decentralised (dotted) feedforward'\n"
     << "set grid\nset logscale y\nset samples 1000\nset key below horizontal\n"
     << "set xlabel 'tau = (d + 1) / rate [ms]'\nset xrange [0:" << fmt("%.3g", 1.05 * max_tau) << "]\n"
     << "dqbound(x) = x <= 1 ? 1.0 : x <= 2 ? 1.5 : x <= 3 ? 2.0 : x <= 4 ? 3.0 : 1/0\n";
  const auto panel = [&](const char* ylabel, int column, bool dq) {
    const std::string ymin = fmt("%g", dq ? dq_floor : rms_floor);
    gp << "set ylabel '" << ylabel << "'\nset yrange [" << ymin << ":*]\nplot ";
    int i = 0;
    for (const auto& [line, cells] : by_rate) {
      (void)cells;
      const bool model = line.first == "model";
      gp << (i ? ", \\\n     " : "") << quoted(data.string()) << " index " << i << " using 1:" << column << " with linespoints lw 2 "
         << (model ? "pt 7" : "dt 3 pt 6") << " lc " << colour[line.second] << " title '" << rate_text(line.second) << " Hz, "
         << line.first << " feedforward'";
      ++i;
    }
    i = 0;
    for (const auto& [line, cells] : by_rate) {
      (void)cells;
      const double rate = line.second;
      gp << ", \\\n     " << quoted(data.string()) << " index " << i << " using 1:($4 > 0 ? ($" << column << " > 0 ? $" << column
         << " : " << ymin << ") : 1/0) with points pt 2 ps 2.5 lw 2 lc rgb 'black' "
         << (i == 0 ? "title 'faulted'" : "notitle");
      if (!dq && line.first == "model") {
        const double scale = std::max(1.0, 1e3 / rate);
        gp << ", \\\n     (x <= 4 ? " << config::format_number(300.0 * scale) << " : 1/0) with lines dt 2 lc " << colour[rate] << " notitle";
      }
      ++i;
    }
    if (dq) gp << ", \\\n     dqbound(x) with lines dt 2 lw 2 lc rgb 'black' title '--check bound (payload 0.8-1.3)'";
    gp << "\n";
  };
  panel("max |dq| while tracking [mm]", 2, true);
  panel("force step RMS, max_i |tau_i(k) - tau_i(k-1)| [N]", 3, false);
  gp << "unset multiplot\n";
  gp.close();
  if (!gp) {
    fr.message = "robustness.png not written: " + script.string() + ": write failed";
    return fr;
  }
  const std::string cmd = "gnuplot " + quoted(script.string()) + " 2>/dev/null";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    fr.message = "robustness.png not written: gnuplot failed (status " + std::to_string(rc) + "); run `gnuplot " + script.string() + "` to see why";
    return fr;
  }
  fr.written = true;
  fr.message = "figure: " + png.string() + " (script " + script.string() + ")";
  return fr;
}

}  // namespace stewart::sweep
