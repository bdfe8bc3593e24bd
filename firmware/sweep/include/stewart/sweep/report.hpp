// What stewart-sweep writes: DIR/sweep.csv, the aligned table on stdout, and
// DIR/robustness.png (gnuplot).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "stewart/sweep/run_cell.hpp"

namespace stewart::sweep {

// The CSV's header line (without the line break).
inline constexpr const char* kCsvHeader =
    "rate_hz,delay_cycles,payload_scale,com_m,velocity_source,noise,controller,feedforward,max_dq_mm,max_dq_true_mm,max_eps_mm,force_step_rms_n,"
    "force_step_max_n,saturated_ms,payload_ratio,com_error_mm,fault";

// One row per cell, in the order given. Returns "" or why it failed.
std::string write_csv(const std::string& path, const std::vector<CellResult>& results);

// The table: the CSV's columns (and tau_ms); with `checked`, a failed figure
// carries its bound ("3.210 > 1.5") and a last column says pass / FAIL / -
// (not asserted).
void print_table(std::FILE* out, const std::vector<CellResult>& results, bool checked);

// The figure: max |dq| and force step RMS against tau, one line per rate, for
// the default law at payload 1.0, exact velocity, no noise. Writes
// DIR/robustness.dat, DIR/robustness.gp and runs gnuplot on it.
struct FigureResult {
  bool written = false;
  std::string message;  // what happened, one line
};
FigureResult write_figure(const std::string& dir, const std::vector<CellResult>& results);
// What the figure shows, for --help.
std::string figure_description();

}  // namespace stewart::sweep
