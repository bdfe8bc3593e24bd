// The bounds of the default law ("proposed"); other laws are reported,
// never asserted. tau = (d + 1) / rate, P = 1 / rate.
//
// Asserted by --check:
//  - no fault (and no timeout) in any cell;
//  - force step RMS <= 300 N x max(1, P / 1 ms) without noise, <= 500 N x
//    max(1, P / 1 ms) with noise, in every cell with tau <= 4 ms;
//  - max_dq_mm <= the assured bound (dq_assured_mm) wherever the issue's
//    target (below) applies.
// Reported beside them, per cell and counted (the targets):
//  - max_dq_mm at payloads 0.8..1.3: <= 1.0 mm for tau <= 1 ms, 1.5 mm for
//    tau <= 2 ms, 2 mm for tau <= 3 ms, 3 mm for tau <= 4 ms; at payloads
//    above 1.3 (up to 1.6): <= 2 mm for tau <= 2 ms.
// The assured bound is the target, or what the derived gains can reach with
// the margins they must keep where that is more (docs/control-tuning.md,
// "What tracking the margins leave"): 1.25 mm per ms of what limits their
// derivative gain, as a delay: the cell's tau (an estimated velocity lags one
// period more), its velocity noise (1 ms per mm/s RMS: the noise cap), at
// least 1 ms above the nominal payload; 3.5 mm at payload 1.6 (the
// decentralised feedforward mass is the nominal one).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stewart/sweep/run_cell.hpp"

namespace stewart::sweep {

std::optional<double> dq_bound_mm(const Cell& c);  // the target
std::optional<double> dq_assured_mm(const Cell& c);  // what --check asserts (where the target applies)
std::optional<double> force_step_rms_bound_n(const Cell& c);
// The model feedforward's target (the default law with feedforward "model",
// any payload 0.8..1.6, the controller not told): max_dq_mm <= 0.5 mm for
// tau <= 2 ms, 1.0 mm for tau <= 4 ms, 2.0 mm for tau <= 8 ms; x 1.3 with an
// estimated velocity; + 0.3 mm with position noise. Asserted where
// model_target_asserted(): where the reference asks for more force than the
// actuators give (saturated_ms > 0) no law follows it, and the cell is
// reported as out of reach instead.
std::optional<double> dq_model_target_mm(const Cell& c);
// Whether check() holds the cell to dq_model_target_mm(): no leg at the
// force limit, and a measured velocity (with an estimated one the target is
// reported: the alpha-beta observer's lag misses it below 1 kHz).
bool model_target_asserted(const CellResult& r);
// The payload's identification: within 3 % of the plant's mass by the end
// of ENGAGING (asserted where it is on: payload_ratio > 0).
inline constexpr double kPayloadTolerance = 0.03;
inline constexpr double kComToleranceMm = 10.0;  // and its centre of mass within 10 mm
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
