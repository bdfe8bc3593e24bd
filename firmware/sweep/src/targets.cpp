// The default law's targets (see targets.hpp).
#include "stewart/sweep/targets.hpp"

#include <algorithm>
#include <cstdio>

#include "stewart/config/reader.hpp"
#include "stewart/estimation/velocity_observer.hpp"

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

double velocity_noise_mm_s(const Cell& c) {
  if (c.noise_um <= 0.0) return 0.0;
  if (c.velocity != sim::VelocitySource::kEstimated) return c.noise_um;  // N mm/s with N um (cell_config)
  const estimation::ObserverGains g = estimation::design_observer(c.period_s(), 0.0);
  return estimation::white_noise_gain(g) * c.noise_um * 1e-3 / c.period_s();
}

std::optional<double> dq_assured_mm(const Cell& c) {
  const auto target = dq_bound_mm(c);
  if (!target) return std::nullopt;
  if (c.payload_scale > 1.3 + kSlack) return std::max(*target, 3.5);
  // What limits the derivative gain D, as a delay: the cell's (an estimated
  // velocity lags one period more); velocity noise, which caps D at
  // 400 N / (2.5 sigma) (tuning.hpp), the D that 2 ms of delay allow at
  // 1 kHz for sigma = 2 mm/s, so 1 ms per mm/s; and a payload above the
  // nominal one, whose inertia the nominal feedforward mass leaves to the
  // feedback at any rate (as 1 ms).
  double tau = c.tau_ms() + (c.velocity == sim::VelocitySource::kEstimated ? 1e3 * c.period_s() : 0.0);
  tau = std::max(tau, velocity_noise_mm_s(c));
  if (c.payload_scale > 1.0 + kSlack) tau = std::max(tau, 1.0);
  return std::max(*target, 1.25 * tau);
}

std::optional<double> force_step_rms_bound_n(const Cell& c) {
  if (!at_most(c.tau_ms(), 4.0)) return std::nullopt;
  const double scale = std::max(1.0, c.period_s() / 1e-3);
  return (c.noise_um > 0.0 ? 500.0 : 300.0) * scale;
}

std::optional<double> dq_model_target_mm(const Cell& c) {
  if (c.controller != kDefaultLaw || c.feedforward != "model") return std::nullopt;
  if (c.payload_scale < 0.8 - kSlack || !at_most(c.payload_scale, 1.6)) return std::nullopt;
  const double tau = c.tau_ms();
  double b = 0.0;
  if (at_most(tau, 2.0))
    b = 0.5;
  else if (at_most(tau, 4.0))
    b = 1.0;
  else if (at_most(tau, 8.0))
    b = 2.0;
  else
    return std::nullopt;
  if (c.velocity == sim::VelocitySource::kEstimated) b *= 1.3;
  if (c.noise_um > 0.0) b += 0.3;
  return b;
}

bool model_target_asserted(const CellResult& r) {
  return r.m.saturated_ms <= 0.0 && r.cell.velocity == sim::VelocitySource::kExact;
}

std::vector<Failure> check(const CellResult& r) {
  std::vector<Failure> out;
  if (!asserted(r.cell)) return out;
  const std::string where = " (tau " + config::format_number(r.cell.tau_ms()) + " ms, payload " + payload_text(r.cell.payload_scale) + ")";
  if (r.fault != "none") out.push_back({"fault", 0.0, 0.0, "fault " + r.fault + " (bound: none)"});
  // The assured bound is what the analysis of the decentralised feedforward
  // leaves for a centred payload (docs/control-tuning.md §6): it holds every
  // cell of the model feedforward (which its own target tightens), and the
  // decentralised feedforward's with a centred payload; the decentralised
  // feedforward with an off-centre payload is reported, not asserted.
  const bool assured_applies = r.cell.feedforward == "model" || r.cell.com_m == 0.0;
  if (const auto b = dq_assured_mm(r.cell); b && assured_applies && !(r.m.max_dq_mm <= *b))
    out.push_back({"max_dq_mm", r.m.max_dq_mm, *b,
                   "max_dq_mm " + fmt("%.3f", r.m.max_dq_mm) + " > " + fmt("%.3g", *b) + " (assured)" + where});
  if (const auto b = dq_model_target_mm(r.cell); b && model_target_asserted(r) && !(r.m.max_dq_mm <= *b))
    out.push_back({"max_dq_mm", r.m.max_dq_mm, *b,
                   "max_dq_mm " + fmt("%.3f", r.m.max_dq_mm) + " > " + fmt("%.3g", *b) + " (the model feedforward's target)" + where});
  // The identification of a run that faulted (in ENGAGING: before it had
  // samples) is not judged apart: the fault is the failure.
  const bool identified = r.m.identification && r.fault == "none";
  if (identified && r.m.payload_ratio <= 0.0)
    out.push_back({"payload_ratio", 0.0, 1.0, "payload_ratio 0: the payload was not identified by the end of ENGAGING" + where});
  else
  if (identified && !(std::abs(r.m.payload_ratio - 1.0) <= kPayloadTolerance))
    out.push_back({"payload_ratio", r.m.payload_ratio, 1.0 + kPayloadTolerance,
                   "payload_ratio " + fmt("%.4f", r.m.payload_ratio) + ": the identified mass is off the plant's by more than " +
                       fmt("%.0f", 100.0 * kPayloadTolerance) + " %" + where});
  if (identified && !(r.m.com_error_mm <= kComToleranceMm))
    out.push_back({"com_error_mm", r.m.com_error_mm, kComToleranceMm,
                   "com_error_mm " + fmt("%.1f", r.m.com_error_mm) + ": the identified centre of mass is off the plant's by more than " +
                       fmt("%.0f", kComToleranceMm) + " mm" + where});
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
         "  max_dq_mm <= the assured bound wherever the issue's target applies: the target, or what the derived gains\n"
         "    reach with their margins where that is more: 1.25 mm per ms of tau (an estimated velocity counts one period\n"
         "    more; velocity noise counts 1 ms per mm/s RMS; a payload above 1.0 at least 1 ms), 3.5 mm at payloads\n"
         "    above 1.3 (docs/control-tuning.md); with the decentralised feedforward for a centred payload only (off\n"
         "    centre it is reported).\n"
         "It reports, per cell and counted, the issue's targets: max_dq_mm at payloads 0.8..1.3 <= 1.0 mm (tau <= 1 ms),\n"
         "  1.5 mm (tau <= 2 ms), 2 mm (tau <= 3 ms), 3 mm (tau <= 4 ms); above 1.3 up to 1.6 <= 2 mm (tau <= 2 ms).\n"
         "With feedforward model (the default) it asserts besides: max_dq_mm at payloads 0.8..1.6 <= 0.5 mm (tau <= 2 ms),\n"
         "  1.0 mm (tau <= 4 ms), 2.0 mm (tau <= 8 ms), + 0.3 mm with noise, with measured velocity, in every cell whose\n"
         "  tracking never had a leg at the force limit (saturated_ms 0; the others are listed as out of reach: the reference\n"
         "  asks for more force than the actuators give); with an estimated velocity the target (x 1.3) is reported, not\n"
         "  asserted (the alpha-beta observer's lag misses it below 1 kHz; an observer that uses the model is not built\n"
         "  yet); and the payload identified within 3 % of the plant's mass by the end of ENGAGING (payload_ratio, where\n"
         "  the identification is on), its centre of mass within 10 mm (com_error_mm).\n"
         "Other laws (pid) are reported, never asserted. It exits 1 listing every failed cell and bound.";
}

}  // namespace stewart::sweep
