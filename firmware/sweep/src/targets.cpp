// The default law's targets (see targets.hpp).
#include "stewart/sweep/targets.hpp"

#include <algorithm>
#include <cstdio>

#include "stewart/config/reader.hpp"

namespace stewart::sweep {

namespace {

// tau and the payload are computed from the cell's values: compare with a
// little slack so that tau = 2 / 2000 Hz counts as "<= 1 ms".
constexpr double kSlack = 1e-9;
bool at_most(double x, double bound) { return x <= bound + kSlack; }

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

bool asserted(const Cell& c) { return c.controller == kDefaultLaw; }

std::optional<double> dq_bound_mm(const Cell& c) {
  const double tau = c.tau_ms();
  const double p = c.payload_scale;
  if (p >= 0.8 - kSlack && at_most(p, 1.3)) {
    if (at_most(tau, 1.0)) return 1.0;
    if (at_most(tau, 2.0)) return 1.5;
    if (at_most(tau, 3.0)) return 2.0;
    if (at_most(tau, 4.0)) return 3.0;
    return std::nullopt;
  }
  if (p > 1.3 && at_most(p, 1.6) && at_most(tau, 2.0)) return 2.0;
  return std::nullopt;
}

std::optional<double> force_step_rms_bound_n(const Cell& c) {
  if (!at_most(c.tau_ms(), 4.0)) return std::nullopt;
  const double scale = std::max(1.0, c.period_s() / 1e-3);
  return (c.noise_um > 0.0 ? 500.0 : 300.0) * scale;
}

std::vector<Failure> check(const CellResult& r) {
  std::vector<Failure> out;
  if (!asserted(r.cell)) return out;
  const std::string where = " (tau " + config::format_number(r.cell.tau_ms()) + " ms, payload " + payload_text(r.cell.payload_scale) + ")";
  if (r.fault != "none") out.push_back({"fault", 0.0, 0.0, "fault " + r.fault + " (bound: none)"});
  if (const auto b = dq_bound_mm(r.cell); b && !(r.m.max_dq_mm <= *b))
    out.push_back({"max_dq_mm", r.m.max_dq_mm, *b, "max_dq_mm " + fmt("%.3f", r.m.max_dq_mm) + " > " + config::format_number(*b) + where});
  if (const auto b = force_step_rms_bound_n(r.cell); b && !(r.m.force_step_rms_n <= *b))
    out.push_back({"force_step_rms_n", r.m.force_step_rms_n, *b,
                   "force_step_rms_n " + fmt("%.1f", r.m.force_step_rms_n) + " > " + config::format_number(*b) + where +
                       (r.cell.noise_um > 0.0 ? ", with noise" : "")});
  return out;
}

std::string targets_description() {
  return "--check asserts, for the default law (proposed) only, with tau = (d + 1) / rate and P = 1 / rate:\n"
         "  no fault and no timeout in any cell;\n"
         "  force_step_rms_n <= 300 N x max(1, P / 1 ms) (noise none) or <= 500 N x max(1, P / 1 ms) (noise on)\n"
         "    in every cell with tau <= 4 ms;\n"
         "  max_dq_mm at payloads 0.8..1.3: <= 1.0 mm (tau <= 1 ms), 1.5 mm (tau <= 2 ms), 2 mm (tau <= 3 ms),\n"
         "    3 mm (tau <= 4 ms); at payloads above 1.3 up to 1.6: <= 2 mm (tau <= 2 ms); no |dq| bound otherwise.\n"
         "Other laws (pid) are reported, never asserted. It exits 1 listing every failed cell and bound.";
}

}  // namespace stewart::sweep
