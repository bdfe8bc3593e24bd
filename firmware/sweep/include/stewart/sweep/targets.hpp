// The targets --check asserts for the default law ("proposed"); other laws
// are reported, never asserted. tau = (d + 1) / rate, P = 1 / rate:
//  - no fault (and no timeout) in any cell;
//  - force step RMS <= 300 N x max(1, P / 1 ms) without noise, <= 500 N x
//    max(1, P / 1 ms) with noise, in every cell with tau <= 4 ms;
//  - max_dq_mm (the runtime's figure) at payloads 0.8..1.3: <= 1.0 mm for
//    tau <= 1 ms, 1.5 mm for tau <= 2 ms, 2 mm for tau <= 3 ms, 3 mm for
//    tau <= 4 ms; at payloads above 1.3 (up to 1.6): <= 2 mm for tau <= 2 ms.
//    No |dq| bound for a larger tau or a payload outside 0.8..1.6.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stewart/sweep/run_cell.hpp"

namespace stewart::sweep {

std::optional<double> dq_bound_mm(const Cell& c);
std::optional<double> force_step_rms_bound_n(const Cell& c);
// Whether --check asserts anything about this cell (the default law's).
bool asserted(const Cell& c);

struct Failure {
  std::string metric;  // "fault", "max_dq_mm", "force_step_rms_n"
  double value = 0.0;  // the figure (fault: unused)
  double bound = 0.0;
  std::string text;    // "max_dq_mm 3.210 > 1.5 (tau 3 ms, payload 1.00)"
};

// Every bound the cell fails (empty when it passes or is not asserted).
std::vector<Failure> check(const CellResult& r);

// The targets in words, for --help.
std::string targets_description();

}  // namespace stewart::sweep
